// sb::Renderer: uploads the scene once, then per call culls groups for the tile/slab,
// records one command buffer (clear, opaque, translucent, copy tile) and reads back.
#include "sortboth/renderer.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <string>

#include "render/frame_targets.hpp"
#include "render/group_culling.hpp"
#include "render/triangle_culling.hpp"
#include "render/mesh_pipeline.hpp"
#include "sortboth/error.hpp"
#include "vk/command_submission.hpp"
#include "vk/memory.hpp"
#include "support/stopwatch.hpp"

namespace sb {
namespace {

using Clock = std::chrono::steady_clock;

// Slab renders cull triangles whose every vertex lies this far (window depth) outside the
// slab: the CPU culling's margin, so only invisible ones go.
constexpr float kSlabCullMargin = detail::kCullDepthMargin;
// A margin that culls nothing the frame can show (window depth lies in [0, 1]).
constexpr float kNoSlabCull = 4.0f;

using detail::msSince;

vk::Format vulkanFormat(PixelFormat format) {
  return format == PixelFormat::Rgba8 ? vk::Format::eR8G8B8A8Unorm : vk::Format::eR16G16B16A16Sfloat;
}

Rect checkRequest(const RenderRequest& request, uint32_t maxDimension) {
  const auto size = std::to_string(request.frameWidth) + "x" + std::to_string(request.frameHeight);
  if (request.frameWidth == 0 || request.frameHeight == 0) {
    throw Error(ErrorCode::InvalidArgument, "frame size must be positive, got " + size);
  }
  if (request.frameWidth > maxDimension || request.frameHeight > maxDimension) {
    throw Error(ErrorCode::InvalidArgument,
                "frame size " + size + " exceeds the device limit of " + std::to_string(maxDimension));
  }
  const Rect tile = request.tile.value_or(Rect{0, 0, request.frameWidth, request.frameHeight});
  if (tile.empty() || !tile.fitsIn(request.frameWidth, request.frameHeight)) {
    throw Error(ErrorCode::InvalidArgument, "tile " + std::to_string(tile.x) + "," + std::to_string(tile.y) + "," +
                                                std::to_string(tile.width) + "," + std::to_string(tile.height) +
                                                " is empty or outside the " + size + " frame");
  }
  if (std::isnan(request.slab.front) || std::isnan(request.slab.back) || request.slab.front > request.slab.back) {
    throw Error(ErrorCode::InvalidArgument, "depth slab needs front <= back, got [" +
                                                std::to_string(request.slab.front) + ", " +
                                                std::to_string(request.slab.back) + ")");
  }
  return tile;
}

vk::ImageMemoryBarrier2 layoutBarrier(const detail::DeviceImage& image, vk::ImageAspectFlags aspect,
                                      vk::PipelineStageFlags2 srcStage, vk::AccessFlags2 srcAccess,
                                      vk::PipelineStageFlags2 dstStage, vk::AccessFlags2 dstAccess,
                                      vk::ImageLayout from, vk::ImageLayout to) {
  return {.srcStageMask = srcStage,
          .srcAccessMask = srcAccess,
          .dstStageMask = dstStage,
          .dstAccessMask = dstAccess,
          .oldLayout = from,
          .newLayout = to,
          .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
          .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
          .image = *image.image,
          .subresourceRange = {aspect, 0, 1, 0, 1}};
}

// The scene's groups, those it does not hold emptied: culling and drawing skip them.
std::vector<DrawGroup> drawableGroups(const Scene& scene) {
  std::vector<DrawGroup> groups = scene.groups;
  for (uint32_t g = 0; g < groups.size(); ++g)
    if (!scene.holdsGroup(g)) groups[g].indexCount = 0;
  return groups;
}

}  // namespace

struct Renderer::Impl {
  VulkanDevice::Impl& device;
  std::vector<DrawGroup> groups;
  std::optional<GroupRange> heldGroups;
  uint64_t bufferBytes = 0;
  bool doubleSided;
  detail::HostBuffer vertices;
  detail::HostBuffer indices;
  std::optional<detail::TriangleCuller> culler;           // after the upload: it reads the mapped indices
  detail::HostBuffer keptIndices;                         // the triangles a tile or slab can see, rewritten per render
  std::map<vk::Format, detail::MeshPipelines> pipelines;  // built on first use per format
  detail::FrameTargets targets;
  detail::CommandSubmission submission;
  vk::raii::QueryPool timestamps{nullptr};  // begin, after draws, after copy; null if unsupported
  vk::raii::QueryPool statistics{nullptr};  // vertex shader invocations of the draws; null if unsupported
  double timestampPeriodNs = 0;
  uint32_t maxImageDimension = 0;  // queried once, checked every frame
  RenderStats stats;

