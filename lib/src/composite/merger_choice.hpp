#pragma once
// Where a node merges the layers its schedule holds: the C++ kernels, the Vulkan compute
// compositor, or (auto) whichever of the two was faster on the first frames.
#include <memory>
#include <vector>

#include "sortboth/composite.hpp"
#include "sortboth/compute_device.hpp"

namespace sb::detail {

class MergerChoice {
 public:
  /// Gpu and Auto need a device (Auto without one is the CPU); throws sb::Error otherwise.
  MergerChoice(ComputeDevice where, VulkanDevice* device);
  ~MergerChoice();
  MergerChoice(MergerChoice&&) noexcept;
  MergerChoice& operator=(MergerChoice&&) noexcept;

  /// What this frame's CompositeJob::merger is: null for the C++ kernels. While auto is
  /// still deciding, a merger that runs every merge on both, times them and returns the
  /// C++ result (the two are identical).
  LayerMerger* forFrame();
  /// Ends a frame's compositing; after the trial frames auto keeps the faster device.
  void endFrame();
  /// Cpu or Gpu once decided; Auto while trying.
  ComputeDevice chosen() const { return chosen_; }

 private:
  class Measuring;
  std::unique_ptr<GpuLayerCompositor> gpu_;
  std::unique_ptr<Measuring> measuring_;
  ComputeDevice chosen_;
};

}  // namespace sb::detail
