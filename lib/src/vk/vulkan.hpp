#pragma once
// The one place that includes Vulkan-Hpp, so every file sees the same configuration.
// vk::raii gives each handle exactly one owner, and its calls throw vk::SystemError
// naming the failing call in release builds too (no VULKAN_HPP_NO_EXCEPTIONS).
#define VULKAN_HPP_NO_CONSTRUCTORS  // designated initialisers for Vulkan structs
#include <vulkan/vulkan_raii.hpp>

#include <string>
#include <utility>

#include "sortboth/error.hpp"

namespace sb::detail {

/// Runs fn and turns Vulkan-Hpp's exceptions into sb::Error(Vulkan) with context.
template <typename Fn>
decltype(auto) translateVulkanErrors(const char* context, Fn&& fn) {
  try {
    return std::forward<Fn>(fn)();
  } catch (const vk::SystemError& e) {
    throw Error(ErrorCode::Vulkan, std::string(context) + ": " + e.what());
  } catch (const vk::Error& e) {
    throw Error(ErrorCode::Vulkan, std::string(context) + ": " + e.what());
  }
}

}  // namespace sb::detail
