#pragma once
// A reusable primary command buffer with its fence: record, submit, wait. The buffer is
// only re-recorded after its fence has signalled, so resources it uses stay valid.
#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {

class CommandSubmission {
 public:
  explicit CommandSubmission(VulkanDevice::Impl& device);

  /// Resets and begins the command buffer for one submission.
  const vk::raii::CommandBuffer& begin();
  /// Ends, submits to the device's queue and blocks until the work is done.
  void submitAndWait();

 private:
  VulkanDevice::Impl* device_;
  vk::raii::CommandBuffer commands_{nullptr};
  vk::raii::Fence fence_{nullptr};
};

}  // namespace sb::detail
