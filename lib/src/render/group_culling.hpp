#pragma once
// Which draw groups can reach a tile and a depth slab, and in which order to draw them.
// Culling is conservative (a culled group has no fragment in the tile/slab), so it
// never changes the image, only the work.
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <vector>

#include "sortboth/geometry.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/slabs.hpp"

namespace sb::detail {

/// Margins that keep every culling stage (groups, runs, the slab pipelines' cull
/// distances) conservative against GPU rounding: screen pixels and window depth.
inline constexpr float kCullPixelMargin = 2.0f;
inline constexpr float kCullDepthMargin = 1e-5f;

/// One draw call: a contiguous index range.
struct DrawRange {
  uint32_t firstIndex;
  uint32_t indexCount;
  /// Needs the fragment slab test: some triangle may reach past a slab boundary. Ranges
  /// wholly inside the slab skip it and keep early depth tests (the test would pass anyway).
  bool slabTest = true;
};

/// The draws of one frame: opaque in scene order (merged where contiguous), then
/// translucent back to front by box centre.
struct DrawList {
  std::vector<DrawRange> opaque;
  std::vector<DrawRange> translucent;
  uint32_t groups = 0;
  uint64_t triangles = 0;
};

/// What a render covers.
struct CullRegion {
  glm::mat4 viewProjection;
  glm::mat4 view;
  uint32_t frameWidth;
  uint32_t frameHeight;
  Rect tile;
  DepthSlab slab;
};

/// Builds the draw list for the requested groups (all when ids is empty).
DrawList buildDrawList(const std::vector<DrawGroup>& groups, const std::optional<std::vector<uint32_t>>& ids,
                       const CullRegion& region);

}  // namespace sb::detail
