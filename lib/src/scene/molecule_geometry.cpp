#include "scene/molecule_geometry.hpp"

#include <cmath>

namespace sb::detail {

void appendSphere(Scene& scene, const UnitSphere& unit, const glm::vec3& center, float radius, uint32_t color) {
  const auto base = static_cast<uint32_t>(scene.vertices.size());
  for (const glm::vec3& v : unit.vertices) scene.vertices.push_back({center + v * radius, v, color});
  for (uint32_t i : unit.indices) scene.indices.push_back(base + i);
}

void appendCylinder(Scene& scene, const glm::vec3& a, const glm::vec3& b, float radius, uint32_t color,
                    uint32_t segments) {
  const glm::vec3 axis = b - a;
  const float length = glm::length(axis);
  if (!(length > 0.0f)) return;
  const glm::vec3 dir = axis / length;
  const glm::vec3 helper = std::abs(dir.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  const glm::vec3 u = glm::normalize(glm::cross(dir, helper));
  const glm::vec3 w = glm::cross(dir, u);
  const auto base = static_cast<uint32_t>(scene.vertices.size());
  for (uint32_t s = 0; s < segments; ++s) {
    const float angle = 6.2831853f * static_cast<float>(s) / static_cast<float>(segments);
    const glm::vec3 n = u * std::cos(angle) + w * std::sin(angle);
    scene.vertices.push_back({a + n * radius, n, color});
    scene.vertices.push_back({b + n * radius, n, color});
  }
  for (uint32_t s = 0; s < segments; ++s) {
    const uint32_t s0 = base + 2 * s, s1 = base + 2 * ((s + 1) % segments);
    scene.indices.insert(scene.indices.end(), {s0, s1, s0 + 1, s0 + 1, s1, s1 + 1});
  }
}

}  // namespace sb::detail
