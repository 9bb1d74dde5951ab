// Learning from measured render times: the screen cost map moves the factors of slow
// regions up and fast ones down and nowhere else, DPBP follows the map, and slab shares
// move work away from a cluster's slow nodes. All deterministic: the times are given.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"
#include "pipeline/response_shares.hpp"
#include "sortboth/screen_cost_map.hpp"
#include "pipeline/slab_shares.hpp"

namespace sb {
namespace {

TEST(ScreenCostMap, SlowRegionsWeighMoreFastOnesLessAndTheRestIsLeftAlone) {
  ScreenCostMap map(64, 32, 16);  // 4 x 2 cells
  for (uint32_t y : {0u, 31u})
    for (uint32_t x : {0u, 63u}) EXPECT_EQ(map.factorAt(x, y), 1.0f);
  // Left half estimated 100 units, took 30 ms; right half estimated 100 units, took 10 ms.
  const std::vector<std::vector<Rect>> regions{{Rect{0, 0, 32, 32}}, {Rect{32, 0, 32, 16}}};
  map.learn(regions, {100, 100}, {30, 10}, 1.0);
  // The frame ran at 40 ms / 200 units: the left half at 1.5x that, the right at 0.5x.
  EXPECT_FLOAT_EQ(map.factorAt(5, 5), 1.5f);
  EXPECT_FLOAT_EQ(map.factorAt(31, 31), 1.5f);
  EXPECT_FLOAT_EQ(map.factorAt(40, 3), 0.5f);
  EXPECT_FLOAT_EQ(map.factorAt(63, 15), 0.5f);
  EXPECT_FLOAT_EQ(map.factorAt(40, 20), 1.0f);      // in no region
  EXPECT_FLOAT_EQ(map.factorAt(1000, 1000), 1.0f);  // clamped into the last cell
  // A gain below 1 moves part of the way; repeated errors compound up to the clamp.
  map.learn(regions, {100, 100}, {30, 10}, 0.5);
  EXPECT_NEAR(map.factorAt(5, 5), 1.5f * std::sqrt(1.5f), 1e-5f);
  for (int i = 0; i < 40; ++i) map.learn(regions, {100, 100}, {30, 10}, 1.0);
  EXPECT_FLOAT_EQ(map.factorAt(5, 5), 16.0f);
  EXPECT_FLOAT_EQ(map.factorAt(40, 3), 1.0f / 16.0f);
  map.reset();
  EXPECT_EQ(map.factorAt(5, 5), 1.0f);
}

TEST(ScreenCostMap, PartialEdgeCellsAndRegionsSmallerThanACellLearnToo) {
  ScreenCostMap map(40, 40, 16);  // 3 x 3 cells, the last ones 8 pixels wide
  map.learn({{Rect{0, 0, 32, 40}}, {Rect{32, 0, 8, 40}}}, {100, 100}, {10, 30}, 1.0);
  EXPECT_FLOAT_EQ(map.factorAt(39, 39), 1.5f);  // the 8-pixel column's centre is inside the frame
  EXPECT_FLOAT_EQ(map.factorAt(0, 0), 0.5f);
  // A 3x3-pixel region holds no cell centre: the cell under its own centre moves too,
  // on top of the move of the neighbour that holds the centre (1.5 x 0.5).
  ScreenCostMap small(64, 64, 16);
  small.learn({{Rect{0, 0, 3, 3}}, {Rect{3, 0, 61, 64}, Rect{0, 3, 3, 61}}}, {100, 100}, {30, 10}, 1.0);
  EXPECT_FLOAT_EQ(small.factorAt(1, 1), 0.75f);
  EXPECT_FLOAT_EQ(small.factorAt(40, 40), 0.5f);
}

TEST(ScreenCostMap, RegionsWithoutEstimateOrTimeTeachNothingAndBadInputIsRefused) {
  ScreenCostMap map(64, 32, 16);
  const std::vector<std::vector<Rect>> regions{{Rect{0, 0, 32, 32}}, {Rect{32, 0, 32, 32}}};
  map.learn(regions, {0, 100}, {5, 10}, 1.0);  // one region left, nothing to compare it with
  EXPECT_EQ(map.factorAt(5, 5), 1.0f);
  EXPECT_EQ(map.factorAt(40, 5), 1.0f);
  map.learn(regions, {0, 0}, {0, 0}, 1.0);  // an empty frame
  EXPECT_EQ(map.factorAt(40, 5), 1.0f);
  EXPECT_THROW(map.learn(regions, {1}, {1, 2}), Error);
  EXPECT_THROW(map.learn(regions, {1, 2}, {-1, 2}), Error);
  EXPECT_THROW(map.learn(regions, {1, std::nan("")}, {1, 2}), Error);
  EXPECT_THROW(ScreenCostMap(0, 10), Error);
  EXPECT_THROW(ScreenCostMap(10, 10, 0), Error);
}

TEST(ScreenCostMap, DpbpGivesSlowRegionsSmallerTiles) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 30000, .seed = 5, .groupSize = 300});
  const uint32_t w = 160, h = 120;
  const Camera camera = Camera::orbit(scene.bounds, {40, 25, 0.9f}, float(w) / float(h));
  PartitionRequest request{.frameWidth = w, .frameHeight = h, .camera = &camera, .scene = &scene};
  request.capability = {1, 1};
  request.options.feedbackPasses = 0;
  const Partition plain = makePartitioner("dpbp")->partition(request);
  const Rect first = plain.nodes[0].rects[0];
  // Node 0's region took three times its share: the map makes it weigh more, so it shrinks.
  ScreenCostMap map(w, h, 8);
  map.learn({plain.nodes[0].rects, plain.nodes[1].rects}, {plain.nodes[0].cost, plain.nodes[1].cost}, {3, 1}, 1.0);
  request.costMap = &map;
  const Partition corrected = makePartitioner("dpbp")->partition(request);
  const Rect after = corrected.nodes[0].rects[0];
  EXPECT_LT(uint64_t{after.width} * after.height, uint64_t{first.width} * first.height);
  // A map for another frame size is ignored.
  ScreenCostMap other(w + 1, h, 8);
  other.learn({plain.nodes[0].rects, plain.nodes[1].rects}, {1, 1}, {3, 1}, 1.0);
  request.costMap = &other;
  EXPECT_EQ(makePartitioner("dpbp")->partition(request).nodes[0].rects[0], first);
}

