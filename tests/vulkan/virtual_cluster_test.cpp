// The virtual cluster runs the real pipeline: its frames equal the single-node render
// bit for bit in every mode, and its accounting follows the layout.
#include <gtest/gtest.h>

#include "sortboth/error.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class VirtualClusterTest : public VulkanTest {};

struct Case {
  PipelineMode mode;
  const char* layout;
  std::vector<float> capability;
  const char* schedule;
};

TEST_F(VirtualClusterTest, FramesEqualTheSingleNodeRenderInEveryMode) {
  const Scene scene = smallMolecule("molecule", 40000);
  const uint32_t w = 157, h = 113;
  const Camera camera = cameraFor(scene, w, h);
  for (const Case& c : {Case{PipelineMode::SortBoth, "2,3", {1, 2, 1, 1, 3}, "ilca"},
                        Case{PipelineMode::SortBoth, "3x2", {}, "radix-k"},
                        Case{PipelineMode::SortFirst, "1x5", {1, 2, 3, 1, 1}, "ilca"},
                        Case{PipelineMode::SortLast, "1x4", {}, "binary-swap"},
                        Case{PipelineMode::SortLastDepth, "1x3", {}, "direct-send"}}) {
    VirtualClusterConfig config{.mode = c.mode,
                                .layout = ClusterLayout::parse(c.layout),
                                .capability = c.capability,
                                .schedule = c.schedule,
                                .width = w,
                                .height = h};
    VirtualCluster cluster(device(), scene, config);
    Image reference;
    cluster.singleNodeMs(camera, &reference);
    const VirtualFrame frame = cluster.renderFrame(camera);
    const std::string name = std::string(pipelineModeName(c.mode)) + "_" + c.layout;
    EXPECT_IMAGES_EQUAL(reference, frame.image, "virtual_" + name);
    EXPECT_GT(frame.serverMs, 0) << name;
    EXPECT_GE(frame.frameMs, frame.serverMs) << name;
    EXPECT_LT(frame.bytesToDisplay, uint64_t{w} * h * 4) << name;  // every tile once, LZ4 runs (the default)
    // Back to back: one frame at a time takes this frame's time; two in flight are no slower.
    EXPECT_NEAR(frame.depth1.latencyMs, frame.frameMs, 0.01 * frame.frameMs) << name;
    EXPECT_NEAR(frame.depth1.periodMs, frame.frameMs, 0.01 * frame.frameMs) << name;
    EXPECT_LE(frame.depth2.periodMs, frame.depth1.periodMs * 1.0001) << name;
    EXPECT_GE(frame.depth2.latencyMs, frame.depth2.periodMs * 0.9999) << name;
  }
}

TEST_F(VirtualClusterTest, CompressedDisplayTilesGiveTheSameFrameAndFewerBytes) {
  const Scene scene = smallMolecule("molecule", 40000);
  const uint32_t w = 157, h = 113;
  const Camera camera = cameraFor(scene, w, h);
  Image reference;
  uint64_t rawBytes = 0;
  for (const DisplayCompression codec : {DisplayCompression::None, DisplayCompression::Lz4, DisplayCompression::Zstd}) {
    VirtualClusterConfig config{.layout = ClusterLayout::parse("2x2"), .width = w, .height = h};
    config.displayCompression = codec;
    VirtualCluster cluster(device(), scene, config);
    if (codec == DisplayCompression::None) cluster.singleNodeMs(camera, &reference);
    const VirtualFrame frame = cluster.renderFrame(camera);
    EXPECT_IMAGES_EQUAL(reference, frame.image, std::string("virtual_display_") + displayCompressionName(codec));
    if (codec == DisplayCompression::None)
      rawBytes = frame.bytesToDisplay;
    else
      EXPECT_LT(frame.bytesToDisplay * 2, rawBytes)
          << displayCompressionName(codec);  // the molecule leaves much of the frame empty
  }
  EXPECT_EQ(rawBytes, uint64_t{w} * h * 4);
}

