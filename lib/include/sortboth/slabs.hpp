#pragma once
// Depth slabs: the [front, back) window-depth interval a sort-last node keeps.
#include <cstdint>
#include <limits>
#include <vector>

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

/// K + 1 window-depth boundaries of K equal eye-space divisions of bounds for camera;
/// element 0 is -inf and element K is +inf so that the slabs cover everything.
std::vector<float> equalSlabBoundaries(const Camera& camera, const Aabb& bounds, uint32_t count);

/// Slab index of count (0 = nearest) from equalSlabBoundaries; throws on index >= count.
DepthSlab equalSlab(const Camera& camera, const Aabb& bounds, uint32_t index, uint32_t count);

/// The slab between two eye distances (near < far); throws when not ordered.
DepthSlab slabFromEyeDistances(const Camera& camera, float nearDistance, float farDistance);

}  // namespace sb
