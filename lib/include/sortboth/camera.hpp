#pragma once
// A pinhole camera in Vulkan conventions: right-handed eye space looking down -z,
// window depth in [0, 1], row 0 of the image at the top.
#include <glm/glm.hpp>

#include "sortboth/geometry.hpp"
#include "sortboth/scene.hpp"

namespace sb {

/// Where the camera sits relative to the scene: angles in degrees, distance in units of
/// the distance at which the scene's bounding sphere just fills the view.
struct OrbitView {
  float azimuthDeg = 30.0f;
  float elevationDeg = 20.0f;
  float distanceScale = 1.0f;
  /// The orbit's centre moved in the view plane (right, up), in units of the bounding
  /// sphere's radius: panning.
  float panRight = 0.0f;
  float panUp = 0.0f;
};

/// View and projection of one frame.
struct Camera {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};
  float nearPlane = 0.1f;
  float farPlane = 100.0f;

  /// projection * view, computed once so every renderer of a frame uses identical floats.
  glm::mat4 viewProjection() const { return projection * view; }

  /// Window depth of a point at eye distance d in front of the camera (along -z).
  float windowDepth(float eyeDistance) const;

  /// [nearest, farthest] eye distance of the box's corners (may be negative = behind).
  glm::vec2 eyeDistanceRange(const Aabb& box) const;
  glm::vec2 eyeDistanceRange(const OrientedBox& box) const;

  /// A camera orbiting the box's centre, with near/far hugging its bounding sphere.
  static Camera orbit(const Aabb& bounds, const OrbitView& view, float aspect, float fovyDeg = 40.0f);

  /// A model's own camera; near/far are fitted to bounds where the model leaves them open.
  static Camera fromSceneCamera(const SceneCamera& camera, const Aabb& bounds, float aspect);
};

}  // namespace sb
