// MergerChoice: auto runs every merge of the first frames on both devices and keeps the
// one whose median per-frame time is lower, as makeDpbpPartitioner(auto) does for DPBP.
#include "composite/merger_choice.hpp"

#include <algorithm>
#include <chrono>

#include "sortboth/error.hpp"
#include "support/stopwatch.hpp"
#include "support/statistics.hpp"

namespace sb::detail {
namespace {

constexpr size_t kTrialFrames = 3;

}  // namespace

class MergerChoice::Measuring final : public LayerMerger {
 public:
  explicit Measuring(GpuLayerCompositor& gpu) : gpu_(gpu) {}
  Image merge(const std::vector<Image>& frontToBack, CompositeMode mode) override {
    auto start = std::chrono::steady_clock::now();
    Image fromCpu = compositeReference(frontToBack, mode);
    cpuMs_ += msSince(start);
    start = std::chrono::steady_clock::now();
    const Image fromGpu = gpu_.composite(frontToBack, mode);
    gpuMs_ += msSince(start);
    return fromCpu;
  }
  void endFrame() {
    cpuFrames_.push_back(cpuMs_);
    gpuFrames_.push_back(gpuMs_);
    cpuMs_ = gpuMs_ = 0;
  }
  bool decided() const { return cpuFrames_.size() >= kTrialFrames; }
  bool gpuFaster() const { return median(gpuFrames_) < median(cpuFrames_); }

 private:
  GpuLayerCompositor& gpu_;
  double cpuMs_ = 0, gpuMs_ = 0;
  std::vector<double> cpuFrames_, gpuFrames_;
};

MergerChoice::MergerChoice(ComputeDevice where, VulkanDevice* device) : chosen_(where) {
  if (where == ComputeDevice::Cpu || (where == ComputeDevice::Auto && !device)) {
    chosen_ = ComputeDevice::Cpu;
    return;
  }
  if (!device) throw Error(ErrorCode::InvalidArgument, "compositing on the GPU needs a Vulkan device");
  gpu_ = std::make_unique<GpuLayerCompositor>(*device);
  if (where == ComputeDevice::Auto) measuring_ = std::make_unique<Measuring>(*gpu_);
}

MergerChoice::~MergerChoice() = default;
MergerChoice::MergerChoice(MergerChoice&&) noexcept = default;
MergerChoice& MergerChoice::operator=(MergerChoice&&) noexcept = default;

LayerMerger* MergerChoice::forFrame() {
  if (chosen_ == ComputeDevice::Gpu) return gpu_.get();
  if (chosen_ == ComputeDevice::Auto) return measuring_.get();
  return nullptr;
}

void MergerChoice::endFrame() {
  if (chosen_ != ComputeDevice::Auto) return;
  measuring_->endFrame();
  if (!measuring_->decided()) return;
  chosen_ = measuring_->gpuFaster() ? ComputeDevice::Gpu : ComputeDevice::Cpu;
  measuring_.reset();
  if (chosen_ == ComputeDevice::Cpu) gpu_.reset();
}

}  // namespace sb::detail