TEST(SlabShares, SlowNodesGetLessMeanStaysOneAndIdleNodesTeachNothing) {
  SlabShares shares(3);
  EXPECT_EQ(shares.weights({1, 2, 1}), (std::vector<float>{1, 2, 1}));
  shares.learn({20, 10, 0}, 1.0);  // node 2 drew nothing: only 0 and 1 compare, mean 15
  const std::vector<double>& s = shares.shares();
  EXPECT_LT(s[0], s[2]);
  EXPECT_GT(s[1], s[2]);
  EXPECT_NEAR(s[0] / s[1], (15.0 / 20.0) / (15.0 / 10.0), 1e-12);
  EXPECT_NEAR(std::accumulate(s.begin(), s.end(), 0.0), 3.0, 1e-12);
  const std::vector<float> w = shares.weights({1, 1, 2});
  EXPECT_FLOAT_EQ(w[2], 2.0f * float(s[2]));
  for (int i = 0; i < 50; ++i) shares.learn({100, 1, 1}, 1.0);
  EXPECT_GE(shares.shares()[0], 0.25);
  EXPECT_LE(shares.shares()[1], 4.0);
  EXPECT_THROW(shares.learn({1, 2}), Error);
  EXPECT_THROW(shares.learn({1, -2, 1}), Error);
  EXPECT_THROW(shares.weights({1, 1}), Error);
  EXPECT_THROW(SlabShares(0), Error);
}

TEST(ResponseShares, ALateClusterGetsLessAndEqualOverheadsKeepTheCapabilities) {
  ResponseShares shares({1, 2, 1});
  EXPECT_EQ(shares.weights(), (std::vector<float>{1, 2, 1}));
  // The same overhead everywhere moves nothing: shares stay by capability.
  shares.learn({30, 30, 30}, {20, 20, 20});
  EXPECT_NEAR(shares.weights()[0], 1.0f, 1e-5f);
  EXPECT_NEAR(shares.weights()[1], 2.0f, 1e-5f);
  // Then cluster 2 answers 24 ms after its render, the others at once. Work: 20*1 + 20*2 +
  // 20*1 = 80 ms at speed 1. Overheads smoothed: 5, 5, 17. Level T = (80 + 5*1 + 5*2 +
  // 17*1) / 4; share k = (T - overhead k) * capability k / 80, summing to 1.
  ResponseShares late({1, 2, 1});
  late.learn({30, 30, 30}, {20, 20, 20});
  late.learn({20, 20, 44}, {20, 20, 20});
  EXPECT_NEAR(late.overheadMs()[2], 0.5 * (10 + 24), 1e-12);
  const double level = (80 + 5 * 1 + 5 * 2 + 17 * 1) / 4.0;
  EXPECT_NEAR(late.weights()[0], (level - 5) * 1 / 80 * 4, 1e-5);
  EXPECT_NEAR(late.weights()[2], (level - 17) * 1 / 80 * 4, 1e-5);
  EXPECT_NEAR(late.weights()[0] + late.weights()[1] + late.weights()[2], 4.0f, 1e-5f);
  // A link far slower than the whole frame's work: the least share, the rest by capability.
  for (int i = 0; i < 10; ++i) late.learn({20, 20, 1000}, {20, 20, 20});
  EXPECT_NEAR(late.weights()[2], ResponseShares::kLeastShare * 1, 1e-5);
  EXPECT_NEAR(late.weights()[1] / late.weights()[0], 2.0f, 1e-4f);
  // The link is well again: within a few frames its share is back.
  for (int i = 0; i < 14; ++i) late.learn({30, 30, 30}, {20, 20, 20});
  EXPECT_NEAR(late.weights()[2], 1.0f, 0.01f);
  // A frame that drew nothing teaches nothing; bad input is refused.
  const std::vector<float> before = late.weights();
  late.learn({5, 900, 5}, {0, 0, 0});
  EXPECT_EQ(late.weights(), before);
  EXPECT_THROW(late.learn({1, 2}, {1, 2, 3}), Error);
  EXPECT_THROW(late.learn({1, -2, 1}, {1, 1, 1}), Error);
  EXPECT_THROW(late.learn({1, 2, 1}, {1, NAN, 1}), Error);
  EXPECT_THROW(ResponseShares({}), Error);
  EXPECT_THROW(ResponseShares({1, 0}), Error);
}

}  // namespace
}  // namespace sb
