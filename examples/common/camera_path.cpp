#include "common/camera_path.hpp"

#include <cmath>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sortboth/error.hpp"

namespace sb::cli {

CameraPath CameraPath::parse(const std::string& spec) {
  CameraPath path;
  if (spec.empty() || spec == "orbit") return path;
  if (spec == "gltf" || spec.rfind("gltf:", 0) == 0) {
    path.kind_ = Kind::SceneCamera;
    if (spec.size() > 5) {
      try {
        path.sceneCamera_ = static_cast<uint32_t>(std::stoul(spec.substr(5)));
      } catch (const std::exception&) {
        throw Error(ErrorCode::InvalidArgument, "invalid camera '" + spec + "' (expected gltf:N)");
      }
    }
    return path;
  }
  std::ifstream file(spec);
  if (!file) throw LoadError(spec, "cannot read the camera path (expected orbit, gltf[:N] or a JSON file)");
  try {
    const nlohmann::json j = nlohmann::json::parse(file);
    for (const auto& k : j.at("keyframes")) {
      Key key{k.at("frame").get<double>(),
              {k.value("azimuth", 30.0f), k.value("elevation", 20.0f), k.value("distance", 1.0f),
               k.value("pan_right", 0.0f), k.value("pan_up", 0.0f)}};
      // Values a user typed: bad ones are bad arguments (exit 2), not an unreadable file.
      auto refuse = [&](const std::string& why) {
        return Error(ErrorCode::InvalidArgument, "camera path " + spec + ": " + why);
      };
      if (!(key.view.distanceScale > 0.0f)) throw refuse("key frame distance must be positive");
      // 1e39 reads as an infinite float: every value must stay finite (and the distance sane).
      if (!std::isfinite(key.frame) || !std::isfinite(key.view.azimuthDeg) || !std::isfinite(key.view.elevationDeg) ||
          !(key.view.distanceScale <= 1e6f) || !(std::abs(key.view.panRight) <= 1e6f) ||
          !(std::abs(key.view.panUp) <= 1e6f)) {
        throw refuse("key frame values must be finite numbers (distance and pans at most 1e6)");
      }
      path.keys_.push_back(key);
    }
  } catch (const nlohmann::json::exception& e) {
    throw LoadError(spec, std::string("not a camera path: ") + e.what());
  }
  if (path.keys_.empty()) throw LoadError(spec, "the camera path has no key frames");
  std::sort(path.keys_.begin(), path.keys_.end(), [](const Key& a, const Key& b) { return a.frame < b.frame; });
  path.kind_ = Kind::KeyFrames;
  return path;
}

Camera CameraPath::at(const Scene& scene, uint32_t frame, uint32_t frames, float aspect, float orbitOffsetDeg) const {
  switch (kind_) {
    case Kind::Orbit: {
      const float azimuth = 30.0f + 360.0f * float(frame) / float(std::max(frames, 1u)) + orbitOffsetDeg;
      return Camera::orbit(scene.bounds, {azimuth, 20.0f, 1.0f}, aspect);
    }
    case Kind::SceneCamera:
      if (sceneCamera_ >= scene.cameras.size()) {
        throw Error(ErrorCode::InvalidArgument, "camera gltf:" + std::to_string(sceneCamera_) + ": the model has " +
                                                    std::to_string(scene.cameras.size()) + " camera(s)");
      }
      return Camera::fromSceneCamera(scene.cameras[sceneCamera_], scene.bounds, aspect);
    case Kind::KeyFrames: {
      // Linear between key frames, held before the first and after the last.
      const double f = frame;
      if (f <= keys_.front().frame) return Camera::orbit(scene.bounds, keys_.front().view, aspect);
      if (f >= keys_.back().frame) return Camera::orbit(scene.bounds, keys_.back().view, aspect);
      size_t i = 1;
      while (keys_[i].frame < f) ++i;
      const Key& a = keys_[i - 1];
      const Key& b = keys_[i];
      const auto t = static_cast<float>((f - a.frame) / (b.frame - a.frame));
      const OrbitView v{a.view.azimuthDeg + t * (b.view.azimuthDeg - a.view.azimuthDeg),
                        a.view.elevationDeg + t * (b.view.elevationDeg - a.view.elevationDeg),
                        a.view.distanceScale + t * (b.view.distanceScale - a.view.distanceScale),
                        a.view.panRight + t * (b.view.panRight - a.view.panRight),
                        a.view.panUp + t * (b.view.panUp - a.view.panUp)};
      return Camera::orbit(scene.bounds, v, aspect);
    }
  }
  return {};
}

}  // namespace sb::cli
