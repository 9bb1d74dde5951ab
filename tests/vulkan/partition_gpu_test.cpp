// dpbp-gpu against the C++ reference (same tiles, same lists) on many random scenes,
// cameras and weights; and sort-first frames from the lists are exact.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "partition/dpbp.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class DpbpGpu : public VulkanTest {};

TEST_F(DpbpGpu, EqualsTheCppReference) {
  auto gpu = makePartitioner("dpbp-gpu", &device());
  auto cpu = makePartitioner("dpbp");
  uint64_t state = 12345;
  auto random = [&] {  // deterministic
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>((state >> 33) % 100000) / 100000.0f;
  };
  int compared = 0;
  for (int sceneIndex = 0; sceneIndex < 3; ++sceneIndex) {
    const Scene scene = makeBuiltinScene(sceneIndex == 2 ? "translucent" : "molecule",
                                         {.triangles = 20000 + 20000 * uint64_t(sceneIndex),
                                          .seed = uint64_t(sceneIndex + 1),
                                          .groupSize = 120 + 200 * uint32_t(sceneIndex)});
    for (int view = 0; view < 3; ++view) {
      const uint32_t width = 97 + 211 * uint32_t(view), height = 89 + 97 * uint32_t(view);
      const Camera camera = Camera::orbit(scene.bounds, {360 * random(), 160 * random() - 80, 0.4f + random()},
                                          float(width) / float(height));
      for (uint32_t n : {2u, 3u, 5u, 8u, 13u, 64u}) {
        PartitionRequest request{.frameWidth = width, .frameHeight = height, .camera = &camera, .scene = &scene};
        for (uint32_t j = 0; j < n; ++j) request.capability.push_back(0.5f + 2.5f * random());
        const Partition a = cpu->partition(request);
        const Partition b = gpu->partition(request);
        ASSERT_EQ(a.nodes.size(), b.nodes.size());
        for (size_t j = 0; j < n; ++j) {
          ASSERT_EQ(a.nodes[j].rects, b.nodes[j].rects)
              << "scene " << sceneIndex << " view " << view << " n " << n << " node " << j;
          ASSERT_EQ(a.nodes[j].groups, b.nodes[j].groups)
              << "scene " << sceneIndex << " view " << view << " n " << n << " node " << j;
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 54);
}

TEST_F(DpbpGpu, EqualsTheCppReferenceWithWarmStartOverFrames) {
  // The warm start is kept by each partitioner; over an orbit both must carry the same,
  // also across frames with nothing on screen and frames that fail.
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 40000, .seed = 3, .groupSize = 150});
  auto gpu = makePartitioner("dpbp-gpu", &device());
  auto cpu = makePartitioner("dpbp");
  for (int frame = 0; frame < 8; ++frame) {
    Camera camera = Camera::orbit(scene.bounds, {10.0f + 7.0f * float(frame), 20, 0.9f}, 400.0f / 300.0f);
    if (frame == 3 || frame == 5) {  // nothing on screen
      camera.view = glm::rotate(glm::mat4(1.0f), glm::radians(180.0f), glm::vec3(0, 1, 0)) * camera.view;
    }
    // Frame 5 also has 9 pixels for 9 tiles, which the cuts cannot make (an error inside DPBP).
    const uint32_t width = frame == 5 ? 3 : 400, height = frame == 5 ? 3 : 300;
    PartitionRequest request{.frameWidth = width, .frameHeight = height, .camera = &camera, .scene = &scene};
    request.capability = {1, 1, 2, 1, 3, 1, 1, 2, 1};
    request.options.warmStart = true;
    request.options.feedbackPasses = 2;
    if (frame == 5) {
      EXPECT_THROW(cpu->partition(request), Error);
      EXPECT_THROW(gpu->partition(request), Error);
      continue;
    }
    const Partition a = cpu->partition(request);
    const Partition b = gpu->partition(request);
    for (size_t j = 0; j < request.capability.size(); ++j) {
      ASSERT_EQ(a.nodes[j].rects, b.nodes[j].rects) << "frame " << frame << " node " << j;
      ASSERT_EQ(a.nodes[j].groups, b.nodes[j].groups) << "frame " << frame << " node " << j;
    }
  }
}

TEST_F(DpbpGpu, PassesInSeveralSubmissionsAndRegrownPairBuffersGiveTheSameResult) {
  // A budget of one byte makes every pass its own submission; a camera close to the scene
  // makes boxes span many tiles, so pairs outgrow 4 per unit and the frame restarts.
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 60000, .seed = 9, .groupSize = 60});
  auto gpu = detail::makeDpbpGpuPartitioner(device(), 1, 1);
  auto cpu = makePartitioner("dpbp");
  for (const float distance : {0.9f, 0.25f}) {
    const Camera camera = Camera::orbit(scene.bounds, {35, 15, distance}, 640.0f / 480.0f);
    PartitionRequest request{.frameWidth = 640, .frameHeight = 480, .camera = &camera, .scene = &scene, .nodes = 64};
    const Partition a = cpu->partition(request);
    const Partition b = gpu->partition(request);
    for (size_t j = 0; j < 64; ++j) {
      ASSERT_EQ(a.nodes[j].rects, b.nodes[j].rects) << "distance " << distance << " node " << j;
      ASSERT_EQ(a.nodes[j].groups, b.nodes[j].groups) << "distance " << distance << " node " << j;
    }
  }
}

TEST_F(DpbpGpu, AutoTimesBothThenKeepsOneWithTheSameResult) {
  const Scene scene = smallMolecule();
  const Camera camera = cameraFor(scene, 200, 150);
  auto automatic = makeDpbpPartitioner(ComputeDevice::Auto, &device());
  auto cpu = makePartitioner("dpbp");
  PartitionRequest request{.frameWidth = 200, .frameHeight = 150, .camera = &camera, .scene = &scene, .nodes = 6};
  for (int frame = 0; frame < 5; ++frame) {
    const Partition a = automatic->partition(request), b = cpu->partition(request);
    for (size_t j = 0; j < 6; ++j) ASSERT_EQ(a.nodes[j].groups, b.nodes[j].groups);
  }
  const std::string chosen = automatic->name();
  EXPECT_TRUE(chosen == "dpbp" || chosen == "dpbp-gpu") << chosen;
}

TEST_F(DpbpGpu, SortFirstFrameFromTheListsEqualsTheFullRender) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121);
  const Image full = renderer.render(camera, frameRequest(161, 121));
  for (const char* algo : {"dpbp", "dpbp-gpu", "interleaved"}) {
    auto partitioner = makePartitioner(algo, &device());
    PartitionRequest request{.frameWidth = 161, .frameHeight = 121, .camera = &camera, .scene = &scene};
    request.capability = {1.0f, 2.0f, 1.0f, 3.0f, 1.0f};
    const Partition p = partitioner->partition(request);
    Image stitched(161, 121);
    for (const NodeWork& node : p.nodes) {
      for (const Rect& rect : node.rects) {
        RenderRequest r = frameRequest(161, 121);
        r.tile = rect;
        r.groups = node.groups;  // only what the partitioner sent this node
        pasteTile(stitched, renderer.render(camera, r), rect.x, rect.y);
      }
    }
    EXPECT_IMAGES_EQUAL(full, stitched, std::string("sort_first_") + algo);
  }
}

}  // namespace
}  // namespace sb::test
