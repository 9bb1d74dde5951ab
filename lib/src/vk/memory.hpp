#pragma once
// Buffers and images with their memory, each one RAII object. Lavapipe has a single
// memory type that is host-visible and device-local at once, so host buffers are used
// directly (no staging copies); on other devices they still work, just slower.
#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {

/// A persistently mapped, host-coherent buffer.
struct HostBuffer {
  // Memory first: members die in reverse, so the buffer is destroyed before its memory.
  vk::raii::DeviceMemory memory{nullptr};
  vk::raii::Buffer buffer{nullptr};
  void* mapped = nullptr;
  vk::DeviceSize size = 0;
  bool hostCached = false;  ///< CPU reads of mapped are as fast as of malloc'd memory
};

/// Creates a mapped buffer of size bytes for usage.
HostBuffer createHostBuffer(VulkanDevice::Impl& device, vk::DeviceSize size, vk::BufferUsageFlags usage);

/// A 2D image in device memory with a view of its whole extent.
struct DeviceImage {
  vk::raii::DeviceMemory memory{nullptr};
  vk::raii::Image image{nullptr};
  vk::raii::ImageView view{nullptr};
  vk::Format format = vk::Format::eUndefined;
  vk::Extent2D extent{};
  /// Linear host images only: the mapped pixels, rowPitch bytes per row from the start.
  const uint8_t* mapped = nullptr;
  vk::DeviceSize rowPitch = 0;
};

/// Creates an optimal-tiling 2D image.
DeviceImage createImage2D(VulkanDevice::Impl& device, vk::Format format, vk::Extent2D extent, vk::ImageUsageFlags usage,
                          vk::ImageAspectFlags aspect);

/// Whether colour attachments of `format` can be linear images the host reads in place:
/// on a CPU device (lavapipe), where that saves the copy into a readback buffer.
bool canReadAttachmentInPlace(const VulkanDevice::Impl& device, vk::Format format);
/// Creates a linear-tiling colour image in mapped host-coherent memory (see above).
DeviceImage createHostImage2D(VulkanDevice::Impl& device, vk::Format format, vk::Extent2D extent,
                              vk::ImageUsageFlags usage);

}  // namespace sb::detail
