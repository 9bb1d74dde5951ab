// sb::ClusterRenderer end to end over the in-process transport (threads, no mpirun):
// every frame, with a new camera and frame size each time, equals the single-process
// render of that camera bit for bit, in every mode and on every compute device; a failure
// on any rank reaches every rank as an sb::Error; impossible configurations are refused
// on every rank alike.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>

#include "sortboth/cluster_renderer.hpp"
#include "sortboth/error.hpp"
#include "pipeline/owner_overlay.hpp"
#include "support/cluster_shots.hpp"
#include "support/failing_transport.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class ClusterRendererTest : public VulkanTest {
 protected:
  std::vector<Image> references(const Scene& scene) {
    Renderer renderer(device(), scene);
    std::vector<Image> out;
    for (const Shot& s : kShots) {
      const Camera camera = Camera::orbit(scene.bounds, s.view, float(s.width) / float(s.height));
      out.push_back(renderer.render(camera, frameRequest(s.width, s.height)));
    }
    return out;
  }
  void expectExact(const Scene& scene, const ClusterConfig& config, const std::string& name) {
    const std::vector<Image> expected = references(scene);
    const std::vector<ClusterFrame> frames =
        renderShots(scene, config, int(config.layout.forMode(config.mode).nodes()) + 1);
    ASSERT_EQ(frames.size(), kShots.size());
    for (size_t f = 0; f < frames.size(); ++f) {
      EXPECT_IMAGES_EQUAL(expected[f], frames[f].image, name + "_" + std::to_string(f));
      EXPECT_EQ(frames[f].stats.frame, f + 1);
      EXPECT_EQ(frames[f].stats.width, kShots[f].width);
      EXPECT_EQ(frames[f].stats.nodes.size(), config.layout.forMode(config.mode).nodes());
      const uint64_t raw = uint64_t{kShots[f].width} * kShots[f].height * 4;
      if (config.displayCompression == DisplayCompression::None)
        EXPECT_EQ(frames[f].stats.bytesToDisplay, raw);
      else
        EXPECT_LT(frames[f].stats.bytesToDisplay, raw);  // active-pixel runs, compressed
    }
  }
};

TEST_F(ClusterRendererTest, EveryModeMatchesTheSingleRenderAtChangingCamerasAndSizes) {
  const Scene scene = smallMolecule();
  expectExact(scene, {.mode = PipelineMode::SortBoth, .layout = ClusterLayout::parse("2x2")}, "sort_both_2x2");
  expectExact(scene,
              {.mode = PipelineMode::SortBoth,
               .layout = ClusterLayout::parse("1,2"),
               .capability = {2, 1, 3},
               .schedule = "radix-k"},
              "sort_both_uneven");
  expectExact(scene,
              {.mode = PipelineMode::SortFirst,
               .layout = ClusterLayout::parse("1x3"),
               .displayCompression = DisplayCompression::None},
              "sort_first_3");
  expectExact(scene,
              {.mode = PipelineMode::SortLast,
               .layout = ClusterLayout::parse("3x1"),
               .schedule = "binary-swap",
               .sparse = false},
              "sort_last_3_dense");
  expectExact(scene,
              {.mode = PipelineMode::SortLastDepth,
               .layout = ClusterLayout::parse("1x3"),
               .schedule = "direct-send",
               .displayCompression = DisplayCompression::Zstd},
              "sort_last_depth_3");
}

TEST_F(ClusterRendererTest, PipelinedFramesMatchTheSingleRender) {
  const Scene scene = smallMolecule();
  expectExact(scene, {.mode = PipelineMode::SortBoth, .layout = ClusterLayout::parse("2x2"), .pipelineDepth = 2},
              "pipelined_sort_both");
  expectExact(scene, {.mode = PipelineMode::SortFirst, .layout = ClusterLayout::parse("1x3"), .pipelineDepth = 2},
              "pipelined_sort_first");
  expectExact(scene,
              {.mode = PipelineMode::SortLastDepth,
               .layout = ClusterLayout::parse("1x2"),
               .displayCompression = DisplayCompression::None,
               .pipelineDepth = 2},
              "pipelined_sort_last_depth");
}

TEST_F(ClusterRendererTest, PipelineMisuseIsRefusedAndCloseCollectsFramesInFlight) {
  const Scene scene = smallMolecule("molecule", 4000);
  std::vector<std::string> refusals;
  uint32_t stillInFlight = 99;
  runInProcess(3, [&](Transport& world) {
    ClusterRenderer cluster(world, scene, {.layout = ClusterLayout::parse("1x2"), .pipelineDepth = 2});
    if (!cluster.isClient()) return cluster.serve();
    const Camera camera = cameraFor(scene, 64, 48);
    const FrameRequest request{.width = 64, .height = 48};
    const auto refused = [&](auto call) {
      try {
        call();
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        refusals.push_back(e.what());
      }
    };
    refused([&] { cluster.collectFrame(); });  // nothing in flight
    cluster.submitFrame(camera, request);
    refused([&] { cluster.renderFrame(camera, request); });  // one in flight
    cluster.submitFrame(camera, request);
    refused([&] { cluster.submitFrame(camera, request); });  // deeper than the pipeline
    EXPECT_EQ(cluster.collectFrame().stats.frame, 1u);
    cluster.close();  // collects frame 2 first: the render ranks end their loops
    stillInFlight = cluster.framesInFlight();
  });
  ASSERT_EQ(refusals.size(), 3u);
  EXPECT_NE(refusals[0].find("no frame is in flight"), std::string::npos) << refusals[0];
  EXPECT_NE(refusals[1].find("in flight"), std::string::npos) << refusals[1];
  EXPECT_NE(refusals[2].find("pipeline depth"), std::string::npos) << refusals[2];
  EXPECT_EQ(stillInFlight, 0u);
}

