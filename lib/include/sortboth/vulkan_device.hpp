#pragma once
// The Vulkan instance, device and queue a rank renders and computes with.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace sb {

/// Collects the messages of the Vulkan validation layer. Owned by the caller so it can
/// be inspected after the device is gone (leak reports arrive at destruction).
class ValidationLog {
 public:
  /// Records one message; called from the layer's callback (thread-safe).
  void record(bool isError, const std::string& message);
  /// Every message so far.
  std::vector<std::string> messages() const;
  /// Number of errors and warnings recorded.
  size_t issueCount() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

/// How to create a VulkanDevice. Unset fields come from the environment:
/// SB_VALIDATION=1 turns validation on, SB_VK_DEVICE=<index or name substring> picks a device.
struct VulkanDeviceOptions {
  std::optional<bool> validation;     ///< enable VK_LAYER_KHRONOS_validation
  std::optional<std::string> device;  ///< device index or name substring; default: lavapipe
  ValidationLog* log = nullptr;       ///< where validation messages go (also printed to stderr)
  /// On a CPU device (lavapipe), raise glibc's malloc trim threshold for this process.
  /// Without it glibc hands lavapipe's freed scene memory back to the kernel after
  /// every flush and re-faults it on the next, which costs most of a frame's time
  /// (docs/performance.md, "Renderer"). It is process-wide, hence an option.
  bool tuneAllocatorForCpuDevice = true;
};

/// Owns instance, chosen physical device, logical device, one graphics+compute queue
/// and its command pool. Move-only; must outlive every Renderer made from it.
class VulkanDevice {
 public:
  /// Creates the device; throws sb::Error(Vulkan) naming the failing call.
  explicit VulkanDevice(const VulkanDeviceOptions& options = {});
  ~VulkanDevice();
  VulkanDevice(VulkanDevice&&) noexcept;
  VulkanDevice& operator=(VulkanDevice&&) noexcept;
  VulkanDevice(const VulkanDevice&) = delete;
  VulkanDevice& operator=(const VulkanDevice&) = delete;

  /// The physical device's name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& deviceName() const;
  /// True when validation layers are active.
  bool validationEnabled() const;

  struct Impl;
  /// Internal: the Vulkan objects, for the library's own renderers and kernels.
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
