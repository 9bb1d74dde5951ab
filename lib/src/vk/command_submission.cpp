#include "vk/command_submission.hpp"

namespace sb::detail {

CommandSubmission::CommandSubmission(VulkanDevice::Impl& device) : device_(&device) {
  commands_ = std::move(vk::raii::CommandBuffers(device.device, {.commandPool = *device.commandPool,
                                                                 .level = vk::CommandBufferLevel::ePrimary,
                                                                 .commandBufferCount = 1})
                            .front());
  fence_ = vk::raii::Fence(device.device, vk::FenceCreateInfo{});
}

const vk::raii::CommandBuffer& CommandSubmission::begin() {
  commands_.reset();
  commands_.begin({.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  return commands_;
}

void CommandSubmission::submitAndWait() {
  commands_.end();
  device_->device.resetFences({*fence_});
  const vk::CommandBuffer cb = *commands_;
  device_->queue.submit(vk::SubmitInfo{.commandBufferCount = 1, .pCommandBuffers = &cb}, *fence_);
  while (device_->device.waitForFences({*fence_}, VK_TRUE, UINT64_MAX) == vk::Result::eTimeout) {}
}

}  // namespace sb::detail
