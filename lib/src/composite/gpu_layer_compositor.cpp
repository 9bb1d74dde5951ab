// GpuLayerCompositor: uploads the layers into one mapped buffer, runs the over or depth
// kernel once over all pixels, reads the result back.
#include <cstring>
#include <string>

#include "composite_depth.comp.spv.h"
#include "composite_over_rgba16f.comp.spv.h"
#include "composite_over_rgba8.comp.spv.h"
#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"
#include "sortboth/vulkan_device.hpp"
#include "vk/command_submission.hpp"
#include "vk/compute_kernel.hpp"
#include "vk/memory.hpp"

namespace sb {

struct GpuLayerCompositor::Impl {
  VulkanDevice::Impl& device;
  detail::ComputeKernel overRgba8, overRgba16f, depth;
  detail::CommandSubmission submission;
  vk::raii::QueryPool timestamps{nullptr};
  double periodNs = 1.0;
  double kernelMs = 0.0;
  std::array<detail::HostBuffer, 4> buffers;  // layers, result, depths, result depth

  explicit Impl(VulkanDevice::Impl& d)
      : device(d),
        overRgba8(d, composite_over_rgba8_comp_spv, 2, 8),
        overRgba16f(d, composite_over_rgba16f_comp_spv, 2, 8),
        depth(d, composite_depth_comp_spv, 4, 8),
        submission(d) {
    if (d.physicalDevice.getQueueFamilyProperties()[d.queueFamily].timestampValidBits > 0) {
      timestamps = vk::raii::QueryPool(d.device, {.queryType = vk::QueryType::eTimestamp, .queryCount = 2});
      periodNs = d.physicalDevice.getProperties().limits.timestampPeriod;
    }
  }

  void ensure(size_t index, vk::DeviceSize bytes) {
    if (buffers[index].size >= bytes) return;
    buffers[index].buffer = nullptr;
    buffers[index] =
        detail::createHostBuffer(device, std::max<vk::DeviceSize>(bytes, 16), vk::BufferUsageFlagBits::eStorageBuffer);
  }
};

GpuLayerCompositor::GpuLayerCompositor(VulkanDevice& device) {
  impl_ = detail::translateVulkanErrors("creating the compositing kernels",
                                        [&] { return std::make_unique<Impl>(device.impl()); });
}
GpuLayerCompositor::~GpuLayerCompositor() = default;
GpuLayerCompositor::GpuLayerCompositor(GpuLayerCompositor&&) noexcept = default;
GpuLayerCompositor& GpuLayerCompositor::operator=(GpuLayerCompositor&&) noexcept = default;
double GpuLayerCompositor::lastKernelMs() const { return impl_->kernelMs; }

Image GpuLayerCompositor::composite(const std::vector<Image>& layers, CompositeMode mode) {
  if (layers.empty()) throw Error(ErrorCode::InvalidArgument, "composite: no layers");
  const Image& first = layers[0];
  for (const Image& l : layers) {
    if (l.width() != first.width() || l.height() != first.height() || l.format() != first.format()) {
      throw Error(ErrorCode::InvalidArgument, "composite: layers differ in size or format");
    }
    if (mode == CompositeMode::Depth && (!l.hasDepth() || l.format() != PixelFormat::Rgba8)) {
      throw Error(ErrorCode::InvalidArgument, "composite: depth mode needs RGBA8 layers with depth");
    }
  }
  return detail::translateVulkanErrors("compositing on the GPU", [&] {
    Impl& m = *impl_;
    const uint64_t pixels = first.pixelCount();
    if (pixels > UINT32_MAX) throw Error(ErrorCode::InvalidArgument, "composite: layer too large");
    const uint32_t bpp = bytesPerPixel(first.format());
    const uint64_t layerBytes = pixels * bpp;
    m.ensure(0, layerBytes * layers.size());
    m.ensure(1, layerBytes);
    m.ensure(2, mode == CompositeMode::Depth ? pixels * 4 * layers.size() : 16);
    m.ensure(3, mode == CompositeMode::Depth ? pixels * 4 : 16);
    for (size_t l = 0; l < layers.size(); ++l) {
      std::memcpy(static_cast<uint8_t*>(m.buffers[0].mapped) + l * layerBytes, layers[l].bytes().data(), layerBytes);
      if (mode == CompositeMode::Depth) {
        std::memcpy(static_cast<uint8_t*>(m.buffers[2].mapped) + l * pixels * 4, layers[l].depth().data(), pixels * 4);
      }
    }
    detail::ComputeKernel& kernel = mode == CompositeMode::Depth           ? m.depth
                                    : first.format() == PixelFormat::Rgba8 ? m.overRgba8
                                                                           : m.overRgba16f;
    std::vector<vk::Buffer> bound{*m.buffers[0].buffer, *m.buffers[1].buffer};
    if (mode == CompositeMode::Depth) bound.insert(bound.end(), {*m.buffers[2].buffer, *m.buffers[3].buffer});
    kernel.bindBuffers(bound);
    const uint32_t push[2] = {static_cast<uint32_t>(pixels), static_cast<uint32_t>(layers.size())};
    const vk::raii::CommandBuffer& cmd = m.submission.begin();
    if (*m.timestamps) {
      cmd.resetQueryPool(*m.timestamps, 0, 2);
      cmd.writeTimestamp2(vk::PipelineStageFlagBits2::eAllCommands, *m.timestamps, 0);
    }
    kernel.record(cmd, push, static_cast<uint32_t>((pixels + 63) / 64));
    if (*m.timestamps) cmd.writeTimestamp2(vk::PipelineStageFlagBits2::eAllCommands, *m.timestamps, 1);
    const vk::MemoryBarrier2 toHost{.srcStageMask = vk::PipelineStageFlagBits2::eComputeShader,
                                    .srcAccessMask = vk::AccessFlagBits2::eShaderWrite,
                                    .dstStageMask = vk::PipelineStageFlagBits2::eHost,
                                    .dstAccessMask = vk::AccessFlagBits2::eHostRead};
    cmd.pipelineBarrier2({.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
    m.submission.submitAndWait();
    if (*m.timestamps) {
      const auto [result, ticks] =
          m.timestamps.getResults<uint64_t>(0, 2, 16, 8, vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
      if (result == vk::Result::eSuccess) m.kernelMs = double(ticks[1] - ticks[0]) * m.periodNs * 1e-6;
    }
    Image out(first.width(), first.height(), first.format());
    std::memcpy(out.bytes().data(), m.buffers[1].mapped, layerBytes);
    if (mode == CompositeMode::Depth) std::memcpy(out.depth().data(), m.buffers[3].mapped, pixels * 4);
    return out;
  });
}

}  // namespace sb