TEST_F(VirtualClusterTest, FramesStayExactWhileRenderFeedbackMovesTheSplits) {
  // The cost map and slab shares learnt from measured times move tiles and slab
  // boundaries from frame to frame; every frame must still equal the single render.
  const Scene scene = smallMolecule("molecule", 40000);
  const uint32_t w = 157, h = 113;
  for (const Case& c :
       {Case{PipelineMode::SortBoth, "2,3", {1, 2, 1, 1, 3}, "ilca"}, Case{PipelineMode::SortFirst, "1x4", {}, "ilca"},
        Case{PipelineMode::SortBothDepth, "2x2", {}, "direct-send"}}) {
    VirtualClusterConfig config{.mode = c.mode,
                                .layout = ClusterLayout::parse(c.layout),
                                .capability = c.capability,
                                .schedule = c.schedule,
                                .width = w,
                                .height = h,
                                .renderFeedback = true};
    VirtualCluster cluster(device(), scene, config);
    for (int f = 0; f < 3; ++f) {
      const Camera camera = Camera::orbit(scene.bounds, {30.0f + 2.0f * float(f), 20.0f, 1.0f}, float(w) / float(h));
      Image reference;
      cluster.singleNodeMs(camera, &reference);
      const VirtualFrame frame = cluster.renderFrame(camera);
      const std::string name =
          std::string(pipelineModeName(c.mode)) + "_" + c.layout + "_feedback_" + std::to_string(f);
      EXPECT_IMAGES_EQUAL(reference, frame.image, "virtual_" + name);
    }
  }
}

TEST_F(VirtualClusterTest, BytesFollowTheLayout) {
  const Scene scene = smallMolecule("molecule", 30000);
  const uint32_t w = 128, h = 96;
  const Camera camera = cameraFor(scene, w, h);
  auto run = [&](PipelineMode mode, const char* layout) {
    VirtualCluster cluster(device(), scene,
                           {.mode = mode,
                            .layout = ClusterLayout::parse(layout),
                            .schedule = "direct-send",
                            .sparse = false,
                            .width = w,
                            .height = h,
                            .displayCompression = DisplayCompression::None});
    return cluster.renderFrame(camera);
  };
  const uint64_t frameBytes = uint64_t{w} * h * 4;
  // Sort-last, direct send: every node sends all but its own strip of a full-frame layer,
  // then its strip to the head: each of 4 nodes' whole layer leaves it, except the head's strip.
  const VirtualFrame last = run(PipelineMode::SortLast, "1x4");
  EXPECT_EQ(last.pixelBytes(), 4 * frameBytes);
  const VirtualFrame depth = run(PipelineMode::SortLastDepth, "1x4");
  EXPECT_EQ(depth.bytesInsideClusters, 2 * last.bytesInsideClusters);  // colour + 32-bit depth
  const VirtualFrame first = run(PipelineMode::SortFirst, "1x4");
  EXPECT_EQ(first.bytesInsideClusters, 0u);
  EXPECT_EQ(first.pixelBytes(), frameBytes);
  const VirtualFrame both = run(PipelineMode::SortBoth, "2x2");
  EXPECT_EQ(both.pixelBytes(), 2 * frameBytes);  // two layers of each tile
}

TEST_F(VirtualClusterTest, ImpossibleConfigurationsAreRefused) {
  const Scene scene = smallMolecule("molecule", 10000);
  auto make = [&](VirtualClusterConfig config) { VirtualCluster cluster(device(), scene, std::move(config)); };
  const ClusterLayout twoByTwo = ClusterLayout::parse("2x2");
  VirtualClusterConfig tooFewCapabilities{.layout = twoByTwo, .capability = {1, 1}};
  VirtualClusterConfig zeroCapability{.layout = twoByTwo, .capability = {1, 1, 0, 1}};
  VirtualClusterConfig tooManyNodes{.layout = ClusterLayout::parse("16x17")};
  VirtualClusterConfig unknownSchedule{.layout = twoByTwo, .schedule = "nope"};
  EXPECT_THROW(make(tooFewCapabilities), Error);
  EXPECT_THROW(make(zeroCapability), Error);
  EXPECT_THROW(make(tooManyNodes), Error);
  EXPECT_THROW(make(unknownSchedule), Error);
  EXPECT_THROW(make({.layout = twoByTwo, .sparse = false, .balanceRows = true}), Error)
      << "balanced strips without sparse pieces do nothing";
}

}  // namespace
}  // namespace sb::test
