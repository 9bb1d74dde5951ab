#pragma once
// Camera paths for frame sequences: an orbit, key frames from a JSON file, or a camera
// of the model (glTF). Every rank evaluates the same path, so all see identical cameras.
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/scene.hpp"

namespace sb::cli {

class CameraPath {
 public:
  /// "orbit" (default), "gltf" / "gltf:N" (the model's camera N) or a JSON file
  /// {"keyframes": [{"frame": 0, "azimuth": 30, "elevation": 20, "distance": 1}, ...]}
  /// (optional "pan_right", "pan_up": sb::OrbitView's pan).
  /// Throws sb::Error(InvalidArgument) or sb::LoadError with the reason.
  static CameraPath parse(const std::string& spec);

  /// The camera of frame f of `frames` (an orbit turned orbitOffsetDeg further).
  Camera at(const Scene& scene, uint32_t frame, uint32_t frames, float aspect, float orbitOffsetDeg = 0) const;

 private:
  enum class Kind { Orbit, KeyFrames, SceneCamera } kind_ = Kind::Orbit;
  struct Key {
    double frame;
    OrbitView view;
  };
  std::vector<Key> keys_;
  uint32_t sceneCamera_ = 0;
};

}  // namespace sb::cli
