// sb::VulkanDevice: instance, device, queue and command pool, created in that order.
#include <mutex>
#include <cstdlib>

#include "sortboth/process_tuning.hpp"
#include "vk/vulkan_device_impl.hpp"

namespace sb {
namespace {

std::optional<std::string> environment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  return std::string(value);
}

uint32_t findQueueFamily(const vk::raii::PhysicalDevice& physical, const std::string& name) {
  const auto families = physical.getQueueFamilyProperties();
  const auto wanted = vk::QueueFlagBits::eGraphics | vk::QueueFlagBits::eCompute;
  for (uint32_t i = 0; i < families.size(); ++i) {
    if ((families[i].queueFlags & wanted) == wanted) return i;
  }
  throw Error(ErrorCode::Vulkan, "device '" + name + "' has no queue family with graphics and compute");
}

void createDevice(VulkanDevice::Impl& impl) {
  const auto features =
      impl.physicalDevice.getFeatures2<vk::PhysicalDeviceFeatures2, vk::PhysicalDeviceVulkan12Features,
                                       vk::PhysicalDeviceVulkan13Features>();
  const auto& supported13 = features.get<vk::PhysicalDeviceVulkan13Features>();
  const auto& supported12 = features.get<vk::PhysicalDeviceVulkan12Features>();
  // 64-bit integers and atomics for the DPBP kernels' exact sums, where the device has them.
  impl.int64Atomics =
      features.get<vk::PhysicalDeviceFeatures2>().features.shaderInt64 && supported12.shaderBufferInt64Atomics;
  impl.cullDistance = features.get<vk::PhysicalDeviceFeatures2>().features.shaderCullDistance;
  impl.pipelineStatistics = features.get<vk::PhysicalDeviceFeatures2>().features.pipelineStatisticsQuery;
  // maintenance4: glslang's Vulkan 1.3 SPIR-V declares compute sizes with LocalSizeId.
  if (!supported13.dynamicRendering || !supported13.synchronization2 || !supported13.maintenance4) {
    throw Error(ErrorCode::Vulkan,
                "device '" + impl.name + "' lacks dynamicRendering, synchronization2 or maintenance4 (Vulkan 1.3)");
  }
  vk::PhysicalDeviceVulkan13Features enabled13{
      .synchronization2 = VK_TRUE, .dynamicRendering = VK_TRUE, .maintenance4 = VK_TRUE};
  vk::PhysicalDeviceVulkan12Features enabled12{.pNext = &enabled13,
                                               .shaderBufferInt64Atomics = impl.int64Atomics ? VK_TRUE : VK_FALSE};
  vk::PhysicalDeviceFeatures2 enabled{.pNext = &enabled12};
  enabled.features.shaderInt64 = impl.int64Atomics ? VK_TRUE : VK_FALSE;
  enabled.features.shaderCullDistance = impl.cullDistance ? VK_TRUE : VK_FALSE;
  enabled.features.pipelineStatisticsQuery = impl.pipelineStatistics ? VK_TRUE : VK_FALSE;
  const float priority = 1.0f;
  const vk::DeviceQueueCreateInfo queueInfo{
      .queueFamilyIndex = impl.queueFamily, .queueCount = 1, .pQueuePriorities = &priority};
  const vk::DeviceCreateInfo info{.pNext = &enabled, .queueCreateInfoCount = 1, .pQueueCreateInfos = &queueInfo};
  impl.device = vk::raii::Device(impl.physicalDevice, info);
  impl.queue = impl.device.getQueue(impl.queueFamily, 0);
  impl.commandPool = vk::raii::CommandPool(
      impl.device, {.flags = vk::CommandPoolCreateFlagBits::eResetCommandBuffer, .queueFamilyIndex = impl.queueFamily});
}

}  // namespace

namespace {

// Devices are made and destroyed one at a time in a process: the validation layer crashed
// (inside its vkGetDeviceProcAddr) when ranks on threads created theirs at once.
std::mutex& deviceLifetimeMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

VulkanDevice::VulkanDevice(const VulkanDeviceOptions& options) : impl_(std::make_unique<Impl>()) {
  const std::lock_guard lock(deviceLifetimeMutex());
  impl_->log = options.log;
  impl_->validation = options.validation.value_or(environment("SB_VALIDATION").value_or("0") == "1");
  const std::string selector = options.device.value_or(environment("SB_VK_DEVICE").value_or(""));
  detail::translateVulkanErrors("creating the Vulkan device", [&] {
    detail::createInstance(*impl_);
    impl_->physicalDevice = detail::choosePhysicalDevice(impl_->instance, selector);
    impl_->name = impl_->physicalDevice.getProperties().deviceName.data();
    impl_->queueFamily = findQueueFamily(impl_->physicalDevice, impl_->name);
    impl_->memoryProperties = impl_->physicalDevice.getMemoryProperties();
    createDevice(*impl_);
    if (options.tuneAllocatorForCpuDevice &&
        impl_->physicalDevice.getProperties().deviceType == vk::PhysicalDeviceType::eCpu) {
      sb::keepFreedMemoryMapped();
    }
  });
}

VulkanDevice::~VulkanDevice() {
  if (!impl_) return;  // moved from
  if (*impl_->device) impl_->device.waitIdle();
  const std::lock_guard lock(deviceLifetimeMutex());
  impl_.reset();
}
VulkanDevice::VulkanDevice(VulkanDevice&&) noexcept = default;
VulkanDevice& VulkanDevice::operator=(VulkanDevice&&) noexcept = default;

const std::string& VulkanDevice::deviceName() const { return impl_->name; }
bool VulkanDevice::validationEnabled() const { return impl_->validation; }

}  // namespace sb