  Impl(VulkanDevice::Impl& d, const Scene& scene)
      : device(d),
        groups(drawableGroups(scene)),
        heldGroups(scene.heldGroups),
        doubleSided(scene.doubleSided),
        targets(d),
        submission(d),
        maxImageDimension(d.physicalDevice.getProperties().limits.maxImageDimension2D) {
    const vk::DeviceSize vertexBytes = std::max<vk::DeviceSize>(sizeof(Vertex), scene.vertices.size() * sizeof(Vertex));
    const vk::DeviceSize indexBytes = std::max<vk::DeviceSize>(4, scene.indices.size() * sizeof(uint32_t));
    bufferBytes = vertexBytes + 2 * indexBytes;
    vertices = detail::createHostBuffer(device, vertexBytes, vk::BufferUsageFlagBits::eVertexBuffer);
    indices = detail::createHostBuffer(device, indexBytes, vk::BufferUsageFlagBits::eIndexBuffer);
    keptIndices = detail::createHostBuffer(device, indexBytes, vk::BufferUsageFlagBits::eIndexBuffer);
    std::memcpy(vertices.mapped, scene.vertices.data(), scene.vertices.size() * sizeof(Vertex));
    std::memcpy(indices.mapped, scene.indices.data(), scene.indices.size() * sizeof(uint32_t));
    // The drawable groups: held ones only. Reading the indices back from cached mapped
    // memory saves the culler a copy of them (12 bytes per triangle).
    culler.emplace(scene.vertices, scene.indices, groups,
                   indices.hostCached ? std::span(static_cast<const uint32_t*>(indices.mapped), scene.indices.size())
                                      : std::span<const uint32_t>());
    if (device.physicalDevice.getQueueFamilyProperties()[device.queueFamily].timestampValidBits > 0) {
      timestamps = vk::raii::QueryPool(device.device, {.queryType = vk::QueryType::eTimestamp, .queryCount = 3});
      timestampPeriodNs = device.physicalDevice.getProperties().limits.timestampPeriod;
    }
    if (device.pipelineStatistics) {
      statistics = vk::raii::QueryPool(
          device.device, {.queryType = vk::QueryType::ePipelineStatistics,
                          .queryCount = 1,
                          .pipelineStatistics = vk::QueryPipelineStatisticFlagBits::eVertexShaderInvocations});
    }
  }

