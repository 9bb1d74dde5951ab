#include "render/frame_targets.hpp"

#include "sortboth/memory_budget.hpp"

namespace sb::detail {

void FrameTargets::prepare(uint32_t width, uint32_t height, vk::Format colorFormat) {
  const vk::Extent2D extent{width, height};
  if (!color_ || color_->extent != extent)
    checkFrameFits(width, height);  // a new size: refused by name if it cannot fit
  if (!color_ || color_->extent != extent || color_->format != colorFormat) {
    color_.reset();
    const vk::ImageUsageFlags usage = vk::ImageUsageFlagBits::eColorAttachment | vk::ImageUsageFlagBits::eTransferSrc;
    color_ = canReadAttachmentInPlace(*device_, colorFormat)
                 ? createHostImage2D(*device_, colorFormat, extent, usage)
                 : createImage2D(*device_, colorFormat, extent, usage, vk::ImageAspectFlagBits::eColor);
  }
  if (!depth_ || depth_->extent != extent) {
    depth_.reset();
    depth_ = createImage2D(*device_, vk::Format::eD32Sfloat, extent,
                           vk::ImageUsageFlagBits::eDepthStencilAttachment | vk::ImageUsageFlagBits::eTransferSrc,
                           vk::ImageAspectFlagBits::eDepth);
  }
}

void FrameTargets::prepareReadback(vk::DeviceSize colorBytes, vk::DeviceSize depthBytes) {
  if (colorReadback_.size < colorBytes) {
    colorReadback_.buffer = nullptr;  // destroy the buffer before its memory
    colorReadback_ = createHostBuffer(*device_, colorBytes, vk::BufferUsageFlagBits::eTransferDst);
  }
  if (depthBytes > 0 && depthReadback_.size < depthBytes) {
    depthReadback_.buffer = nullptr;
    depthReadback_ = createHostBuffer(*device_, depthBytes, vk::BufferUsageFlagBits::eTransferDst);
  }
}

}  // namespace sb::detail
