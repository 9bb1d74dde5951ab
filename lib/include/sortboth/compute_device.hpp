#pragma once
// Where a compute step runs that has both a C++ and a Vulkan compute implementation with
// identical results (DPBP's histograms and scans, the compositing kernels).
#include <string>

namespace sb {

/// cpu: the C++ code; gpu: the Vulkan compute kernels; auto: the first frames run both and
/// time them, then the faster one is kept (docs/performance.md, "CPU or GPU compute").
enum class ComputeDevice { Auto, Cpu, Gpu };

/// Parses "auto", "cpu" or "gpu"; throws sb::Error(InvalidArgument) on anything else.
ComputeDevice parseComputeDevice(const std::string& text);
/// "auto", "cpu" or "gpu".
const char* computeDeviceName(ComputeDevice device);

}  // namespace sb