  // Device time of the draws and of the copy, from the three timestamps.
  void readTimestamps(RenderStats& out) const {
    if (!*timestamps) return;
    const auto [result, ticks] = timestamps.getResults<uint64_t>(
        0, 3, 3 * sizeof(uint64_t), sizeof(uint64_t), vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    if (result != vk::Result::eSuccess) return;
    out.drawMs = static_cast<double>(ticks[1] - ticks[0]) * timestampPeriodNs * 1e-6;
    out.copyMs = static_cast<double>(ticks[2] - ticks[1]) * timestampPeriodNs * 1e-6;
  }

  void readStatistics(RenderStats& out) const {
    if (!*statistics) return;
    const auto [result, invocations] = statistics.getResult<uint64_t>(
        0, 1, sizeof(uint64_t), vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    if (result == vk::Result::eSuccess) out.vertexShaderInvocations = invocations;
  }

  const detail::MeshPipelines& pipelinesFor(vk::Format format) {
    auto it = pipelines.find(format);
    if (it == pipelines.end()) it = pipelines.try_emplace(format, device, format, doubleSided).first;
    return it->second;
  }

  using Stage = vk::PipelineStageFlagBits2;
  using Access = vk::AccessFlagBits2;
  using Layout = vk::ImageLayout;
  static constexpr vk::ImageAspectFlags colorAspect = vk::ImageAspectFlagBits::eColor;
  static constexpr vk::ImageAspectFlags depthAspect = vk::ImageAspectFlagBits::eDepth;

  void record(const Camera& camera, const RenderRequest& request, const Rect& tile, const detail::DrawList& draws,
              bool culled) {
    const detail::MeshPipelines& meshPipelines = pipelinesFor(vulkanFormat(request.format));
    const vk::raii::CommandBuffer& commands = submission.begin();
    // A colour attachment the host reads in place stays in the general layout.
    const Layout colorLayout = targets.color().mapped ? Layout::eGeneral : Layout::eColorAttachmentOptimal;
    beginTile(commands, request, tile, colorLayout);
    drawRanges(commands, camera, request, draws, culled, meshPipelines);
    endTile(commands, request, tile, colorLayout);
  }

  // Queries reset, attachments to their layouts, rendering begun on the tile.
  void beginTile(const vk::raii::CommandBuffer& commands, const RenderRequest& request, const Rect& tile,
                 Layout colorLayout) {
    detail::DeviceImage& color = targets.color();
    detail::DeviceImage& depth = targets.depth();
    if (*timestamps) {
      commands.resetQueryPool(*timestamps, 0, 3);
      commands.writeTimestamp2(Stage::eAllCommands, *timestamps, 0);
    }
    if (*statistics) commands.resetQueryPool(*statistics, 0, 1);
    const std::array<vk::ImageMemoryBarrier2, 2> toAttachment{
        layoutBarrier(color, colorAspect, Stage::eCopy, {}, Stage::eColorAttachmentOutput,
                      Access::eColorAttachmentWrite, Layout::eUndefined, colorLayout),
        layoutBarrier(depth, depthAspect, Stage::eCopy, {}, Stage::eEarlyFragmentTests | Stage::eLateFragmentTests,
                      Access::eDepthStencilAttachmentRead | Access::eDepthStencilAttachmentWrite, Layout::eUndefined,
                      Layout::eDepthAttachmentOptimal)};
    commands.pipelineBarrier2({.imageMemoryBarrierCount = 2, .pImageMemoryBarriers = toAttachment.data()});

    const vk::Rect2D area{{static_cast<int32_t>(tile.x), static_cast<int32_t>(tile.y)}, {tile.width, tile.height}};
    const vk::RenderingAttachmentInfo colorAttachment{
        .imageView = *color.view,
        .imageLayout = colorLayout,
        .loadOp = vk::AttachmentLoadOp::eClear,
        .storeOp = vk::AttachmentStoreOp::eStore,
        .clearValue = vk::ClearValue{.color = {std::array<float, 4>{0, 0, 0, 0}}}};
    const vk::RenderingAttachmentInfo depthAttachment{.imageView = *depth.view,
                                                      .imageLayout = Layout::eDepthAttachmentOptimal,
                                                      .loadOp = vk::AttachmentLoadOp::eClear,
                                                      .storeOp = vk::AttachmentStoreOp::eStore,
                                                      .clearValue = vk::ClearValue{.depthStencil = {1.0f, 0}}};
    if (*statistics) commands.beginQuery(*statistics, 0, {});
    commands.beginRendering({.renderArea = area,
                             .layerCount = 1,
                             .colorAttachmentCount = 1,
                             .pColorAttachments = &colorAttachment,
                             .pDepthAttachment = &depthAttachment});
    // The exact tile method: full-frame viewport, only the scissor shrinks to the tile.
    commands.setViewport(
        0, vk::Viewport{0, 0, static_cast<float>(request.frameWidth), static_cast<float>(request.frameHeight), 0, 1});
    commands.setScissor(0, area);
  }

  // The draw list in order, switching pipelines only where runs enter or leave the slab.
  void drawRanges(const vk::raii::CommandBuffer& commands, const Camera& camera, const RenderRequest& request,
                  const detail::DrawList& draws, bool culled, const detail::MeshPipelines& meshPipelines) {
    const glm::mat4& v = camera.view;
    const detail::MeshPushConstants push{.viewProjection = camera.viewProjection(),
                                         .viewRow0 = {v[0][0], v[1][0], v[2][0], 0},
                                         .viewRow1 = {v[0][1], v[1][1], v[2][1], 0},
                                         .viewRow2 = {v[0][2], v[1][2], v[2][2], 0},
                                         .slab = {request.slab.front, request.slab.back},
                                         .ambient = request.ambient,
                                         .slabCullMargin = request.cullOutsideSlab ? kSlabCullMargin : kNoSlabCull};
    commands.bindVertexBuffers(0, {*vertices.buffer}, {vk::DeviceSize{0}});
    commands.bindIndexBuffer(culled ? *keptIndices.buffer : *indices.buffer, 0, vk::IndexType::eUint32);
    const bool slabTest = request.slab.limited();
    for (const bool translucent : {false, true}) {
      const auto& ranges = translucent ? draws.translucent : draws.opaque;
      if (ranges.empty()) continue;
      commands.pushConstants<detail::MeshPushConstants>(
          *meshPipelines.layout(), vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, 0, push);
      // Draw order is kept; only the pipeline changes where runs leave or enter the slab's
      // inside (push constants stay valid: every variant shares the layout).
      std::optional<bool> bound;
      for (const detail::DrawRange& r : ranges) {
        const bool test = slabTest && r.slabTest;
        if (bound != test)
          commands.bindPipeline(vk::PipelineBindPoint::eGraphics, *meshPipelines.pipeline(translucent, test));
        bound = test;
        commands.drawIndexed(r.indexCount, 1, r.firstIndex, 0, 0);
      }
    }
  }

  // Rendering ended, the tile (and depth) copied where the host reads it.
  void endTile(const vk::raii::CommandBuffer& commands, const RenderRequest& request, const Rect& tile,
               Layout colorLayout) {
    detail::DeviceImage& color = targets.color();
    detail::DeviceImage& depth = targets.depth();
    commands.endRendering();
    if (*statistics) commands.endQuery(*statistics, 0);

    const std::array<vk::ImageMemoryBarrier2, 2> toTransfer{
        color.mapped ? layoutBarrier(color, colorAspect, Stage::eColorAttachmentOutput, Access::eColorAttachmentWrite,
                                     Stage::eHost, Access::eHostRead, colorLayout, colorLayout)
                     : layoutBarrier(color, colorAspect, Stage::eColorAttachmentOutput, Access::eColorAttachmentWrite,
                                     Stage::eCopy, Access::eTransferRead, colorLayout, Layout::eTransferSrcOptimal),
        layoutBarrier(depth, depthAspect, Stage::eEarlyFragmentTests | Stage::eLateFragmentTests,
                      Access::eDepthStencilAttachmentWrite, Stage::eCopy, Access::eTransferRead,
                      Layout::eDepthAttachmentOptimal, Layout::eTransferSrcOptimal)};
    commands.pipelineBarrier2({.imageMemoryBarrierCount = 2, .pImageMemoryBarriers = toTransfer.data()});
    if (*timestamps) commands.writeTimestamp2(Stage::eAllCommands, *timestamps, 1);

    const vk::Offset3D offset{static_cast<int32_t>(tile.x), static_cast<int32_t>(tile.y), 0};
    const vk::Extent3D extent{tile.width, tile.height, 1};
    if (!color.mapped) {
      commands.copyImageToBuffer(
          *color.image, Layout::eTransferSrcOptimal, *targets.colorReadback().buffer,
          vk::BufferImageCopy{
              .imageSubresource = {colorAspect, 0, 0, 1}, .imageOffset = offset, .imageExtent = extent});
    }
    if (request.readDepth) {
      commands.copyImageToBuffer(
          *depth.image, Layout::eTransferSrcOptimal, *targets.depthReadback().buffer,
          vk::BufferImageCopy{
              .imageSubresource = {depthAspect, 0, 0, 1}, .imageOffset = offset, .imageExtent = extent});
    }
    const vk::MemoryBarrier2 toHost{.srcStageMask = Stage::eCopy,
                                    .srcAccessMask = Access::eTransferWrite,
                                    .dstStageMask = Stage::eHost,
                                    .dstAccessMask = Access::eHostRead};
    commands.pipelineBarrier2({.memoryBarrierCount = 1, .pMemoryBarriers = &toHost});
    if (*timestamps) commands.writeTimestamp2(Stage::eAllCommands, *timestamps, 2);
  }
};

Renderer::Renderer(VulkanDevice& device, const Scene& scene) {
  scene.validate();
  impl_ = detail::translateVulkanErrors("uploading the scene",
                                        [&] { return std::make_unique<Impl>(device.impl(), scene); });
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const RenderStats& Renderer::lastStats() const { return impl_->stats; }
uint64_t Renderer::sceneBufferBytes() const { return impl_->bufferBytes; }

Image Renderer::render(const Camera& camera, const RenderRequest& request) {
  const auto start = Clock::now();
  const Rect tile = checkRequest(request, impl_->maxImageDimension);
  if (const auto& held = impl_->heldGroups; held && request.groups) {
    for (uint32_t g : *request.groups) {
      if (g < impl_->groups.size() && !held->contains(g)) {
        throw Error(ErrorCode::InvalidArgument,
                    "group " + std::to_string(g) + " is not held by this renderer (it holds groups " +
                        std::to_string(held->first) + " to " + std::to_string(held->end()) + ")");
      }
    }
  }
  RenderStats stats;
  const detail::CullRegion region{camera.viewProjection(), camera.view, request.frameWidth,
                                  request.frameHeight,     tile,        request.slab};
  detail::DrawList draws = detail::buildDrawList(impl_->groups, request.groups, region);
  const bool culled = detail::TriangleCuller::worthIt(region);
  if (culled) draws = impl_->culler->compact(draws, region, static_cast<uint32_t*>(impl_->keptIndices.mapped));
  stats.groupsDrawn = draws.groups;
  stats.drawCalls = static_cast<uint32_t>(draws.opaque.size() + draws.translucent.size());
  stats.trianglesDrawn = draws.triangles;
  if (request.slab.limited()) {
    for (const auto* ranges : {&draws.opaque, &draws.translucent}) {
      for (const detail::DrawRange& r : *ranges) stats.trianglesSlabTested += r.slabTest ? r.indexCount / 3 : 0;
    }
  }

  const uint32_t bpp = bytesPerPixel(request.format);
  const uint64_t pixels = uint64_t{tile.width} * tile.height;
  detail::translateVulkanErrors("rendering", [&] {
    impl_->targets.prepare(request.frameWidth, request.frameHeight, vulkanFormat(request.format));
    // Sized for the whole frame, so tiles that change size every frame never re-create
    // (and page-fault) the readback buffers.
    const uint64_t framePixels = uint64_t{request.frameWidth} * request.frameHeight;
    const bool inPlace = impl_->targets.color().mapped != nullptr;  // no colour readback buffer needed
    impl_->targets.prepareReadback(inPlace ? 0 : framePixels * bpp,
                                   request.readDepth ? framePixels * sizeof(float) : 0);
    impl_->record(camera, request, tile, draws, culled);
    stats.recordMs = msSince(start);
    const auto executeStart = Clock::now();
    impl_->submission.submitAndWait();
    stats.executeMs = msSince(executeStart);
    impl_->readTimestamps(stats);
    impl_->readStatistics(stats);
  });

  const auto readStart = Clock::now();
  // Copied straight out of mapped memory, never cleared first: from the attachment itself
  // where the host reads it in place (whole rows at once when the tile spans the frame),
  // else from the readback buffer.
  const detail::DeviceImage& color = impl_->targets.color();
  const auto* depth = static_cast<const float*>(request.readDepth ? impl_->targets.depthReadback().mapped : nullptr);
  const uint64_t rowBytes = uint64_t{tile.width} * bpp;
  const uint8_t* colour = color.mapped ? color.mapped + tile.y * color.rowPitch + uint64_t{tile.x} * bpp
                                       : static_cast<const uint8_t*>(impl_->targets.colorReadback().mapped);
  const bool contiguous = !color.mapped || color.rowPitch == rowBytes;
  Image image = contiguous ? Image(tile.width, tile.height, request.format, std::span(colour, pixels * bpp),
                                   std::span(depth, depth ? pixels : 0))
                           : Image(tile.width, tile.height, request.format);
  if (!contiguous) {  // a tile narrower than the frame, read row by row from the attachment
    for (uint32_t y = 0; y < tile.height; ++y) std::memcpy(image.pixel(0, y), colour + y * color.rowPitch, rowBytes);
    if (depth) std::memcpy(image.depth().data(), depth, pixels * sizeof(float));
  }
  stats.readbackMs = msSince(readStart);
  stats.totalMs = msSince(start);
  impl_->stats = stats;
  return image;
}

}  // namespace sb
