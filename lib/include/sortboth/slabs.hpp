#pragma once
// Depth slabs: the [front, back) window-depth interval a sort-last node keeps.
#include <cstdint>
#include <limits>
#include <vector>

#include "sortboth/scene.hpp"

#include "sortboth/camera.hpp"
#include "sortboth/geometry.hpp"

namespace sb {

/// A node keeps a fragment when front <= window depth < back. Neighbouring slabs must
/// share the identical float as boundary, which makes the decomposition exact.
struct DepthSlab {
  float front = -std::numeric_limits<float>::infinity();
  float back = std::numeric_limits<float>::infinity();
  /// True when the slab removes anything (i.e. is not the whole depth range).
  bool limited() const {
    return front != -std::numeric_limits<float>::infinity() || back != std::numeric_limits<float>::infinity();
  }
};

/// The sort-last split of a tile (or frame) into depth slabs, one per node.
struct SlabPartition {
  std::vector<DepthSlab> slabs;               ///< nearest first; neighbours share boundaries bit for bit
  std::vector<std::vector<uint32_t>> groups;  ///< per slab: the draw groups whose depth range reaches it
  std::vector<uint64_t> triangles;  ///< per slab, estimated: the eighths of each group's depth range inside it
  uint64_t trianglesInTile = 0;
  double overlapMeasured = 1.0;   ///< sum of slab triangles / triangles in the tile
  double overlapPredicted = 1.0;  ///< eq. 5.5.5 along depth: sum_i (D_i + d) / D, d = mean group depth
  double imbalance = 0.0;         ///< as for tiles, over triangles / capability
};

/// Splits the eye-space depth range of the groups (all, or `groups`) that reach `tile`
/// into capability.size() slabs whose triangle counts follow the capabilities, with DPBP's
/// machinery on the depth axis (buckets, prefix sums, partition-rate tree). A group
/// crossing a boundary goes to both slabs; the renderer's slab test splits it exactly.
SlabPartition partitionSlabs(const Scene& scene, const Camera& camera, uint32_t frameWidth, uint32_t frameHeight,
                             const Rect& tile, const std::vector<float>& capability,
                             const std::vector<uint32_t>* groups = nullptr);

/// K + 1 window-depth boundaries of K equal eye-space divisions of bounds for camera;
/// element 0 is -inf and element K is +inf so that the slabs cover everything.
std::vector<float> equalSlabBoundaries(const Camera& camera, const Aabb& bounds, uint32_t count);

/// Slab index of count (0 = nearest) from equalSlabBoundaries; throws on index >= count.
DepthSlab equalSlab(const Camera& camera, const Aabb& bounds, uint32_t index, uint32_t count);

/// The slab between two eye distances (near < far); throws when not ordered.
DepthSlab slabFromEyeDistances(const Camera& camera, float nearDistance, float farDistance);

}  // namespace sb
