// The sort-last-depth baseline: any split of the groups, each rendered with its depth
// buffer and composited nearest-wins, equals the full render.
#include <gtest/gtest.h>

#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class DepthComposite : public VulkanTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(DepthComposite, ArbitraryObjectSplitEqualsTheFullRender) {
  const uint32_t parts = GetParam();
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121, {80.0f, 40.0f, 1.0f});
  RenderRequest request = frameRequest(161, 121);
  request.readDepth = true;
  const Image full = renderer.render(camera, request);

  // A scrambled, uneven assignment of groups to nodes.
  std::vector<std::vector<uint32_t>> assignment(parts);
  for (uint32_t id = 0; id < scene.groups.size(); ++id) assignment[(id * 7919u + id / 3) % parts].push_back(id);
  std::vector<Image> layers;
  for (const auto& ids : assignment) {
    request.groups = ids;
    layers.push_back(renderer.render(camera, request));
    EXPECT_LT(layers.back().coverage(), full.coverage());
  }
  const Image composited = compositeByDepth(layers);
  EXPECT_IMAGES_EQUAL(full, composited, "depth_composite_" + std::to_string(parts));
  EXPECT_EQ(compareImages(full, composited).depthDifferingPixels, 0u);
}

INSTANTIATE_TEST_SUITE_P(Parts, DepthComposite, ::testing::Values(2u, 3u, 7u));

}  // namespace
}  // namespace sb::test
