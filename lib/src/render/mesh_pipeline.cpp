#include "render/mesh_pipeline.hpp"

#include <cstdint>

#include "mesh.frag.spv.h"
#include "mesh_slab.vert.spv.h"
#include "mesh.vert.spv.h"
#include "sortboth/scene.hpp"

namespace sb::detail {
namespace {

template <size_t N>
vk::raii::ShaderModule makeModule(VulkanDevice::Impl& device, const uint32_t (&code)[N]) {
  return vk::raii::ShaderModule(device.device, {.codeSize = N * sizeof(uint32_t), .pCode = code});
}

// The fixed-function state every variant shares (it points into itself: not copied).
struct SharedState {
  SharedState(vk::Format colorFormat, bool doubleSided) : colorFormat(colorFormat) {
    raster.cullMode = doubleSided ? vk::CullModeFlagBits::eNone : vk::CullModeFlagBits::eBack;
  }
  SharedState(const SharedState&) = delete;
  SharedState& operator=(const SharedState&) = delete;

  vk::Format colorFormat;
  const vk::VertexInputBindingDescription binding{
      .binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex};
  const std::array<vk::VertexInputAttributeDescription, 3> attributes{{
      {.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, position)},
      {.location = 1, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, normal)},
      {.location = 2, .binding = 0, .format = vk::Format::eR8G8B8A8Unorm, .offset = offsetof(Vertex, color)},
  }};
  const vk::PipelineVertexInputStateCreateInfo vertexInput{
      .vertexBindingDescriptionCount = 1,
      .pVertexBindingDescriptions = &binding,
      .vertexAttributeDescriptionCount = static_cast<uint32_t>(attributes.size()),
      .pVertexAttributeDescriptions = attributes.data()};
  const vk::PipelineInputAssemblyStateCreateInfo inputAssembly{.topology = vk::PrimitiveTopology::eTriangleList};
  const vk::PipelineViewportStateCreateInfo viewportState{.viewportCount = 1, .scissorCount = 1};
  vk::PipelineRasterizationStateCreateInfo raster{
      .polygonMode = vk::PolygonMode::eFill, .frontFace = vk::FrontFace::eCounterClockwise, .lineWidth = 1.0f};
  const vk::PipelineMultisampleStateCreateInfo multisample{.rasterizationSamples = vk::SampleCountFlagBits::e1};
  const std::array<vk::DynamicState, 2> dynamicStates{vk::DynamicState::eViewport, vk::DynamicState::eScissor};
  const vk::PipelineDynamicStateCreateInfo dynamic{.dynamicStateCount = 2, .pDynamicStates = dynamicStates.data()};
  const vk::PipelineRenderingCreateInfo rendering{.colorAttachmentCount = 1,
                                                  .pColorAttachmentFormats = &colorFormat,
                                                  .depthAttachmentFormat = vk::Format::eD32Sfloat};
};

