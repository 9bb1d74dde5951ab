#include "vk/memory.hpp"

namespace sb::detail {
namespace {

uint32_t findMemoryType(const VulkanDevice::Impl& device, uint32_t typeBits, vk::MemoryPropertyFlags required,
                        vk::MemoryPropertyFlags preferred) {
  const auto& props = device.memoryProperties;
  for (int pass = 0; pass < 2; ++pass) {
    const vk::MemoryPropertyFlags wanted = pass == 0 ? required | preferred : required;
    for (uint32_t i = 0; i < props.memoryTypeCount; ++i) {
      if ((typeBits & (1u << i)) && (props.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    }
  }
  throw Error(ErrorCode::Vulkan, "device '" + device.name + "' has no suitable memory type");
}

}  // namespace

HostBuffer createHostBuffer(VulkanDevice::Impl& device, vk::DeviceSize size, vk::BufferUsageFlags usage) {
  HostBuffer result;
  result.size = size;
  result.buffer =
      vk::raii::Buffer(device.device, {.size = size, .usage = usage, .sharingMode = vk::SharingMode::eExclusive});
  const vk::MemoryRequirements req = result.buffer.getMemoryRequirements();
  const uint32_t type = findMemoryType(
      device, req.memoryTypeBits, vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent,
      vk::MemoryPropertyFlagBits::eHostCached);
  result.memory = vk::raii::DeviceMemory(device.device, {.allocationSize = req.size, .memoryTypeIndex = type});
  result.buffer.bindMemory(*result.memory, 0);
  result.mapped = result.memory.mapMemory(0, size);
  result.hostCached = bool(device.physicalDevice.getMemoryProperties().memoryTypes[type].propertyFlags &
                           vk::MemoryPropertyFlagBits::eHostCached);
  return result;
}

namespace {

// A 2D image of one mip level and layer, bound to memory of the wanted properties, with a
// view of its whole extent.
DeviceImage makeImage2D(VulkanDevice::Impl& device, vk::Format format, vk::Extent2D extent, vk::ImageUsageFlags usage,
                        vk::ImageAspectFlags aspect, vk::ImageTiling tiling, vk::MemoryPropertyFlags required,
                        vk::MemoryPropertyFlags preferred) {
  DeviceImage result;
  result.format = format;
  result.extent = extent;
  result.image = vk::raii::Image(device.device, {.imageType = vk::ImageType::e2D,
                                                 .format = format,
                                                 .extent = {extent.width, extent.height, 1},
                                                 .mipLevels = 1,
                                                 .arrayLayers = 1,
                                                 .samples = vk::SampleCountFlagBits::e1,
                                                 .tiling = tiling,
                                                 .usage = usage,
                                                 .sharingMode = vk::SharingMode::eExclusive,
                                                 .initialLayout = vk::ImageLayout::eUndefined});
  const vk::MemoryRequirements req = result.image.getMemoryRequirements();
  const uint32_t type = findMemoryType(device, req.memoryTypeBits, required, preferred);
  result.memory = vk::raii::DeviceMemory(device.device, {.allocationSize = req.size, .memoryTypeIndex = type});
  result.image.bindMemory(*result.memory, 0);
  result.view = vk::raii::ImageView(device.device, {.image = *result.image,
                                                    .viewType = vk::ImageViewType::e2D,
                                                    .format = format,
                                                    .subresourceRange = {aspect, 0, 1, 0, 1}});
  return result;
}

}  // namespace

DeviceImage createImage2D(VulkanDevice::Impl& device, vk::Format format, vk::Extent2D extent, vk::ImageUsageFlags usage,
                          vk::ImageAspectFlags aspect) {
  return makeImage2D(device, format, extent, usage, aspect, vk::ImageTiling::eOptimal,
                     vk::MemoryPropertyFlagBits::eDeviceLocal, {});
}

bool canReadAttachmentInPlace(const VulkanDevice::Impl& device, vk::Format format) {
  if (device.physicalDevice.getProperties().deviceType != vk::PhysicalDeviceType::eCpu) return false;
  const vk::FormatFeatureFlags linear = device.physicalDevice.getFormatProperties(format).linearTilingFeatures;
  return static_cast<bool>(linear & vk::FormatFeatureFlagBits::eColorAttachment);
}

DeviceImage createHostImage2D(VulkanDevice::Impl& device, vk::Format format, vk::Extent2D extent,
                              vk::ImageUsageFlags usage) {
  DeviceImage result =
      makeImage2D(device, format, extent, usage, vk::ImageAspectFlagBits::eColor, vk::ImageTiling::eLinear,
                  vk::MemoryPropertyFlagBits::eHostVisible | vk::MemoryPropertyFlagBits::eHostCoherent,
                  vk::MemoryPropertyFlagBits::eHostCached);
  const vk::SubresourceLayout layout = result.image.getSubresourceLayout({vk::ImageAspectFlagBits::eColor, 0, 0});
  result.mapped = static_cast<const uint8_t*>(result.memory.mapMemory(0, VK_WHOLE_SIZE)) + layout.offset;
  result.rowPitch = layout.rowPitch;
  return result;
}

}  // namespace sb::detail