TEST_F(ClusterRendererTest, ComputeDevicesGiveTheSameFrames) {
  const Scene scene = smallMolecule();
  for (const ComputeDevice d : {ComputeDevice::Cpu, ComputeDevice::Gpu, ComputeDevice::Auto}) {
    expectExact(scene, {.layout = ClusterLayout::parse("2x2"), .dpbpDevice = d, .compositeDevice = d},
                std::string("devices_") + computeDeviceName(d));
  }
}

TEST_F(ClusterRendererTest, AutoDevicesDecideAfterTheTrialFrames) {
  const Scene scene = smallMolecule("molecule", 8000);
  const ClusterConfig config{.layout = ClusterLayout::parse("1x2")};
  std::vector<ComputeDevice> seen;
  std::string dpbpAfter;
  runInProcess(3, [&](Transport& world) {
    ClusterRenderer cluster(world, scene, config);
    if (!cluster.isClient()) return cluster.serve();
    for (int f = 0; f < 5; ++f) {
      const ClusterFrame frame = cluster.renderFrame(cameraFor(scene, 64, 48), {.width = 64, .height = 48});
      seen.push_back(frame.stats.nodes[0].compositeDevice);
    }
    dpbpAfter = cluster.dpbpDevice();
  });
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[0], ComputeDevice::Auto);  // the trial frames time both
  EXPECT_NE(seen[4], ComputeDevice::Auto);
  EXPECT_NE(dpbpAfter, "auto");
}

TEST_F(ClusterRendererTest, OverlayShowsEveryClusterAndCoversTheFrame) {
  const Scene scene = smallMolecule();
  const std::vector<ClusterFrame> frames = renderShots(scene, {.layout = ClusterLayout::parse("2x2")}, 5, true);
  // The palette as the library paints it: node j's footprint, cluster k's empty pixels.
  const auto colourOf = [](const Image& image, uint32_t x, uint32_t y) {
    const uint8_t* p = image.pixel(x, y);
    return std::array<uint8_t, 4>{p[0], p[1], p[2], p[3]};
  };
  Image covered(1, 1);
  covered.setPixelValue(0, 0, glm::vec4(1));
  std::map<std::array<uint8_t, 4>, std::string> palette;
  for (uint32_t j = 0; j < 4; ++j)
    palette[colourOf(detail::ownerLayer(covered, j), 0, 0)] = "node " + std::to_string(j);
  for (uint32_t k = 0; k < 2; ++k) {
    Image empty(2, 2);
    detail::decorateOwnerTile(empty, k);
    palette[colourOf(empty, 1, 1)] = "cluster " + std::to_string(k);
  }
  ASSERT_EQ(palette.size(), 6u) << "the six owner colours are not distinct";
  std::set<std::string> seen;
  for (const ClusterFrame& f : frames) {
    ASSERT_TRUE(f.overlay);
    ASSERT_EQ(f.overlay->width(), f.image.width());
    ASSERT_EQ(f.overlay->height(), f.image.height());
    for (uint32_t y = 0; y < f.overlay->height(); ++y)
      for (uint32_t x = 0; x < f.overlay->width(); ++x) {
        const auto c = colourOf(*f.overlay, x, y);
        ASSERT_EQ(c[3], 255) << "overlay pixel " << x << "," << y;
        if (c == std::array<uint8_t, 4>{255, 255, 255, 255}) continue;  // a tile's border
        const auto owner = palette.find(c);
        ASSERT_NE(owner, palette.end()) << "overlay pixel " << x << "," << y << " is in no owner's colour";
        const bool drawn = f.image.pixel(x, y)[3] > 0;
        ASSERT_EQ(drawn, owner->second.starts_with("node")) << "pixel " << x << "," << y << " shows " << owner->second;
        seen.insert(owner->second);
      }
  }
  for (const auto& [colour, owner] : palette)
    EXPECT_TRUE(seen.contains(owner)) << owner << " never shows in the overlay";
}

