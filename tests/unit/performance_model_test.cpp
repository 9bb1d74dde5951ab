// The analytical model and the planner: the fit recovers constants that generated the
// samples, T(K) follows the equation's terms, and the plan is the model's argmin.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/performance_model.hpp"

namespace sb {
namespace {

constexpr double kOnScreen = 400000;  // the frame's triangles

// A node that drew t of the frame's drawn triangles in all: its share of the frame's own
// triangles costs 1e-4 ms each, the rest (overlap copies) 2.5e-5, plus t0 = 0.5 ms and
// 2e-6 ms per tile pixel.
double nodeMs(double t, double drawnInAll, double tilePixels) {
  const double own = t * kOnScreen / drawnInAll;
  return 0.5 + 1e-4 * own + 2.5e-5 * (t - own) + 2e-6 * tilePixels;
}

VirtualFrame syntheticFrame(const char* layout, double tilePixels, std::vector<uint64_t> triangles,
                            double compositeMs) {
  VirtualFrame f;
  f.layout = ClusterLayout::parse(layout);
  f.tilePixels = tilePixels;
  f.nodeTriangles = triangles;
  double drawn = 0;
  for (uint64_t t : triangles) drawn += double(t);
  for (uint64_t t : triangles) f.nodeRenderMs.push_back(nodeMs(double(t), drawn, tilePixels));
  f.nodeCompositeMs.assign(triangles.size(), compositeMs);
  f.partition.trianglesInFrame = uint64_t(kOnScreen);
  return f;
}

TEST(PerformanceModel, FitRecoversTheConstantsThatMadeTheSamples) {
  std::vector<ModelSample> samples{
      {PipelineMode::SortLast, syntheticFrame("1x4", 1280.0 * 960, {90000, 110000, 100000, 120000}, 6.0)},
      {PipelineMode::SortFirst, syntheticFrame("4x1", 1280.0 * 960 / 4, {120000, 100000, 130000, 110000}, 0.0)},
      {PipelineMode::SortBoth, syntheticFrame("2x2", 1280.0 * 960 / 2, {100000, 140000, 90000, 115000}, 3.0)}};
  const PerformanceModel m = fitPerformanceModel(samples, 1280, 960);
  // Every calibration frame has 4 nodes, so their 4 t0 fold into the own triangles' rate.
  EXPECT_NEAR(m.msPerTriangle, 1e-4 + 4 * 0.5 / kOnScreen, 1e-10);
  EXPECT_NEAR(m.msPerExtraTriangle, 2.5e-5, 1e-10);
  EXPECT_NEAR(m.msPerTilePixel, 2e-6, 1e-11);
  EXPECT_EQ(m.fixedMs, 0.0);
  EXPECT_NEAR(m.pixelsPerMs, 1280.0 * 960 / 6.0, 1.0);  // the median of the compositing nodes' rates
  // The slowest node over the mean: sort-first frames for tiles, the others for slabs.
  const double tilePixels = 1280.0 * 960 / 4, drawn = 460000;
  const double sortFirstMean = (nodeMs(120000, drawn, tilePixels) + nodeMs(100000, drawn, tilePixels) +
                                nodeMs(130000, drawn, tilePixels) + nodeMs(110000, drawn, tilePixels)) /
                               4;
  EXPECT_NEAR(m.renderImbalance, nodeMs(130000, drawn, tilePixels) / sortFirstMean, 1e-9);
  EXPECT_GT(m.slabImbalance, 1.0);
  EXPECT_NE(m.slabImbalance, m.renderImbalance);
  // Sort-first nodes drew 460k of 400k on-screen triangles: overlap 1.15 = (1 + w sqrt(4/P))^2.
  EXPECT_NEAR(m.boxEdgePixels, (std::sqrt(1.15) - 1) / std::sqrt(4.0 / (1280 * 960)), 1e-6);
  EXPECT_THROW(fitPerformanceModel({samples[1]}, 1280, 960), Error);  // no compositing: C unknown
}

TEST(PerformanceModel, FitReadsThePerPeerTimeFromWhatTheExchangeTookAfterTheSlowestRender) {
  std::vector<ModelSample> samples{
      {PipelineMode::SortLast, syntheticFrame("1x4", 1280.0 * 960, {90000, 110000, 100000, 120000}, 6.0)},
      {PipelineMode::SortFirst, syntheticFrame("4x1", 1280.0 * 960 / 4, {120000, 100000, 130000, 110000}, 0.0)},
      {PipelineMode::SortBoth, syntheticFrame("2x2", 1280.0 * 960 / 2, {100000, 140000, 90000, 115000}, 3.0)}};
  const double compositeMs[3] = {6.0, 0, 3.0};
  for (int i : {0, 2}) {
    VirtualFrame& f = samples[size_t(i)].frame;
    const double n = double(f.layout.nodes()) / f.layout.clusters();
    f.bytesInsideClusters = uint64_t(0.25 * f.tilePixels * 4 * (n - 1) * f.layout.clusters());  // sigma = 1/4
    PerformanceModel even;
    even.byteFraction = 0.25;
    f.renderMsMax = 40;
    f.serverMs = f.renderMsMax + compositeMs[i] + even.evenExchangeMs(f.tilePixels, n, 32, f.network) + 0.4 * (n - 1);
  }
  const PerformanceModel m = fitPerformanceModel(samples, 1280, 960);
  EXPECT_NEAR(m.byteFraction, 0.25, 1e-9);
  EXPECT_NEAR(m.perPeerMs, 0.4, 1e-9);
}

TEST(PerformanceModel, FitReadsTheSlabOverlapFromWhatTheSlabsDrew) {
  // Sort-first at K = 4 drew 1.15x; sort-last over 4 slabs drew 1.6x the frame's triangles
  // (K = 1 tile overlap (1 + w sqrt(1/P))^2 on top of 1 + 3z).
  std::vector<ModelSample> samples{
      {PipelineMode::SortLast, syntheticFrame("1x4", 1280.0 * 960, {160000, 160000, 160000, 160000}, 6.0)},
      {PipelineMode::SortFirst, syntheticFrame("4x1", 1280.0 * 960 / 4, {120000, 100000, 130000, 110000}, 0.0)}};
  const PerformanceModel m = fitPerformanceModel(samples, 1280, 960);
  const double tiles = std::pow(1 + m.boxEdgePixels / std::sqrt(1280.0 * 960), 2.0);
  EXPECT_NEAR(m.slabOverlap, (1.6 / tiles - 1) / 3, 1e-9);
  // Depth compositing splits objects: no slab overlap in its server time.
  const NetworkModel net = NetworkModel::preset("2004");
  PerformanceModel flat = m;
  flat.slabOverlap = 0;
  EXPECT_GT(m.serverMs(PipelineMode::SortLast, 1, 4, 1280, 960, 400000, net),
            flat.serverMs(PipelineMode::SortLast, 1, 4, 1280, 960, 400000, net));
  EXPECT_DOUBLE_EQ(m.serverMs(PipelineMode::SortLastDepth, 1, 4, 1280, 960, 400000, net),
                   flat.serverMs(PipelineMode::SortLastDepth, 1, 4, 1280, 960, 400000, net));
  EXPECT_DOUBLE_EQ(m.serverMs(PipelineMode::SortFirst, 4, 4, 1280, 960, 400000, net),
                   flat.serverMs(PipelineMode::SortFirst, 4, 4, 1280, 960, 400000, net));
}

TEST(PerformanceModel, ServerTimeFollowsTheEquationsTerms) {
  PerformanceModel m;
  m.msPerTriangle = 1e-4;
  m.msPerTilePixel = 0;
  m.fixedMs = 1;
  m.pixelsPerMs = 1e5;
  m.boxEdgePixels = 0;
  const NetworkModel net{"test", LinkModel{1e9, 0.1}, LinkModel{1e8, 1}};
  // Sort-first, w = 0: t0 + M / (N DC) = 1 + 1e6 / 4 * 1e-4.
  EXPECT_NEAR(m.serverMs(PipelineMode::SortFirst, 4, 4, 1000, 1000, 1000000, net), 1 + 25, 1e-9);
  // Sort-last over 4 nodes: + P / C + (n-1)/n of P * 32 bits over 1 Gbit/s + 3 latencies.
  const double expected = 26 + 1e6 / 1e5 + 0.75 * 1e6 * 32 / 1e9 * 1e3 + 3 * 0.1;
  EXPECT_NEAR(m.serverMs(PipelineMode::SortLast, 1, 4, 1000, 1000, 1000000, net), expected, 1e-9);
  // ILCA's slabs overlap in depth: z = 0.1 draws 1 + 3 * 0.1 of the triangles over 4 slabs.
  PerformanceModel slabbed = m;
  slabbed.slabOverlap = 0.1;
  EXPECT_NEAR(slabbed.serverMs(PipelineMode::SortLast, 1, 4, 1000, 1000, 1000000, net) - expected, 0.3 * 25, 1e-9);
  // Depth compositing sends 64 bits per pixel.
  EXPECT_NEAR(m.serverMs(PipelineMode::SortLastDepth, 1, 4, 1000, 1000, 1000000, net) - expected,
              0.75 * 1e6 * 32 / 1e9 * 1e3, 1e-9);
  EXPECT_THROW(m.serverMs(PipelineMode::SortBoth, 3, 4, 1000, 1000, 1000, net), Error);
  // Overlap copies at their own rate: w = 1000 gives (1 + 1000 sqrt(4 / 1e6))^2 = 9 = 1 + 8 copies.
  PerformanceModel copies = m;
  copies.boxEdgePixels = 1000;
  copies.calibrationWidth = 1000;
  copies.calibrationHeight = 1000;
  copies.msPerExtraTriangle = 2e-5;
  EXPECT_NEAR(copies.serverMs(PipelineMode::SortFirst, 4, 4, 1000, 1000, 1000000, net), 1 + 250000 * (1e-4 + 8 * 2e-5),
              1e-9);
  // tau adds per peer.
  PerformanceModel waiting = m;
  waiting.perPeerMs = 0.5;
  EXPECT_NEAR(waiting.serverMs(PipelineMode::SortLast, 1, 4, 1000, 1000, 1000000, net) - expected, 3 * 0.5, 1e-9);
}

TEST(LayoutPlanner, EvaluatesEveryDivisorAndPicksTheArgmin) {
  const PerformanceModel m = defaultLavapipeModel();
  for (const char* preset : {"2004", "modern"}) {
    const NetworkModel net = NetworkModel::preset(preset);
    const LayoutPlan plan = planLayout(m, 12, 1280, 960, 1000000, net);
    std::vector<uint32_t> ks;
    double best = 1e300;
    for (const auto& o : plan.options) {
      ks.push_back(o.clusters);
      EXPECT_DOUBLE_EQ(o.serverMs, m.serverMs(layoutMode(o.clusters, 12), o.clusters, 12, 1280, 960, 1000000, net));
      best = std::min(best, o.serverMs);
    }
    EXPECT_EQ(ks, (std::vector<uint32_t>{1, 2, 3, 4, 6, 12}));
    EXPECT_DOUBLE_EQ(m.serverMs(layoutMode(plan.bestClusters, 12), plan.bestClusters, 12, 1280, 960, 1000000, net),
                     best);
    EXPECT_EQ(plan.layout().nodes(), 12u);
  }
  EXPECT_EQ(layoutMode(1, 8), PipelineMode::SortLast);
  EXPECT_EQ(layoutMode(8, 8), PipelineMode::SortFirst);
  EXPECT_EQ(layoutMode(2, 8), PipelineMode::SortBoth);
  EXPECT_THROW(planLayout(m, 0, 1280, 960, 1, NetworkModel::preset("2004")), Error);
}

TEST(LayoutPlanner, AMemoryBudgetDistributesTheModelOrRulesTheLayoutOut) {
  const PerformanceModel m = defaultLavapipeModel();
  const NetworkModel net = NetworkModel::preset("2004");
  // 1000 MB model, 10 MB metadata, 100 MB overhead, 400 MB per node, 8 nodes.
  const NodeMemory memory{
      .modelBytes = 1000000000, .metadataBytes = 10000000, .overheadBytes = 100000000, .budgetBytes = 400000000};
  const LayoutPlan plan = planLayout(m, 8, 1280, 960, 10000000, net, memory);
  ASSERT_EQ(plan.options.size(), 4u);  // K = 1, 2, 4, 8
  for (const LayoutPlan::Option& o : plan.options) {
    const uint32_t n = 8 / o.clusters;
    if (n >= 4) {  // 1/4 or 1/8 of the model fits
      EXPECT_TRUE(o.infeasible.empty()) << o.clusters;
      EXPECT_EQ(o.data, DataPlacement::Distributed);
      EXPECT_EQ(o.mode, o.clusters == 1 ? PipelineMode::SortLastDepth : PipelineMode::SortBothDepth);
      EXPECT_EQ(o.nodeBytes, 1000000000 / n + 10000000 + 100000000);
      EXPECT_DOUBLE_EQ(o.serverMs, m.serverMs(o.mode, o.clusters, 8, 1280, 960, 10000000, net));
    } else {  // half the model (610 MB) does not fit, nor the whole (sort-first)
      EXPECT_NE(o.infeasible, "") << o.clusters;
      EXPECT_TRUE(std::isnan(o.serverMs));
    }
  }
  EXPECT_NE(plan.options.back().infeasible.find("whole model"), std::string::npos) << plan.options.back().infeasible;
  EXPECT_LE(plan.bestClusters, 2u);
  EXPECT_TRUE(plan.best().infeasible.empty());
  // A budget that fits the model replicated changes nothing; one that fits nothing is refused.
  const LayoutPlan roomy = planLayout(m, 8, 1280, 960, 10000000, net, {.modelBytes = 1000, .budgetBytes = 1000000});
  for (const LayoutPlan::Option& o : roomy.options) EXPECT_EQ(o.data, DataPlacement::Replicated);
  EXPECT_EQ(roomy.bestClusters, planLayout(m, 8, 1280, 960, 10000000, net).bestClusters);
  EXPECT_THROW(planLayout(m, 8, 1280, 960, 10000000, net, {.modelBytes = 1000000000, .budgetBytes = 1000}), Error);
}

TEST(LayoutPlanner, OwnerImbalanceComesFromTheTilesOwners) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 200000, .groupSize = 1000});
  std::vector<Camera> cameras;
  for (float yaw : {0.0f, 90.0f, 200.0f})
    cameras.push_back(Camera::orbit(scene.bounds, {yaw, 15.0f, 0.9f}, 4.0f / 3.0f));
  // One tile (the whole frame, every group on screen): the owner runs are equal shares.
  const double one = ownerImbalance(scene, 1, 8, cameras, 320, 240);
  EXPECT_GE(one, 1.0);
  EXPECT_LT(one, 1.15);
  // Four tiles of two owners each: a tile's groups fall unevenly on its owners' runs.
  const double four = ownerImbalance(scene, 4, 8, cameras, 320, 240);
  EXPECT_GT(four, one);
  EXPECT_THROW(ownerImbalance(scene, 3, 8, cameras, 320, 240), Error);
  // The planner scales a distributed layout's render term by it.
  const PerformanceModel m = defaultLavapipeModel();
  const NetworkModel net = NetworkModel::preset("2004");
  NodeMemory memory{.modelBytes = 1000, .budgetBytes = 600};
  memory.ownerImbalance = [](uint32_t k) { return 1.0 + 0.25 * k; };
  const LayoutPlan plan = planLayout(m, 8, 1280, 960, 1000000, net, memory);
  for (const LayoutPlan::Option& o : plan.options) {
    if (o.data != DataPlacement::Distributed) continue;
    EXPECT_DOUBLE_EQ(o.serverMs, m.serverMs(o.mode, o.clusters, 8, 1280, 960, 1000000, net,
                                            m.renderImbalance * (1.0 + 0.25 * o.clusters)));
  }
}

