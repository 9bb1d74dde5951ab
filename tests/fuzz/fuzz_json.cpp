// libFuzzer target: the JSON inputs of the tools: camera key-frame paths, performance
// models (calibration) and cost calibrations; the first byte picks which.
#include "common/camera_path.hpp"
#include "fuzz/fuzz_input.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/performance_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto path = sb::fuzz::inputFile(data + 1, size - 1, ".json");
  return sb::fuzz::expectCleanOutcome([&] {
    switch (data[0] % 3) {
      case 0: {
        static const sb::Scene scene = sb::makeBuiltinScene("molecule", {.triangles = 200});
        const sb::cli::CameraPath camera = sb::cli::CameraPath::parse(path.string());
        for (uint32_t f = 0; f < 3; ++f) camera.at(scene, f, 3, 1.5f);
        break;
      }
      case 1:
        sb::loadPerformanceModel(path.string());
        break;
      default:
        sb::loadCostCalibration(path.string());
        break;
    }
  });
}
