#pragma once
// Small scenes and frames the Vulkan tests share: small groups so culling really acts.
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/camera.hpp"
#include "sortboth/renderer.hpp"

namespace sb::test {

inline Scene smallMolecule(const char* name = "molecule", uint64_t triangles = 30000) {
  return makeBuiltinScene(name, {.triangles = triangles, .seed = 3, .groupSize = 300});
}

inline Camera cameraFor(const Scene& scene, uint32_t width, uint32_t height, OrbitView view = {35.0f, 15.0f, 0.9f}) {
  return Camera::orbit(scene.bounds, view, static_cast<float>(width) / static_cast<float>(height));
}

inline RenderRequest frameRequest(uint32_t width, uint32_t height, PixelFormat format = PixelFormat::Rgba8) {
  RenderRequest request;
  request.frameWidth = width;
  request.frameHeight = height;
  request.format = format;
  return request;
}

}  // namespace sb::test