TEST(PerformanceModel, SavesAndLoads) {
  const auto path = std::filesystem::temp_directory_path() / "sortboth_model_test.json";
  PerformanceModel m = defaultLavapipeModel();
  m.renderImbalance = 1.25;
  m.slabImbalance = 1.4;
  m.byteFraction = 0.5;
  m.slabOverlap = 0.07;
  m.msPerExtraTriangle = 3e-5;
  m.perPeerMs = 0.55;
  savePerformanceModel(path.string(), m);
  const PerformanceModel back = loadPerformanceModel(path.string());
  EXPECT_DOUBLE_EQ(back.msPerTriangle, m.msPerTriangle);
  EXPECT_DOUBLE_EQ(back.renderImbalance, 1.25);
  EXPECT_DOUBLE_EQ(back.byteFraction, 0.5);
  EXPECT_DOUBLE_EQ(back.slabOverlap, 0.07);
  EXPECT_DOUBLE_EQ(back.slabImbalance, 1.4);
  EXPECT_DOUBLE_EQ(back.msPerExtraTriangle, 3e-5);
  EXPECT_DOUBLE_EQ(back.perPeerMs, 0.55);
  std::filesystem::remove(path);
  EXPECT_THROW(loadPerformanceModel("/no/such/model.json"), Error);
}

}  // namespace
}  // namespace sb
