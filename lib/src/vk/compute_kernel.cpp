#include "vk/compute_kernel.hpp"

#include <string>

namespace sb::detail {

ComputeKernel::ComputeKernel(VulkanDevice::Impl& device, std::span<const uint32_t> spirv, uint32_t storageBuffers,
                             uint32_t pushConstantBytes)
    : device_(&device), storageBuffers_(storageBuffers), pushConstantBytes_(pushConstantBytes) {
  if (storageBuffers == 0) throw Error(ErrorCode::InvalidArgument, "a compute kernel needs at least one buffer");
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (uint32_t i = 0; i < storageBuffers; ++i) {
    bindings.push_back({.binding = i,
                        .descriptorType = vk::DescriptorType::eStorageBuffer,
                        .descriptorCount = 1,
                        .stageFlags = vk::ShaderStageFlagBits::eCompute});
  }
  setLayout_ = vk::raii::DescriptorSetLayout(
      device.device, {.bindingCount = static_cast<uint32_t>(bindings.size()), .pBindings = bindings.data()});
  const vk::PushConstantRange push{
      .stageFlags = vk::ShaderStageFlagBits::eCompute, .offset = 0, .size = pushConstantBytes};
  const vk::DescriptorSetLayout layouts[] = {*setLayout_};
  pipelineLayout_ = vk::raii::PipelineLayout(device.device, {.setLayoutCount = 1,
                                                             .pSetLayouts = layouts,
                                                             .pushConstantRangeCount = pushConstantBytes ? 1u : 0u,
                                                             .pPushConstantRanges = &push});
  const vk::raii::ShaderModule module(device.device, {.codeSize = spirv.size_bytes(), .pCode = spirv.data()});
  pipeline_ =
      vk::raii::Pipeline(device.device, nullptr,
                         vk::ComputePipelineCreateInfo{
                             .stage = {.stage = vk::ShaderStageFlagBits::eCompute, .module = *module, .pName = "main"},
                             .layout = *pipelineLayout_});
  const vk::DescriptorPoolSize size{.type = vk::DescriptorType::eStorageBuffer, .descriptorCount = storageBuffers};
  pool_ = vk::raii::DescriptorPool(device.device, {.flags = vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                                   .maxSets = 1,
                                                   .poolSizeCount = 1,
                                                   .pPoolSizes = &size});
  set_ = std::move(vk::raii::DescriptorSets(device.device,
                                            {.descriptorPool = *pool_, .descriptorSetCount = 1, .pSetLayouts = layouts})
                       .front());
}

void ComputeKernel::bindBuffers(std::span<const vk::Buffer> buffers) {
  if (buffers.size() != storageBuffers_) {
    throw Error(ErrorCode::InvalidArgument, "compute kernel expects " + std::to_string(storageBuffers_) +
                                                " buffers, got " + std::to_string(buffers.size()));
  }
  std::vector<vk::DescriptorBufferInfo> infos;
  for (const vk::Buffer& b : buffers) infos.push_back({.buffer = b, .offset = 0, .range = VK_WHOLE_SIZE});
  std::vector<vk::WriteDescriptorSet> writes;
  for (uint32_t i = 0; i < storageBuffers_; ++i) {
    writes.push_back({.dstSet = *set_,
                      .dstBinding = i,
                      .descriptorCount = 1,
                      .descriptorType = vk::DescriptorType::eStorageBuffer,
                      .pBufferInfo = &infos[i]});
  }
  device_->device.updateDescriptorSets(writes, {});
}

void ComputeKernel::recordIndirect(const vk::raii::CommandBuffer& commands, const void* pushConstants,
                                   vk::Buffer buffer, vk::DeviceSize offset) const {
  bindAndPush(commands, pushConstants);
  commands.dispatchIndirect(buffer, offset);
}

void ComputeKernel::bindAndPush(const vk::raii::CommandBuffer& commands, const void* pushConstants) const {
  commands.bindPipeline(vk::PipelineBindPoint::eCompute, *pipeline_);
  commands.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *pipelineLayout_, 0, {*set_}, {});
  if (pushConstantBytes_ > 0 && pushConstants != nullptr) {
    commands.getDispatcher()->vkCmdPushConstants(*commands, *pipelineLayout_, VK_SHADER_STAGE_COMPUTE_BIT, 0,
                                                 pushConstantBytes_, pushConstants);
  }
}

void ComputeKernel::record(const vk::raii::CommandBuffer& commands, const void* pushConstants, uint32_t groupsX,
                           uint32_t groupsY, uint32_t groupsZ) const {
  bindAndPush(commands, pushConstants);
  commands.dispatch(groupsX, groupsY, groupsZ);
}

}  // namespace sb::detail
