#pragma once
// The Vulkan objects behind sb::VulkanDevice, shared by the library's renderers and
// compute kernels. Members are declared in creation order, so they are destroyed in
// reverse: the debug messenger outlives the device and still sees its leak reports.
#include <string>

#include "sortboth/vulkan_device.hpp"
#include "vk/vulkan.hpp"

namespace sb {

struct VulkanDevice::Impl {
  ValidationLog* log = nullptr;  // may be null: messages then only go to stderr
  bool validation = false;
  vk::raii::Context context;
  vk::raii::Instance instance{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger{nullptr};
  vk::raii::PhysicalDevice physicalDevice{nullptr};
  std::string name;
  uint32_t queueFamily = 0;
  vk::PhysicalDeviceMemoryProperties memoryProperties;
  bool int64Atomics = false;        // shaderInt64 + shaderBufferInt64Atomics enabled
  bool cullDistance = false;        // shaderCullDistance enabled (slab renders cull whole triangles outside the slab)
  bool pipelineStatistics = false;  // pipelineStatisticsQuery enabled (vertex shader invocations in RenderStats)
  vk::raii::Device device{nullptr};
  vk::raii::Queue queue{nullptr};
  vk::raii::CommandPool commandPool{nullptr};
};

namespace detail {

/// Creates the instance (with validation and its messenger when asked).
void createInstance(VulkanDevice::Impl& impl);

/// Picks the physical device: SB_VK_DEVICE-style selector (index or name substring),
/// else lavapipe, else the first. Throws sb::Error(Vulkan) listing what exists.
vk::raii::PhysicalDevice choosePhysicalDevice(const vk::raii::Instance& instance, const std::string& selector);

}  // namespace detail
}  // namespace sb
