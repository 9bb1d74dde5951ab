// The compute plumbing (descriptors, push constants, dispatch, submission) that the
// partitioning and compositing kernels are built on.
#include <gtest/gtest.h>

#include <cstring>

#include "scale_add.comp.spv.h"
#include "support/vulkan_test.hpp"
#include "vk/command_submission.hpp"
#include "vk/compute_kernel.hpp"
#include "vk/memory.hpp"

namespace sb::test {
namespace {

class ComputeKernelTest : public VulkanTest {};

TEST_F(ComputeKernelTest, DispatchComputesEveryElementAndNothingBeyond) {
  auto& vk = device().impl();
  constexpr uint32_t count = 1000;  // not a multiple of the workgroup size
  detail::HostBuffer input =
      detail::createHostBuffer(vk, count * sizeof(float), vk::BufferUsageFlagBits::eStorageBuffer);
  detail::HostBuffer output =
      detail::createHostBuffer(vk, (count + 24) * sizeof(float), vk::BufferUsageFlagBits::eStorageBuffer);
  auto* in = static_cast<float*>(input.mapped);
  auto* out = static_cast<float*>(output.mapped);
  for (uint32_t i = 0; i < count; ++i) in[i] = static_cast<float>(i) * 0.5f;
  for (uint32_t i = 0; i < count + 24; ++i) out[i] = -1.0f;

  detail::ComputeKernel kernel(vk, scale_add_comp_spv, 2, 12);
  const vk::Buffer buffers[] = {*input.buffer, *output.buffer};
  kernel.bindBuffers(buffers);
  struct {
    float scale, offset;
    uint32_t count;
  } push{3.0f, 1.0f, count};
  detail::CommandSubmission submission(vk);
  const auto& commands = submission.begin();
  kernel.record(commands, &push, (count + 63) / 64);
  const vk::MemoryBarrier2 toHost{.srcStageMask = vk::PipelineStageFlagBits2::eComputeShader,
                                  .srcAccessMask = vk::AccessFlagBits2::eShaderWrite,
                                  .dstStageMask = vk::PipelineStageFlagBits2::eHost,
                                  .dstAccessMask = vk::AccessFlagBits2::eHostRead};
  commands.pipelineBarrier2({.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
  submission.submitAndWait();

  for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(out[i], in[i] * 3.0f + 1.0f) << i;
  for (uint32_t i = count; i < count + 24; ++i) EXPECT_EQ(out[i], -1.0f) << "guard " << i;
  EXPECT_THROW(kernel.bindBuffers(std::span<const vk::Buffer>(buffers, 1)), Error);
}

}  // namespace
}  // namespace sb::test
