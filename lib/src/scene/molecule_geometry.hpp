#pragma once
// Atoms and bonds as triangles: instanced unit icospheres and open cylinders.
#include <cstdint>
#include <glm/glm.hpp>

#include "scene/icosphere.hpp"
#include "sortboth/scene.hpp"

namespace sb::detail {

/// Appends one sphere (a scaled copy of unit) to the scene's mesh.
void appendSphere(Scene& scene, const UnitSphere& unit, const glm::vec3& center, float radius, uint32_t color);

/// Appends an open cylinder of `segments` sides from a to b.
void appendCylinder(Scene& scene, const glm::vec3& a, const glm::vec3& b, float radius, uint32_t color,
                    uint32_t segments);

}  // namespace sb::detail