// Runs 4 frames of a 2x2 cluster on 5 ranks where rank `faulty` misbehaves on its 4th
// send (fails, or stalls stallSeconds); returns each rank's sb::Error message. Every rank
// must get one within 30 s.
std::vector<std::string> errorsOfEveryRank(const Scene& scene, int faulty, double stallSeconds,
                                           double rankTimeoutSeconds) {
  std::mutex m;
  std::vector<std::string> errors(5);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(runInProcess(5,
                            [&](Transport& world) {
                              auto sendsLeft = std::make_shared<std::atomic<int>>(world.rank() == faulty ? 4 : 1 << 30);
                              FailingTransport transport(world, sendsLeft, {}, stallSeconds);
                              try {
                                ClusterRenderer cluster(
                                    transport, scene,
                                    {.layout = ClusterLayout::parse("2x2"), .rankTimeoutSeconds = rankTimeoutSeconds});
                                if (!cluster.isClient()) return cluster.serve();
                                for (int f = 0; f < 4; ++f)
                                  cluster.renderFrame(cameraFor(scene, 64, 48), {.width = 64, .height = 48});
                              } catch (const Error& e) {
                                std::lock_guard lock(m);
                                errors[size_t(world.rank())] = e.what();
                                throw;
                              }
                            }),
               Error);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  for (int r = 0; r < 5; ++r)
    EXPECT_NE(errors[size_t(r)], "") << "rank " << r << " got no sb::Error (faulty rank " << faulty << ")";
  return errors;
}

TEST_F(ClusterRendererTest, AFailureOnAnyRankReachesEveryRank) {
  const Scene scene = smallMolecule("molecule", 8000);
  for (const int failingRank : {0, 1, 3}) {
    const std::vector<std::string> errors = errorsOfEveryRank(scene, failingRank, 0, 60);
    for (int r = 0; r < 5; ++r) {
      if (r != failingRank) {
        EXPECT_NE(errors[size_t(r)].find("injected failure"), std::string::npos) << errors[size_t(r)];
      }
    }
  }
}

TEST_F(ClusterRendererTest, ARankThatStopsAnsweringTimesOutOnEveryRank) {
  // Rank 2 stalls 4 s on its 4th send, in the middle of frame 2; the others wait 1 s.
  std::string all;
  for (const std::string& e : errorsOfEveryRank(smallMolecule("molecule", 8000), 2, 4.0, 1.0)) all += e + "\n";
  EXPECT_NE(all.find("did not answer"), std::string::npos) << all;
}

TEST_F(ClusterRendererTest, ImpossibleConfigurationsAreRefusedOnEveryRank) {
  const Scene scene = smallMolecule("molecule", 4000);
  const auto refusedEverywhere = [&](int ranks, const ClusterConfig& config, const std::string& words) {
    std::atomic<int> refused{0};
    runInProcess(ranks, [&](Transport& world) {
      try {
        ClusterRenderer cluster(world, scene, config);
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        ++refused;
      }
    });
    EXPECT_EQ(refused, ranks) << words;
  };
  refusedEverywhere(4, {.layout = ClusterLayout::parse("2x2")}, "needs 5 ranks");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .capability = {1}}, "capabilities");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .capability = {1, -1}}, "positive");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .schedule = "ring", .balanceRows = true},
                    "cannot balance");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .sparse = false, .balanceRows = true}, "sparse");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .schedule = "nope"}, "unknown schedule");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .rankTimeoutSeconds = -1}, "timeout");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .pipelineDepth = 3}, "pipeline depth");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .renderFeedback = false, .responseFeedback = true},
                    "part of render");
  refusedEverywhere(3, {.layout = ClusterLayout::parse("1x2"), .responseFeedback = true, .pipelineDepth = 2},
                    "depth 1");
  refusedEverywhere(3, {.layout = ClusterLayout{.sizes = {2, 0}}}, "no nodes");
  refusedEverywhere(3, {.layout = ClusterLayout{.sizes = {4294967295u, 2}}}, "ranks");
}

TEST_F(ClusterRendererTest, BadFrameRequestsAreRefusedAndTheClusterGoesOn) {
  const Scene scene = smallMolecule("molecule", 4000);
  std::vector<std::string> refusals;
  Image last;
  runInProcess(3, [&](Transport& world) {
    ClusterRenderer cluster(world, scene, {.layout = ClusterLayout::parse("1x2")});
    if (!cluster.isClient()) return cluster.serve();
    Camera nan = cameraFor(scene, 64, 48);
    nan.view[0][0] = std::numeric_limits<float>::quiet_NaN();
    for (const auto& [camera, request] : std::vector<std::pair<Camera, FrameRequest>>{
             {cameraFor(scene, 64, 48), {.width = 0, .height = 48}},
             {cameraFor(scene, 64, 48), {.width = 64, .height = kMaxFrameSide + 1}},
             {nan, {.width = 64, .height = 48}}}) {
      try {
        cluster.renderFrame(camera, request);
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
        refusals.push_back(e.what());
      }
    }
    last = cluster.renderFrame(cameraFor(scene, 64, 48), {.width = 64, .height = 48}).image;
  });
  EXPECT_EQ(refusals.size(), 3u);
  Renderer renderer(device(), scene);
  EXPECT_IMAGES_EQUAL(renderer.render(cameraFor(scene, 64, 48), frameRequest(64, 48)), last, "after_refusals");
}

}  // namespace
}  // namespace sb::test
