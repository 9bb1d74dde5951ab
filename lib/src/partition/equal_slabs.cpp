// Equal eye-space depth slabs of a scene's bounds, as shared window-depth boundaries.
#include <string>

#include "sortboth/error.hpp"
#include "sortboth/slabs.hpp"

namespace sb {

std::vector<float> equalSlabBoundaries(const Camera& camera, const Aabb& bounds, uint32_t count) {
  if (count == 0) throw Error(ErrorCode::InvalidArgument, "slab count must be at least 1");
  const glm::vec2 range = camera.eyeDistanceRange(bounds);
  const float nearest = std::max(range.x, camera.nearPlane);
  const float farthest = std::min(range.y, camera.farPlane);
  std::vector<float> boundaries(count + 1);
  boundaries.front() = -std::numeric_limits<float>::infinity();
  boundaries.back() = std::numeric_limits<float>::infinity();
  for (uint32_t i = 1; i < count; ++i) {
    const float d = nearest + (farthest - nearest) * static_cast<float>(i) / static_cast<float>(count);
    boundaries[i] = camera.windowDepth(d);
  }
  return boundaries;
}

DepthSlab equalSlab(const Camera& camera, const Aabb& bounds, uint32_t index, uint32_t count) {
  if (index >= count) {
    throw Error(ErrorCode::InvalidArgument, "slab " + std::to_string(index) + "/" + std::to_string(count) +
                                                " is out of range (0.." + std::to_string(count == 0 ? 0 : count - 1) +
                                                ")");
  }
  const std::vector<float> b = equalSlabBoundaries(camera, bounds, count);
  return {b[index], b[index + 1]};
}

DepthSlab slabFromEyeDistances(const Camera& camera, float nearDistance, float farDistance) {
  if (!(nearDistance < farDistance)) {
    throw Error(ErrorCode::InvalidArgument,
                "slab range needs NEAR < FAR, got " + std::to_string(nearDistance) + "," + std::to_string(farDistance));
  }
  return {camera.windowDepth(nearDistance), camera.windowDepth(farDistance)};
}

}  // namespace sb
