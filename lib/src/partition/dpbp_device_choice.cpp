// DPBP on whichever device is faster for this scene and frame size, decided by timing
// both on the first frames (their outputs are identical, so either result serves).
#include <algorithm>
#include <chrono>

#include "partition/bisection.hpp"
#include "sortboth/error.hpp"

namespace sb {
namespace {

class MeasuredDpbpPartitioner final : public Partitioner {
 public:
  MeasuredDpbpPartitioner(std::unique_ptr<Partitioner> cpu, std::unique_ptr<Partitioner> gpu)
      : cpu_(std::move(cpu)), gpu_(std::move(gpu)) {}
  const char* name() const override { return chosen_ ? chosen_->name() : "dpbp-auto"; }
  PartitionerCapabilities capabilities() const override { return cpu_->capabilities(); }

  Partition partition(const PartitionRequest& request) override {
    if (chosen_) return chosen_->partition(request);
    const auto time = [&](Partitioner& p, Partition& out) {
      const auto start = std::chrono::steady_clock::now();
      out = p.partition(request);
      return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    };
    Partition fromCpu, fromGpu;
    cpuMs_.push_back(time(*cpu_, fromCpu));
    gpuMs_.push_back(time(*gpu_, fromGpu));
    if (cpuMs_.size() >= kTrials) {
      std::sort(cpuMs_.begin(), cpuMs_.end());
      std::sort(gpuMs_.begin(), gpuMs_.end());
      chosen_ = cpuMs_[kTrials / 2] <= gpuMs_[kTrials / 2] ? cpu_.get() : gpu_.get();
    }
    return fromCpu;
  }

 private:
  static constexpr size_t kTrials = 3;  // the first frames, after which the median decides
  std::unique_ptr<Partitioner> cpu_, gpu_;
  Partitioner* chosen_ = nullptr;
  std::vector<double> cpuMs_, gpuMs_;
};

}  // namespace

ComputeDevice parseComputeDevice(const std::string& text) {
  if (text == "auto") return ComputeDevice::Auto;
  if (text == "cpu") return ComputeDevice::Cpu;
  if (text == "gpu") return ComputeDevice::Gpu;
  throw Error(ErrorCode::InvalidArgument, "a compute device must be auto, cpu or gpu, got '" + text + "'");
}

const char* computeDeviceName(ComputeDevice device) {
  switch (device) {
    case ComputeDevice::Auto:
      return "auto";
    case ComputeDevice::Cpu:
      return "cpu";
    case ComputeDevice::Gpu:
      return "gpu";
  }
  return "auto";
}

std::unique_ptr<Partitioner> makeDpbpPartitioner(ComputeDevice where, VulkanDevice* device) {
  if (where == ComputeDevice::Cpu || (where == ComputeDevice::Auto && device == nullptr))
    return makePartitioner("dpbp");
  if (where == ComputeDevice::Gpu) return makePartitioner("dpbp-gpu", device);
  return std::make_unique<MeasuredDpbpPartitioner>(makePartitioner("dpbp"), makePartitioner("dpbp-gpu", device));
}

}  // namespace sb
