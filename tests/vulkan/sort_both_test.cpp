// The sort-both decomposition end to end on one device: DPBP tiles over clusters, ILCA
// depth slabs (partitionSlabs) inside each tile from the tile's group list, every slab
// rendered from its own list, slabs composited by a schedule, tiles assembled: the frame
// equals the single-node render bit for bit.
#include <gtest/gtest.h>

#include <mutex>
#include <numeric>

#include "sortboth/composite.hpp"
#include "sortboth/partition.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class SortBoth : public VulkanTest {};

TEST_F(SortBoth, SlabPartitionsOfAFrameCompositeExactly) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 149, 111);
  const Image full = renderer.render(camera, frameRequest(149, 111));
  for (const std::vector<float>& weights :
       {std::vector<float>{1, 1, 1}, std::vector<float>{1, 2, 3, 1}, std::vector<float>{1, 1, 1, 1, 1, 1, 1, 1}}) {
    const SlabPartition slabs = partitionSlabs(scene, camera, 149, 111, {0, 0, 149, 111}, weights);
    ASSERT_EQ(slabs.slabs.size(), weights.size());
    for (size_t i = 0; i + 1 < weights.size(); ++i)
      EXPECT_EQ(slabs.slabs[i].back, slabs.slabs[i + 1].front) << "shared boundary";
    EXPECT_GE(slabs.overlapMeasured, 1.0);
    EXPECT_LT(slabs.imbalance, 0.5);
    std::vector<Image> layers;
    for (size_t i = 0; i < weights.size(); ++i) {
      RenderRequest r = frameRequest(149, 111);
      r.slab = slabs.slabs[i];
      r.groups = slabs.groups[i];
      layers.push_back(renderer.render(camera, r));
    }
    EXPECT_IMAGES_EQUAL(full, compositeBackToFront(layers), "slab_partition_" + std::to_string(weights.size()));
    // Every schedule, dense and active-pixel, over the ranks of an in-process transport.
    for (const std::string& schedule : scheduleNames()) {
      for (const bool sparse : {false, true}) {
        Image composed;
        std::mutex m;
        runInProcess(static_cast<int>(layers.size()), [&](Transport& t) {
          CompositeResult r =
              makeSchedule(schedule)->run(t, {.layer = &layers[size_t(t.rank())], .gatherRank = 0, .sparse = sparse});
          if (t.rank() == 0) {
            std::lock_guard lock(m);
            composed = std::move(*r.image);
          }
        });
        EXPECT_IMAGES_EQUAL(full, composed,
                            "slabs_" + schedule + (sparse ? "_sparse_" : "_") + std::to_string(weights.size()));
      }
    }
  }
}

TEST_F(SortBoth, TilesOfSlabsComposedByIlcaEqualTheFullRender) {
  const Scene scene = smallMolecule("molecule", 40000);
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 163, 119, {120, 30, 0.85f});
  const Image full = renderer.render(camera, frameRequest(163, 119));
  // 3 clusters of 2, 3 and 2 nodes: clusters balanced by capacity, slabs inside.
  const std::vector<std::vector<float>> clusters{{1, 1}, {1, 2, 1}, {2, 1}};
  PartitionRequest tiles{.frameWidth = 163, .frameHeight = 119, .camera = &camera, .scene = &scene};
  for (const auto& c : clusters) tiles.capability.push_back(float(std::accumulate(c.begin(), c.end(), 0.0f)));
  const Partition p = makePartitioner("dpbp")->partition(tiles);
  Image frame(163, 119);
  for (size_t k = 0; k < clusters.size(); ++k) {
    const Rect tile = p.nodes[k].rects[0];
    const SlabPartition slabs = partitionSlabs(scene, camera, 163, 119, tile, clusters[k], &p.nodes[k].groups);
    std::vector<Image> layers;
    for (size_t i = 0; i < clusters[k].size(); ++i) {
      RenderRequest r = frameRequest(163, 119);
      r.tile = tile;
      r.slab = slabs.slabs[i];
      r.groups = slabs.groups[i];
      layers.push_back(renderer.render(camera, r));
    }
    Image composed;
    std::mutex m;
    runInProcess(static_cast<int>(layers.size()), [&](Transport& t) {
      CompositeResult r = makeSchedule("ilca")->run(t, {.layer = &layers[size_t(t.rank())], .gatherRank = 0});
      if (t.rank() == 0) {
        std::lock_guard lock(m);
        composed = std::move(*r.image);
      }
    });
    pasteTile(frame, composed, tile.x, tile.y);
  }
  EXPECT_IMAGES_EQUAL(full, frame, "sort_both");
}

}  // namespace
}  // namespace sb::test
