// Sort-first partitioners: tiles cover the frame exactly, lists hold exactly the groups
// touching a node's tiles, any n works, impossible requests fail clearly, weights are
// honoured, DPBP beats the baselines and refinement reduces overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "partition/partition_rate_tree.hpp"
#include "partition/screen_projection.hpp"
#include "sortboth/partition.hpp"

namespace sb {
namespace {

struct Frame {
  Scene scene;
  Camera camera;
  uint32_t width, height;
};

Frame makeFrame(uint32_t width, uint32_t height, uint64_t triangles = 30000, uint32_t groupSize = 300,
                OrbitView view = {40, 25, 0.9f}) {
  Frame f{makeBuiltinScene("molecule", {.triangles = triangles, .seed = 5, .groupSize = groupSize}), {}, width, height};
  f.camera = Camera::orbit(f.scene.bounds, view, float(width) / float(height));
  return f;
}

PartitionRequest requestFor(const Frame& f, uint32_t n, std::vector<float> weights = {}) {
  PartitionRequest r{.frameWidth = f.width, .frameHeight = f.height, .camera = &f.camera, .scene = &f.scene};
  r.capability = weights.empty() ? std::vector<float>(n, 1.0f) : weights;
  return r;
}

const std::vector<std::string> kCpuAlgorithms{"dpbp", "static", "interleaved", "median-cut", "mahd"};

void expectCoverAndExactLists(const Partition& p, const Frame& f, const PartitionOptions& options,
                              const std::string& label) {
  // Every pixel in exactly one rect.
  std::vector<uint8_t> owners(size_t{f.width} * f.height, 0);
  for (const NodeWork& node : p.nodes) {
    ASSERT_FALSE(node.rects.empty()) << label;
    for (const Rect& r : node.rects) {
      ASSERT_FALSE(r.empty()) << label;
      ASSERT_TRUE(r.fitsIn(f.width, f.height)) << label;
      for (uint32_t y = r.y; y < r.y + r.height; ++y)
        for (uint32_t x = r.x; x < r.x + r.width; ++x) ++owners[size_t{y} * f.width + x];
    }
  }
  for (uint8_t o : owners) ASSERT_EQ(o, 1) << label << ": rects overlap or leave holes";
  // Lists: exactly the groups of units whose interval touches one of the node's rects.
  const std::vector<ScreenInterval> intervals = projectUnits(f.scene, f.camera, f.width, f.height, options);
  for (const NodeWork& node : p.nodes) {
    std::set<uint32_t> expected;
    for (const ScreenInterval& s : intervals) {
      for (const Rect& r : node.rects) {
        if (s.x1 >= r.x && s.x0 < r.x + r.width && s.y1 >= r.y && s.y0 < r.y + r.height) {
          const GroupNode& unit = f.scene.groupTree[s.unit];
          for (uint32_t g = unit.firstGroup; g < unit.firstGroup + unit.groupCount; ++g) expected.insert(g);
        }
      }
    }
    ASSERT_EQ(std::vector<uint32_t>(expected.begin(), expected.end()), node.groups) << label;
  }
}

TEST(PartitionRateTree, MinimumHeightForAnyCount) {
  for (uint32_t n = 1; n <= 33; ++n) {
    std::vector<float> weights(n);
    for (uint32_t i = 0; i < n; ++i) weights[i] = 1.0f + float(i % 3);
    const auto tree = buildPartitionRateTree(weights);
    EXPECT_EQ(tree.size(), 2 * n - 1);
    EXPECT_EQ(tree[0].leafCount, n);
    uint32_t height = 0;
    std::function<void(int32_t, uint32_t)> walk = [&](int32_t i, uint32_t depth) {
      const RateTreeNode& node = tree[static_cast<size_t>(i)];
      if (node.leafCount == 1) {
        height = std::max(height, depth);
        EXPECT_FLOAT_EQ(float(node.weight), weights[node.firstLeaf]);
        return;
      }
      const auto& a = tree[static_cast<size_t>(node.children[0])];
      const auto& b = tree[static_cast<size_t>(node.children[1])];
      EXPECT_EQ(a.leafCount + b.leafCount, node.leafCount);
      EXPECT_EQ(b.firstLeaf, a.firstLeaf + a.leafCount);
      EXPECT_NEAR(a.weight + b.weight, node.weight, 1e-9);
      walk(node.children[0], depth + 1);
      walk(node.children[1], depth + 1);
    };
    walk(0, 0);
    EXPECT_EQ(height, n == 1 ? 0u : static_cast<uint32_t>(std::ceil(std::log2(double(n))))) << n;
  }
}

TEST(Partitioners, TilesCoverTheFrameAndListsAreExact) {
  const Frame f = makeFrame(161, 121);
  for (const std::string& algo : kCpuAlgorithms) {
    auto partitioner = makePartitioner(algo);
    for (uint32_t n : {1u, 2u, 3u, 5u, 7u, 8u, 16u}) {
      const PartitionRequest request = requestFor(f, n);
      const Partition p = partitioner->partition(request);
      ASSERT_EQ(p.nodes.size(), n);
      expectCoverAndExactLists(p, f, request.options, algo + " n=" + std::to_string(n));
      EXPECT_GE(p.metrics.overlapMeasured, 1.0);
      if (algo != "interleaved") {
        for (const NodeWork& node : p.nodes) EXPECT_EQ(node.rects.size(), 1u) << algo;
      }
    }
  }
}

TEST(Partitioners, PiecesOfGroupBoxesKeepTheListsExact) {
  // Cutting boxes into pieces changes where cuts go, never which groups a region gets:
  // a group goes to a region exactly when its whole box touches it.
  const Frame f = makeFrame(161, 121);
  for (const std::string& algo : kCpuAlgorithms) {
    for (uint32_t pieces : {2u, 4u}) {
      for (uint32_t n : {2u, 5u, 16u}) {
        PartitionRequest request = requestFor(f, n);
        request.options.subBoxesPerAxis = pieces;
        const Partition p = makePartitioner(algo)->partition(request);
        expectCoverAndExactLists(p, f, request.options,
                                 algo + " pieces=" + std::to_string(pieces) + " n=" + std::to_string(n));
        const Partition whole = makePartitioner(algo)->partition(requestFor(f, n));
        EXPECT_EQ(p.metrics.trianglesInFrame, whole.metrics.trianglesInFrame)
            << algo;  // pieces of one group count once
        EXPECT_EQ(p.metrics.unitsInFrame, whole.metrics.unitsInFrame) << algo;
        for (const NodeWork& node : p.nodes) {
          uint64_t triangles = 0;
          for (uint32_t g : node.groups) triangles += f.scene.groups[g].triangleCount();
          EXPECT_EQ(node.triangles, triangles) << algo;
        }
      }
    }
  }
}

TEST(Partitioners, CostCellsKeepTheListsExact) {
  // A group goes to a region exactly when one of its cells' boxes touches it; a node's
  // cost is then the triangles of the cells it touches.
  const Frame f = makeFrame(161, 121, 30000, 1000);
  for (const std::string& algo : kCpuAlgorithms) {
    for (uint32_t n : {2u, 5u, 16u}) {
      PartitionRequest request = requestFor(f, n);
      request.options.costCells = true;
      request.options.subBoxesPerAxis = 4;  // cut only from units without cells: here none
      const Partition p = makePartitioner(algo)->partition(request);
      expectCoverAndExactLists(p, f, request.options, algo + " cells n=" + std::to_string(n));
      const Partition whole = makePartitioner(algo)->partition(requestFor(f, n));
      EXPECT_EQ(p.metrics.trianglesInFrame, whole.metrics.trianglesInFrame) << algo;  // cells of one group count once
      EXPECT_EQ(p.metrics.unitsInFrame, whole.metrics.unitsInFrame) << algo;
    }
  }
}

TEST(CostCells, OneIntervalPerCellOnScreenWeighingItsTriangles) {
  const Frame f = makeFrame(161, 121, 30000, 1000);
  PartitionOptions options;
  // Groups projected from their axis-aligned boxes, which hold every box of their cells
  // (their oriented boxes hold the cells' vertices, not the cells' axis-aligned boxes).
  Scene axisAligned = f.scene;
  for (GroupNode& node : axisAligned.groupTree) {
    if (!node.isLeaf()) continue;
    const Aabb& b = axisAligned.groups[node.firstGroup].bounds;
    node.box = OrientedBox{.center = (b.min + b.max) * 0.5f, .halfExtent = (b.max - b.min) * 0.5f};
  }
  const std::vector<ScreenInterval> groups = projectUnits(axisAligned, f.camera, f.width, f.height, options);
  options.costCells = true;
  const std::vector<ScreenInterval> cells = projectUnits(f.scene, f.camera, f.width, f.height, options);
  EXPECT_EQ(cells.size(), f.scene.costCells.size());  // the whole molecule is in view
  uint64_t groupWeight = 0, cellWeight = 0;
  for (const ScreenInterval& s : groups) groupWeight += s.weight;
  for (const ScreenInterval& s : cells) cellWeight += s.weight;
  EXPECT_EQ(cellWeight, groupWeight);
  // Each cell's interval lies inside its group's (a box inside a box, same margins), up to
  // a pixel of rounding.
  for (const ScreenInterval& c : cells) {
    const auto g =
        std::find_if(groups.begin(), groups.end(), [&](const ScreenInterval& s) { return s.unit == c.unit; });
    ASSERT_NE(g, groups.end());
    EXPECT_GE(int(c.x0) + 1, int(g->x0));
    EXPECT_LE(c.x1, g->x1 + 1);
    EXPECT_GE(int(c.y0) + 1, int(g->y0));
    EXPECT_LE(c.y1, g->y1 + 1);
  }
}

TEST(Partitioners, OneNodeGetsTheWholeFrameAndEveryVisibleGroup) {
  const Frame f = makeFrame(100, 80);
  const Partition p = makePartitioner("dpbp")->partition(requestFor(f, 1));
  ASSERT_EQ(p.nodes.size(), 1u);
  EXPECT_EQ(p.nodes[0].rects[0], (Rect{0, 0, 100, 80}));
  EXPECT_EQ(p.nodes[0].triangles, p.metrics.trianglesInFrame);
  EXPECT_DOUBLE_EQ(p.metrics.overlapMeasured, 1.0);
  EXPECT_DOUBLE_EQ(p.metrics.imbalanceTriangles, 0.0);
}

TEST(Partitioners, EverythingOffScreenGivesEmptyListsNotErrors) {
  Frame f = makeFrame(120, 90);
  // Look the other way: the molecule is behind the camera.
  f.camera.view = glm::rotate(glm::mat4(1.0f), glm::radians(180.0f), glm::vec3(0, 1, 0)) * f.camera.view;
  for (const std::string& algo : kCpuAlgorithms) {
    const Partition p = makePartitioner(algo)->partition(requestFor(f, 4));
    EXPECT_EQ(p.metrics.trianglesInFrame, 0u) << algo;
    for (const NodeWork& node : p.nodes) EXPECT_TRUE(node.groups.empty()) << algo;
    EXPECT_TRUE(std::isfinite(p.metrics.overlapMeasured) && std::isfinite(p.metrics.imbalanceTriangles)) << algo;
    expectCoverAndExactLists(p, f, {}, algo + " off-screen");
  }
}

TEST(Partitioners, ImpossibleRequestsAreClearErrors) {
  const Frame f = makeFrame(3, 1, 2000, 100);
  for (const std::string& algo : kCpuAlgorithms) {
    auto partitioner = makePartitioner(algo);
    EXPECT_THROW(partitioner->partition(requestFor(f, 4)), Error) << algo << ": 3 pixels for 4 tiles";
    EXPECT_NO_THROW(partitioner->partition(requestFor(f, 3))) << algo;
    for (const std::vector<float>& bad :
         {std::vector<float>{1, 0}, std::vector<float>{1, -2}, std::vector<float>{NAN, 1}}) {
      try {
        partitioner->partition(requestFor(f, 2, bad));
        ADD_FAILURE() << algo << " accepted bad weights";
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find("capabilities"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_THROW(makePartitioner("voronoi"), Error);
  EXPECT_THROW(makePartitioner("dpbp-gpu"), Error) << "needs a device";
  PartitionRequest noScene = requestFor(f, 1);
  noScene.scene = nullptr;
  EXPECT_THROW(makePartitioner("dpbp")->partition(noScene), Error);
}

TEST(Dpbp, HonoursCapabilityWeights) {
  const Frame f = makeFrame(640, 480, 200000, 256);
  const std::vector<float> weights{1, 2, 3, 4};
  const Partition p = makePartitioner("dpbp")->partition(requestFor(f, 4, weights));
  double mean = 0;
  for (size_t j = 0; j < 4; ++j) mean += p.nodes[j].cost / weights[j] / 4.0;
  for (size_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(p.nodes[j].cost / weights[j] / mean, 1.0, 0.10) << "node " << j << " cost " << p.nodes[j].cost;
  }
  EXPECT_LT(p.nodes[0].triangles, p.nodes[3].triangles);
}

TEST(Dpbp, BeatsEveryBaselineOnImbalance) {
  const Frame f = makeFrame(640, 480, 200000, 512, {20, 10, 1.0f});
  for (uint32_t n : {4u, 8u, 16u}) {
    const double dpbp = makePartitioner("dpbp")->partition(requestFor(f, n)).metrics.imbalanceTriangles;
    EXPECT_LT(dpbp, 0.10) << n;
    for (const char* baseline : {"static", "interleaved", "median-cut", "mahd"}) {
      EXPECT_LT(dpbp, makePartitioner(baseline)->partition(requestFor(f, n)).metrics.imbalanceTriangles)
          << baseline << " n=" << n;
    }
  }
}

TEST(Dpbp, CutSearchNeverRaisesTheImbalanceAndStaysExact) {
  const Frame f = makeFrame(640, 480, 200000, 256, {20, 10, 1.0f});
  for (uint32_t n : {5u, 16u, 24u, 32u}) {
    PartitionRequest plain = requestFor(f, n);
    plain.options.cutSearchMoves = 0;
    PartitionRequest searched = plain;
    searched.options.cutSearchMoves = 4;
    const Partition a = makePartitioner("dpbp")->partition(plain);
    const Partition b = makePartitioner("dpbp")->partition(searched);
    EXPECT_LE(b.metrics.imbalanceTriangles, a.metrics.imbalanceTriangles) << n;
    // From about 24 tiles the dense middle's tiles are small enough to gain (here 5.0 ->
    // 4.3 % and 5.8 -> 4.9 %; at 16 the passes' 2.9 % is already a local minimum).
    if (n >= 24) EXPECT_LT(b.metrics.imbalanceTriangles, a.metrics.imbalanceTriangles) << n;
    PartitionRequest escalated = searched;
    escalated.options.cutSearchEscalate = true;
    EXPECT_LE(makePartitioner("dpbp")->partition(escalated).metrics.imbalanceTriangles, b.metrics.imbalanceTriangles)
        << n;
    // The moved cuts still tile the frame, and every listed group touches its tile.
    uint64_t area = 0;
    for (const NodeWork& node : b.nodes) area += uint64_t{node.rects[0].width} * node.rects[0].height;
    EXPECT_EQ(area, uint64_t{640} * 480) << n;
    const std::vector<ScreenInterval> units = projectUnits(f.scene, f.camera, f.width, f.height, {});
    for (const NodeWork& node : b.nodes) {
      const Rect& r = node.rects[0];
      std::set<uint32_t> touching;
      for (const ScreenInterval& s : units)
        if (s.x1 >= r.x && s.x0 < r.x + r.width && s.y1 >= r.y && s.y0 < r.y + r.height)
          touching.insert(f.scene.groupTree[s.unit].firstGroup);
      EXPECT_EQ(std::set<uint32_t>(node.groups.begin(), node.groups.end()), touching) << n;
    }
  }
}

TEST(Dpbp, WarmStartCarriesTheFeedbackOverCoherentFrames) {
  // A slow orbit, one pass per frame: cold, every frame starts from the capability ratios;
  // warm, from the ratios the previous frame's loads called for.
  Frame f = makeFrame(640, 480, 200000, 256);
  std::vector<double> cold, warm;
  auto coldDpbp = makePartitioner("dpbp"), warmDpbp = makePartitioner("dpbp");
  for (int frame = 0; frame < 12; ++frame) {
    f.camera = Camera::orbit(f.scene.bounds, {40.0f + 2.0f * float(frame), 25, 0.9f}, 640.0f / 480.0f);
    PartitionRequest request = requestFor(f, 16);
    request.options.feedbackPasses = 0;
    request.options.cutSearchMoves = 0;
    cold.push_back(coldDpbp->partition(request).metrics.imbalanceTriangles);
    request.options.warmStart = true;
    const Partition p = warmDpbp->partition(request);
    warm.push_back(p.metrics.imbalanceTriangles);
    expectCoverAndExactLists(p, f, request.options, "warm frame " + std::to_string(frame));
  }
  EXPECT_EQ(warm[0], cold[0]);  // nothing to start from yet
  std::sort(cold.begin() + 1, cold.end());
  std::sort(warm.begin() + 1, warm.end());
  EXPECT_LT(warm[6], 0.7 * cold[6]) << "median warm " << warm[6] << " vs cold " << cold[6];
}

TEST(Dpbp, WarmStartIgnoresAStartFoundForOtherNodes) {
  const Frame f = makeFrame(320, 240, 30000, 300);
  PartitionRequest four = requestFor(f, 4, {1, 2, 3, 4});
  four.options.warmStart = true;
  PartitionRequest other = four;
  other.capability = {4, 3, 2, 1};
  auto dpbp = makePartitioner("dpbp");
  dpbp->partition(four);
  const Partition a = dpbp->partition(other);
  const Partition b = makePartitioner("dpbp")->partition(other);
  for (size_t j = 0; j < 4; ++j) EXPECT_EQ(a.nodes[j].rects, b.nodes[j].rects) << j;
}

TEST(Dpbp, RefiningCoarseUnitsAtCutsReducesOverlap) {
  const Frame f = makeFrame(640, 480, 200000, 256);
  PartitionRequest coarse = requestFor(f, 16);
  coarse.options.coarseLevels = 4;  // units of ~16 groups
  coarse.options.refineDepth = 0;
  PartitionRequest refined = coarse;
  refined.options.refineDepth = 4;
  auto dpbp = makePartitioner("dpbp");
  const Partition a = dpbp->partition(coarse);
  const Partition b = dpbp->partition(refined);
  EXPECT_LT(b.metrics.overlapMeasured, a.metrics.overlapMeasured);
  EXPECT_LT(b.metrics.listBytes, a.metrics.listBytes);
  // Refined lists are still complete: every group touching a tile's area is listed.
  const std::vector<ScreenInterval> leaves = projectUnits(f.scene, f.camera, f.width, f.height, {});
  for (const NodeWork& node : b.nodes) {
    const std::set<uint32_t> listed(node.groups.begin(), node.groups.end());
    for (const ScreenInterval& s : leaves) {
      const Rect& r = node.rects[0];
      if (s.x1 >= r.x && s.x0 < r.x + r.width && s.y1 >= r.y && s.y0 < r.y + r.height) {
        ASSERT_TRUE(listed.count(f.scene.groupTree[s.unit].firstGroup)) << "a touching group is missing";
      }
    }
  }
}

TEST(Metrics, PredictedOverlapFollowsEquation416ForEqualTiles) {
  const Frame f = makeFrame(400, 400, 50000, 300);
  const Partition p = makePartitioner("static")->partition(requestFor(f, 4));
  const double w = p.metrics.meanBoxWidth, h = p.metrics.meanBoxHeight;
  EXPECT_NEAR(p.metrics.overlapPredicted, ((200 + w) / 200) * ((200 + h) / 200), 1e-9);
  EXPECT_GT(p.metrics.listBytes, 0u);
}

}  // namespace
}  // namespace sb

namespace sb {
namespace {

TEST(CostCalibration, RecoversKnownCoefficientsAndRoundTrips) {
  std::vector<CostSample> samples;
  for (double t : {1e4, 5e4, 2e5, 1e6})
    for (double p : {1e4, 3e5, 1.2e6}) samples.push_back({t, p, 2.0 + 5e-5 * t + 1.5e-5 * p});
  const CostCalibration c = fitCostModel(samples);
  EXPECT_NEAR(c.fixedMs, 2.0, 1e-6);
  EXPECT_NEAR(c.msPerTriangle, 5e-5, 1e-12);
  EXPECT_NEAR(c.msPerPixel, 1.5e-5, 1e-12);
  EXPECT_NEAR(c.k, 0.3, 1e-6);
  const std::string path = (std::filesystem::temp_directory_path() / "sortboth-k.json").string();
  saveCostCalibration(path, c);
  EXPECT_NEAR(loadCostCalibration(path).k, 0.3, 1e-9);
  std::ofstream(path) << "{\"k\": -1}";
  EXPECT_THROW(loadCostCalibration(path), LoadError);
  std::filesystem::remove(path);
  EXPECT_THROW(fitCostModel({{1, 1, 1}, {2, 2, 2}}), Error) << "too few samples";
  EXPECT_THROW(fitCostModel({{1, 2, 1}, {2, 4, 2}, {3, 6, 3}, {4, 8, 4}}), Error) << "pixels proportional to triangles";
}

TEST(ComputeDevice, NamesAndCpuFallback) {
  EXPECT_EQ(parseComputeDevice("auto"), ComputeDevice::Auto);
  EXPECT_EQ(parseComputeDevice("gpu"), ComputeDevice::Gpu);
  EXPECT_THROW(parseComputeDevice("tpu"), Error);
  EXPECT_STREQ(makeDpbpPartitioner(ComputeDevice::Auto, nullptr)->name(), "dpbp");
  EXPECT_THROW(makeDpbpPartitioner(ComputeDevice::Gpu, nullptr), Error);
}

}  // namespace
}  // namespace sb
