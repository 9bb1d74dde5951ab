// Orbit cameras and the eye-distance <-> window-depth relation used by slabs.
#include "sortboth/camera.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace sb {

float Camera::windowDepth(float eyeDistance) const {
  const glm::vec4 clip = projection * glm::vec4(0.0f, 0.0f, -eyeDistance, 1.0f);
  return clip.z / clip.w;
}

namespace {

template <typename Box>
glm::vec2 cornerEyeDistances(const glm::mat4& view, const Box& box) {
  glm::vec2 range{std::numeric_limits<float>::max(), std::numeric_limits<float>::lowest()};
  for (int i = 0; i < 8; ++i) {
    const float d = -(view * glm::vec4(box.corner(i), 1.0f)).z;
    range = {std::min(range.x, d), std::max(range.y, d)};
  }
  return range;
}

}  // namespace

glm::vec2 Camera::eyeDistanceRange(const Aabb& box) const { return cornerEyeDistances(view, box); }
glm::vec2 Camera::eyeDistanceRange(const OrientedBox& box) const { return cornerEyeDistances(view, box); }

Camera Camera::orbit(const Aabb& bounds, const OrbitView& orbitView, float aspect, float fovyDeg) {
  const glm::vec3 center = bounds.empty() ? glm::vec3(0.0f) : bounds.center();
  const float radius = bounds.empty() ? 1.0f : std::max(glm::length(bounds.extent()) * 0.5f, 1e-6f);
  const float fovy = glm::radians(fovyDeg);
  const float fovx = 2.0f * std::atan(std::tan(fovy * 0.5f) * aspect);
  // At this distance the bounding sphere touches the narrower side of the view.
  const float fitDistance = radius / std::sin(std::min(fovy, fovx) * 0.5f);
  const float distance = fitDistance * orbitView.distanceScale;
  const float az = glm::radians(orbitView.azimuthDeg);
  const float el = glm::radians(std::clamp(orbitView.elevationDeg, -89.0f, 89.0f));
  const glm::vec3 direction{std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};

  // Panning moves eye and centre together across the view, so the sphere's depth range
  // (and near/far) stays the same.
  const glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), direction));
  const glm::vec3 up = glm::cross(direction, right);
  const glm::vec3 target = center + (right * orbitView.panRight + up * orbitView.panUp) * radius;

  Camera camera;
  camera.view = glm::lookAt(target + direction * distance, target, glm::vec3(0, 1, 0));
  camera.nearPlane = std::max(distance - radius * 1.02f, radius * 0.01f);
  camera.farPlane = distance + radius * 1.02f;
  camera.projection = glm::perspectiveRH_ZO(fovy, aspect, camera.nearPlane, camera.farPlane);
  camera.projection[1][1] *= -1.0f;  // Vulkan's window y points down
  return camera;
}

Camera Camera::fromSceneCamera(const SceneCamera& sceneCamera, const Aabb& bounds, float aspect) {
  Camera camera;
  camera.view = sceneCamera.view;
  const glm::vec2 range = camera.eyeDistanceRange(bounds);
  const float radius = bounds.empty() ? 1.0f : glm::length(bounds.extent()) * 0.5f;
  camera.nearPlane = sceneCamera.znear > 0.0f ? sceneCamera.znear : std::max(range.x, radius * 1e-3f);
  camera.farPlane =
      sceneCamera.zfar > camera.nearPlane ? sceneCamera.zfar : std::max(range.y * 1.02f, camera.nearPlane * 2.0f);
  const float fovy = sceneCamera.yfovRadians > 0.0f ? sceneCamera.yfovRadians : glm::radians(40.0f);
  camera.projection = glm::perspectiveRH_ZO(fovy, aspect, camera.nearPlane, camera.farPlane);
  camera.projection[1][1] *= -1.0f;
  return camera;
}

}  // namespace sb
