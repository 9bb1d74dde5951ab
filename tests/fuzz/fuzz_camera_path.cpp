// libFuzzer target: camera key-frame path JSON, parsed and then sampled at a few frames.
#include "common/camera_path.hpp"
#include "fuzz/fuzz_input.hpp"
#include "sortboth/builtin_scenes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = sb::fuzz::inputFile(data, size, ".json");
  return sb::fuzz::expectCleanOutcome([&] {
    static const sb::Scene scene = sb::makeBuiltinScene("molecule", {.triangles = 200});
    const sb::cli::CameraPath camera = sb::cli::CameraPath::parse(path.string());
    for (uint32_t f = 0; f < 3; ++f) camera.at(scene, f, 3, 1.5f);
  });
}
