#pragma once
// Unit spheres made by subdividing an icosahedron: 20 * 4^level triangles.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace sb::detail {

/// Vertices on the unit sphere (also the normals) and counter-clockwise triangles.
struct UnitSphere {
  std::vector<glm::vec3> vertices;
  std::vector<uint32_t> indices;
};

/// The icosphere of a subdivision level (0 = icosahedron).
UnitSphere makeIcosphere(uint32_t level);

}  // namespace sb::detail
