// libFuzzer target: the calibration JSON files the tools read: performance models
// (sortboth-bench plan --save) and cost calibrations; the first byte picks which.
#include "fuzz/fuzz_input.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/performance_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto path = sb::fuzz::inputFile(data + 1, size - 1, ".json");
  return sb::fuzz::expectCleanOutcome([&] {
    if (data[0] % 2 == 0)
      sb::loadPerformanceModel(path.string());
    else
      sb::loadCostCalibration(path.string());
  });
}
