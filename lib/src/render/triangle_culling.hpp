#pragma once
// Fine culling for tiles and depth slabs: a group crossing a slab or tile boundary still
// has most of its triangles outside. Each group is cut into runs of kRunTriangles
// consecutive triangles (spatially coherent: a sphere, a strip of a mesh) with a box; the
// draw list's ranges are compacted into a second index buffer that keeps, in their
// original order, only the runs whose box can reach the region (the same conservative
// test as group culling), so the image is unchanged (a culled run has no fragment in the
// region) and the work follows the region rather than the groups. For a slab, each kept
// run is also marked whether its box lies wholly inside the slab: those are drawn without
// the fragment slab test (which disables early depth tests and costs about a fifth more).
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "render/group_culling.hpp"
#include "sortboth/scene.hpp"

namespace sb::detail {

class TriangleCuller {
 public:
  /// source: where compact() reads the indices later. Given (the renderer's mapped index
  /// buffer in cached host memory, which outlives the culler), nothing is copied; empty:
  /// the culler keeps its own copy of indices.
  TriangleCuller(const std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices,
                 const std::vector<DrawGroup>& groups, std::span<const uint32_t> source = {});
  TriangleCuller(const TriangleCuller&) = delete;  // indices_ may point into ownIndices_
  TriangleCuller& operator=(const TriangleCuller&) = delete;
  /// Whether culling pays for region (a tile or slab smaller than the frame).
  static bool worthIt(const CullRegion& region);
  /// Writes the kept triangles of draws into out (room for every index of draws) and
  /// returns the draws over out; triangles counts the kept ones.
  DrawList compact(const DrawList& draws, const CullRegion& region, uint32_t* out) const;

 private:
  static constexpr uint32_t kRunTriangles = 64;
  struct Run {
    uint32_t firstIndex, indexCount;
    Aabb box;
  };
  std::vector<Run> runs_;  // in index order
  std::vector<uint32_t> ownIndices_;
  std::span<const uint32_t> indices_;
};

}  // namespace sb::detail
