// The analytical model and the planner: the fit recovers constants that generated the
// samples, T(K) follows the equation's terms, and the plan is the model's argmin.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sortboth/error.hpp"
#include "sortboth/performance_model.hpp"

namespace sb {
namespace {

// A frame whose nodes took exactly t0 + a * triangles + b * tile pixels.
VirtualFrame syntheticFrame(const char* layout, double tilePixels, std::vector<uint64_t> triangles, double compositeMs) {
  VirtualFrame f;
  f.layout = ClusterLayout::parse(layout);
  f.tilePixels = tilePixels;
  f.nodeTriangles = triangles;
  for (uint64_t t : triangles) f.nodeRenderMs.push_back(0.5 + 1e-4 * double(t) + 2e-6 * tilePixels);
  f.nodeCompositeMs.assign(triangles.size(), compositeMs);
  f.partition.trianglesInFrame = 400000;
  return f;
}

TEST(PerformanceModel, FitRecoversTheConstantsThatMadeTheSamples) {
  std::vector<ModelSample> samples{
      {PipelineMode::SortLast, syntheticFrame("1x4", 1280.0 * 960, {90000, 110000, 100000, 120000}, 6.0)},
      {PipelineMode::SortFirst, syntheticFrame("4x1", 1280.0 * 960 / 4, {120000, 100000, 130000, 110000}, 0.0)},
      {PipelineMode::SortBoth, syntheticFrame("2x2", 1280.0 * 960 / 2, {100000, 140000, 90000, 115000}, 3.0)}};
  const PerformanceModel m = fitPerformanceModel(samples, 1280, 960);
  EXPECT_NEAR(m.msPerTriangle, 1e-4, 1e-7);
  EXPECT_NEAR(m.msPerTilePixel, 2e-6, 1e-8);
  EXPECT_NEAR(m.fixedMs, 0.5, 1e-3);
  EXPECT_NEAR(m.pixelsPerMs, 1280.0 * 960 / 6.0, 1.0);  // the median of the compositing nodes' rates
  // The slowest node over the mean: sort-first frames for tiles, the others for slabs.
  const auto ms = [](double t, double pixels) { return 0.5 + 1e-4 * t + 2e-6 * pixels; };
  const double tilePixels = 1280.0 * 960 / 4;
  const double sortFirstMean = (ms(120000, tilePixels) + ms(100000, tilePixels) + ms(130000, tilePixels) + ms(110000, tilePixels)) / 4;
  EXPECT_NEAR(m.renderImbalance, ms(130000, tilePixels) / sortFirstMean, 1e-9);
  EXPECT_GT(m.slabImbalance, 1.0);
  EXPECT_NE(m.slabImbalance, m.renderImbalance);
  // Sort-first nodes drew 460k of 400k on-screen triangles: overlap 1.15 = (1 + w sqrt(4/P))^2.
  EXPECT_NEAR(m.boxEdgePixels, (std::sqrt(1.15) - 1) / std::sqrt(4.0 / (1280 * 960)), 1e-6);
  EXPECT_THROW(fitPerformanceModel({samples[1]}, 1280, 960), Error);  // no compositing: C unknown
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
  EXPECT_GT(m.serverMs(PipelineMode::SortLast, 1, 4, 1280, 960, 400000, net), flat.serverMs(PipelineMode::SortLast, 1, 4, 1280, 960, 400000, net));
  EXPECT_DOUBLE_EQ(m.serverMs(PipelineMode::SortLastDepth, 1, 4, 1280, 960, 400000, net),
                   flat.serverMs(PipelineMode::SortLastDepth, 1, 4, 1280, 960, 400000, net));
  EXPECT_DOUBLE_EQ(m.serverMs(PipelineMode::SortFirst, 4, 4, 1280, 960, 400000, net), flat.serverMs(PipelineMode::SortFirst, 4, 4, 1280, 960, 400000, net));
}

TEST(PerformanceModel, ServerTimeFollowsTheEquationsTerms) {
  PerformanceModel m;
  m.msPerTriangle = 1e-4, m.msPerTilePixel = 0, m.fixedMs = 1, m.pixelsPerMs = 1e5, m.boxEdgePixels = 0;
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
  EXPECT_NEAR(m.serverMs(PipelineMode::SortLastDepth, 1, 4, 1000, 1000, 1000000, net) - expected, 0.75 * 1e6 * 32 / 1e9 * 1e3, 1e-9);
  EXPECT_THROW(m.serverMs(PipelineMode::SortBoth, 3, 4, 1000, 1000, 1000, net), Error);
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
    EXPECT_DOUBLE_EQ(m.serverMs(layoutMode(plan.bestClusters, 12), plan.bestClusters, 12, 1280, 960, 1000000, net), best);
    EXPECT_EQ(plan.layout().nodes(), 12u);
  }
  EXPECT_EQ(layoutMode(1, 8), PipelineMode::SortLast);
  EXPECT_EQ(layoutMode(8, 8), PipelineMode::SortFirst);
  EXPECT_EQ(layoutMode(2, 8), PipelineMode::SortBoth);
  EXPECT_THROW(planLayout(m, 0, 1280, 960, 1, NetworkModel::preset("2004")), Error);
}

TEST(PerformanceModel, SavesAndLoads) {
  const auto path = std::filesystem::temp_directory_path() / "sortboth_model_test.json";
  PerformanceModel m = defaultLavapipeModel();
  m.renderImbalance = 1.25, m.slabImbalance = 1.4, m.byteFraction = 0.5, m.slabOverlap = 0.07;
  savePerformanceModel(path.string(), m);
  const PerformanceModel back = loadPerformanceModel(path.string());
  EXPECT_DOUBLE_EQ(back.msPerTriangle, m.msPerTriangle);
  EXPECT_DOUBLE_EQ(back.renderImbalance, 1.25);
  EXPECT_DOUBLE_EQ(back.byteFraction, 0.5);
  EXPECT_DOUBLE_EQ(back.slabOverlap, 0.07);
  EXPECT_DOUBLE_EQ(back.slabImbalance, 1.4);
  std::filesystem::remove(path);
  EXPECT_THROW(loadPerformanceModel("/no/such/model.json"), Error);
}

}  // namespace
}  // namespace sb