// One variant: opaque or translucent (premultiplied over, no depth writes), with or
// without the fragment slab test.
vk::raii::Pipeline makeVariant(VulkanDevice::Impl& device, const SharedState& shared,
                               const vk::raii::PipelineLayout& layout, const vk::raii::ShaderModule& vertex,
                               const vk::raii::ShaderModule& fragment, bool translucent, bool slabTest) {
  const std::array<vk::Bool32, 2> constants{slabTest ? VK_TRUE : VK_FALSE, translucent ? VK_FALSE : VK_TRUE};
  const std::array<vk::SpecializationMapEntry, 2> entries{{
      {.constantID = 0, .offset = 0, .size = sizeof(vk::Bool32)},                   // SLAB_TEST
      {.constantID = 1, .offset = sizeof(vk::Bool32), .size = sizeof(vk::Bool32)},  // OPAQUE_PASS
  }};
  const vk::SpecializationInfo specialization{
      .mapEntryCount = 2, .pMapEntries = entries.data(), .dataSize = sizeof constants, .pData = constants.data()};
  const std::array<vk::PipelineShaderStageCreateInfo, 2> stages{{
      {.stage = vk::ShaderStageFlagBits::eVertex, .module = *vertex, .pName = "main"},
      {.stage = vk::ShaderStageFlagBits::eFragment,
       .module = *fragment,
       .pName = "main",
       .pSpecializationInfo = &specialization},
  }};
  const vk::PipelineDepthStencilStateCreateInfo depth{.depthTestEnable = VK_TRUE,
                                                      .depthWriteEnable = translucent ? VK_FALSE : VK_TRUE,
                                                      .depthCompareOp = vk::CompareOp::eLess};
  // Premultiplied over: out = src + (1 - src.a) * dst, for colour and alpha alike.
  const vk::PipelineColorBlendAttachmentState blend{
      .blendEnable = translucent ? VK_TRUE : VK_FALSE,
      .srcColorBlendFactor = vk::BlendFactor::eOne,
      .dstColorBlendFactor = vk::BlendFactor::eOneMinusSrcAlpha,
      .colorBlendOp = vk::BlendOp::eAdd,
      .srcAlphaBlendFactor = vk::BlendFactor::eOne,
      .dstAlphaBlendFactor = vk::BlendFactor::eOneMinusSrcAlpha,
      .alphaBlendOp = vk::BlendOp::eAdd,
      .colorWriteMask = vk::ColorComponentFlagBits::eR | vk::ColorComponentFlagBits::eG |
                        vk::ColorComponentFlagBits::eB | vk::ColorComponentFlagBits::eA};
  const vk::PipelineColorBlendStateCreateInfo colorBlend{.attachmentCount = 1, .pAttachments = &blend};
  const vk::GraphicsPipelineCreateInfo info{.pNext = &shared.rendering,
                                            .stageCount = static_cast<uint32_t>(stages.size()),
                                            .pStages = stages.data(),
                                            .pVertexInputState = &shared.vertexInput,
                                            .pInputAssemblyState = &shared.inputAssembly,
                                            .pViewportState = &shared.viewportState,
                                            .pRasterizationState = &shared.raster,
                                            .pMultisampleState = &shared.multisample,
                                            .pDepthStencilState = &depth,
                                            .pColorBlendState = &colorBlend,
                                            .pDynamicState = &shared.dynamic,
                                            .layout = *layout};
  return vk::raii::Pipeline(device.device, nullptr, info);
}

}  // namespace

MeshPipelines::MeshPipelines(VulkanDevice::Impl& device, vk::Format colorFormat, bool doubleSided) {
  const vk::PushConstantRange pushRange{
      .stageFlags = vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
      .offset = 0,
      .size = sizeof(MeshPushConstants)};
  layout_ = vk::raii::PipelineLayout(device.device, {.pushConstantRangeCount = 1, .pPushConstantRanges = &pushRange});
  const vk::raii::ShaderModule vertex = makeModule(device, mesh_vert_spv);
  // Slab renders cull what lies wholly outside the slab, where the device has cull distances.
  const vk::raii::ShaderModule slabVertex =
      device.cullDistance ? makeModule(device, mesh_slab_vert_spv) : vk::raii::ShaderModule(nullptr);
  const vk::raii::ShaderModule fragment = makeModule(device, mesh_frag_spv);
  const SharedState shared(colorFormat, doubleSided);
  for (int translucent = 0; translucent < 2; ++translucent) {
    for (int slabTest = 0; slabTest < 2; ++slabTest) {
      const vk::raii::ShaderModule& vertexStage = (slabTest && device.cullDistance) ? slabVertex : vertex;
      pipelines_[static_cast<size_t>(translucent * 2 + slabTest)] =
          makeVariant(device, shared, layout_, vertexStage, fragment, translucent != 0, slabTest != 0);
    }
  }
}

}  // namespace sb::detail
