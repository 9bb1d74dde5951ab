#pragma once
// sb::Renderer: one node's renderer. It draws a scene (or a list of its groups) for any
// tile of a frame and any depth slab, into premultiplied RGBA, and reads it back.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/image.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/slabs.hpp"

namespace sb {

class VulkanDevice;

/// What one render call produces.
struct RenderRequest {
  uint32_t frameWidth = 0;  ///< the whole frame; the projection always covers it
  uint32_t frameHeight = 0;
  std::optional<Rect> tile;  ///< the part to draw and read back; default: the whole frame
  DepthSlab slab;            ///< fragments kept: front <= depth < back
  PixelFormat format = PixelFormat::Rgba8;
  bool readDepth = false;                       ///< also read back window depth (1.0 where empty)
  std::optional<std::vector<uint32_t>> groups;  ///< group IDs to draw; default: all
  float ambient = 0.25f;                        ///< ambient share of the headlight shading
  /// Slab renders: drop triangles wholly in front of or behind the slab before they are
  /// rasterised (cull distances, where the device has them). The image is the same either
  /// way; off only to measure what it saves.
  bool cullOutsideSlab = true;
};

/// Timings and counts of the last render call (milliseconds, wall clock).
struct RenderStats {
  double recordMs = 0;    ///< culling, sorting and command recording
  double executeMs = 0;   ///< queue submit until the fence signals (draw + copy)
  double readbackMs = 0;  ///< copying the mapped result into the sb::Image
  double drawMs = 0;      ///< device timestamps: clear and draws (0 if the queue has no timestamps)
  double copyMs = 0;      ///< device timestamps: attachment -> readback buffer copy
  double totalMs = 0;
  uint32_t groupsDrawn = 0;
  uint32_t drawCalls = 0;
  uint64_t trianglesDrawn = 0;
  /// Of those, drawn with the fragment slab test; the rest lie wholly inside the slab and
  /// keep early depth tests (0 for renders that are not depth slabs).
  uint64_t trianglesSlabTested = 0;
  /// Vertex shader invocations of the draws (a pipeline statistics query; 0 where the
  /// device has none): how well the triangle order reuses transformed vertices.
  uint64_t vertexShaderInvocations = 0;
};

/// Renders one scene on one VulkanDevice. Tiles are exact: the target is frame-sized,
/// the viewport is the whole frame and only scissor/render area shrink to the tile.
/// Slabs are exact: a fragment test on window depth against shared float boundaries.
class Renderer {
 public:
  /// Uploads scene (validated first); throws sb::Error(Load) for a broken scene. A scene
  /// that holds some groups only (distributed data) draws only those: asking for another
  /// throws sb::Error(InvalidArgument).
  Renderer(VulkanDevice& device, const Scene& scene);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws opaque groups, then translucent ones back to front, and returns the tile
  /// (tile-sized image). Throws sb::Error(InvalidArgument) for an impossible request.
  Image render(const Camera& camera, const RenderRequest& request);

  /// Stats of the last render call.
  const RenderStats& lastStats() const;
  /// Bytes of the scene's device buffers (vertices, indices, the culled index copy).
  uint64_t sceneBufferBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
