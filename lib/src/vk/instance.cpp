// Instance creation, validation layer and the debug messenger that reports into a
// caller-owned ValidationLog.
#include <algorithm>
#include <cstdio>
#include <vector>

#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  const bool isError = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0;
  const char* text = data && data->pMessage ? data->pMessage : "(no message)";
  std::fprintf(stderr, "[vulkan validation %s] %s\n", isError ? "error" : "warning", text);
  if (auto* log = static_cast<ValidationLog*>(user)) log->record(isError, text);
  return VK_FALSE;
}

vk::DebugUtilsMessengerCreateInfoEXT messengerInfo(ValidationLog* log) {
  return {
      .messageSeverity =
          vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
      .messageType = vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral |
                     vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
                     vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
      .pfnUserCallback = &onValidationMessage,
      .pUserData = log,
  };
}

}  // namespace

void createInstance(VulkanDevice::Impl& impl) {
  const vk::ApplicationInfo app{.pApplicationName = "sortboth",
                                .applicationVersion = 1,
                                .pEngineName = "sortboth",
                                .engineVersion = 1,
                                .apiVersion = VK_API_VERSION_1_3};
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (impl.validation) {
    const auto available = impl.context.enumerateInstanceLayerProperties();
    const bool found = std::any_of(available.begin(), available.end(), [](const vk::LayerProperties& p) {
      return std::string_view(p.layerName) == kValidationLayer;
    });
    if (!found) {
      throw Error(ErrorCode::Vulkan, std::string("validation was requested but ") + kValidationLayer +
                                         " is not installed (Debian package vulkan-validationlayers)");
    }
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  // Chained into the create info so instance creation and destruction are checked too.
  const vk::DebugUtilsMessengerCreateInfoEXT messenger = messengerInfo(impl.log);
  const vk::InstanceCreateInfo info{
      .pNext = impl.validation ? &messenger : nullptr,
      .pApplicationInfo = &app,
      .enabledLayerCount = static_cast<uint32_t>(layers.size()),
      .ppEnabledLayerNames = layers.data(),
      .enabledExtensionCount = static_cast<uint32_t>(extensions.size()),
      .ppEnabledExtensionNames = extensions.data(),
  };
  impl.instance = vk::raii::Instance(impl.context, info);
  if (impl.validation) impl.messenger = vk::raii::DebugUtilsMessengerEXT(impl.instance, messenger);
}

}  // namespace sb::detail
