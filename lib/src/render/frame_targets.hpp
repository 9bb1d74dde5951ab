#pragma once
// The frame-sized colour and depth attachments and the readback buffers, reused across
// renders of the same frame size and format (tiles share one frame-sized target). On a CPU
// device the colour attachment is a linear image the host reads in place (no copy).
#include <optional>

#include "vk/memory.hpp"

namespace sb::detail {

class FrameTargets {
 public:
  explicit FrameTargets(VulkanDevice::Impl& device) : device_(&device) {}

  /// Makes sure attachments of width x height and colorFormat exist.
  void prepare(uint32_t width, uint32_t height, vk::Format colorFormat);
  /// Makes sure the readback buffers hold colorBytes and depthBytes.
  void prepareReadback(vk::DeviceSize colorBytes, vk::DeviceSize depthBytes);

  DeviceImage& color() { return *color_; }
  DeviceImage& depth() { return *depth_; }
  HostBuffer& colorReadback() { return colorReadback_; }
  HostBuffer& depthReadback() { return depthReadback_; }

 private:
  VulkanDevice::Impl* device_;
  std::optional<DeviceImage> color_;
  std::optional<DeviceImage> depth_;
  HostBuffer colorReadback_;
  HostBuffer depthReadback_;
};

}  // namespace sb::detail
