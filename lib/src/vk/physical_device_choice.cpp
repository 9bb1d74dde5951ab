// Which physical device a rank uses: lavapipe by default, SB_VK_DEVICE to override.
#include <algorithm>
#include <cctype>
#include <string>

#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

vk::raii::PhysicalDevice choosePhysicalDevice(const vk::raii::Instance& instance, const std::string& selector) {
  vk::raii::PhysicalDevices devices(instance);
  if (devices.empty())
    throw Error(ErrorCode::Vulkan, "no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");
  std::string list;
  for (size_t i = 0; i < devices.size(); ++i) {
    list += (i ? ", " : "") + std::to_string(i) + ": " + std::string(devices[i].getProperties().deviceName.data());
  }
  const bool isIndex = !selector.empty() &&
                       std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); });
  if (isIndex) {
    const size_t index = std::stoul(selector);
    if (index >= devices.size())
      throw Error(ErrorCode::Vulkan, "SB_VK_DEVICE=" + selector + " is out of range; devices: " + list);
    return std::move(devices[index]);
  }
  const std::string wanted = lower(selector.empty() ? "llvmpipe" : selector);
  for (auto& device : devices) {
    if (lower(device.getProperties().deviceName.data()).find(wanted) != std::string::npos) return std::move(device);
  }
  if (!selector.empty())
    throw Error(ErrorCode::Vulkan, "no Vulkan device matches SB_VK_DEVICE=" + selector + "; devices: " + list);
  return std::move(devices.front());
}

}  // namespace sb::detail
