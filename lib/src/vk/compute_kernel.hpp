#pragma once
// One compute shader with its descriptor set layout (N storage buffers at bindings
// 0..N-1), pipeline layout (one push-constant block), pipeline, and one descriptor set.
// The DPBP histogram/scan kernels and the over-compositing kernels are built on it.
#include <cstdint>
#include <span>
#include <vector>

#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {

class ComputeKernel {
 public:
  /// spirv: the embedded shader; storageBuffers: how many buffers it binds;
  /// pushConstantBytes: size of its push-constant block (0 for none).
  ComputeKernel(VulkanDevice::Impl& device, std::span<const uint32_t> spirv, uint32_t storageBuffers,
                uint32_t pushConstantBytes);

  /// Points binding i at buffers[i] (whole buffer). Only between submissions.
  void bindBuffers(std::span<const vk::Buffer> buffers);

  /// Records a dispatch of groups workgroups, with push constants when the kernel has them.
  void record(const vk::raii::CommandBuffer& commands, const void* pushConstants, uint32_t groupsX,
              uint32_t groupsY = 1, uint32_t groupsZ = 1) const;
  /// Records a dispatch whose size the device reads from buffer at offset (VkDispatchIndirectCommand).
  void recordIndirect(const vk::raii::CommandBuffer& commands, const void* pushConstants, vk::Buffer buffer,
                      vk::DeviceSize offset) const;

 private:
  void bindAndPush(const vk::raii::CommandBuffer& commands, const void* pushConstants) const;

  VulkanDevice::Impl* device_;
  uint32_t storageBuffers_;
  uint32_t pushConstantBytes_;
  vk::raii::DescriptorSetLayout setLayout_{nullptr};
  vk::raii::PipelineLayout pipelineLayout_{nullptr};
  vk::raii::Pipeline pipeline_{nullptr};
  vk::raii::DescriptorPool pool_{nullptr};
  vk::raii::DescriptorSet set_{nullptr};
};

}  // namespace sb::detail
