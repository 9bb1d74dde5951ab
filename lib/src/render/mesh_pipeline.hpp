#pragma once
// The graphics pipelines that draw scene meshes: opaque (depth write) and translucent
// (premultiplied over blending, no depth write), each with and without the slab test
// (which also culls whole triangles outside the slab where the device has cull distances).
#include <array>
#include <glm/glm.hpp>

#include "vk/vulkan_device_impl.hpp"

namespace sb::detail {

/// Mirrors MeshPush in shaders/mesh_interface.glsl (std430 push-constant layout).
struct MeshPushConstants {
  glm::mat4 viewProjection;
  glm::vec4 viewRow0;
  glm::vec4 viewRow1;
  glm::vec4 viewRow2;
  glm::vec2 slab;
  float ambient;
  float slabCullMargin;  // mesh_slab.vert culls triangles this far outside the slab
};
static_assert(sizeof(MeshPushConstants) == 128);

/// The four mesh pipeline variants for one colour format.
class MeshPipelines {
 public:
  MeshPipelines(VulkanDevice::Impl& device, vk::Format colorFormat, bool doubleSided);

  const vk::raii::PipelineLayout& layout() const { return layout_; }
  /// The pipeline for a pass (opaque or translucent) with or without the slab test.
  const vk::raii::Pipeline& pipeline(bool translucent, bool slabTest) const {
    return pipelines_[(translucent ? 2 : 0) + (slabTest ? 1 : 0)];
  }

 private:
  vk::raii::PipelineLayout layout_{nullptr};
  std::array<vk::raii::Pipeline, 4> pipelines_{nullptr, nullptr, nullptr, nullptr};
};

}  // namespace sb::detail
