// Response feedback over the in-process transport: a render rank whose link to rank 0 is
// late gets less of the frame within a few frames, every frame still equals the single
// render, and without response feedback its share stays.
#include <gtest/gtest.h>

#include <numeric>

#include "sortboth/cluster_renderer.hpp"
#include "support/cluster_shots.hpp"
#include "support/image_expectations.hpp"
#include "support/late_transport.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

constexpr int kLateRank = 2;  // cluster 1 of 4x1 sort-first
constexpr uint32_t kFrames = 8, kWidth = 160, kHeight = 120;

class ResponseFeedbackTest : public VulkanTest {
 protected:
  // Each frame's share of the drawn triangles that the late rank drew.
  std::vector<double> lateShares(const Scene& scene, const Camera& camera, bool responseFeedback,
                                 const Image& expected) {
    const ClusterConfig config{
        .mode = PipelineMode::SortFirst, .layout = ClusterLayout::parse("4x1"), .responseFeedback = responseFeedback};
    std::vector<ClusterFrame> frames;
    runWithValidatedDevices(5, [&](Transport& world, VulkanDevice& device) {
      LateTransport late(world, world.rank() == kLateRank ? 40.0 : 0.0);
      ClusterRenderer cluster(late, scene, config, &device);
      if (!cluster.isClient()) return cluster.serve();
      for (uint32_t f = 0; f < kFrames; ++f)
        frames.push_back(cluster.renderFrame(camera, {.width = kWidth, .height = kHeight}));
      cluster.close();
    });
    std::vector<double> shares;
    for (const ClusterFrame& frame : frames) {
      EXPECT_IMAGES_EQUAL(expected, frame.image, responseFeedback ? "response_feedback" : "render_feedback");
      EXPECT_EQ(frame.stats.clusterResponseMs.size(), 4u);
      uint64_t all = 0;
      for (const NodeFrameStats& n : frame.stats.nodes) all += n.trianglesDrawn;
      shares.push_back(double(frame.stats.nodes[kLateRank - 1].trianglesDrawn) / double(std::max<uint64_t>(all, 1)));
    }
    return shares;
  }
};

TEST_F(ResponseFeedbackTest, ALateRankGetsLessOfTheFrameAndImagesStayExact) {
  const Scene scene = smallMolecule("molecule", 20000);
  const Camera camera = Camera::orbit(scene.bounds, {35, 15, 0.9f}, float(kWidth) / float(kHeight));
  Renderer renderer(device(), scene);
  const Image expected = renderer.render(camera, frameRequest(kWidth, kHeight));

  const std::vector<double> withResponses = lateShares(scene, camera, true, expected);
  const std::vector<double> renderOnly = lateShares(scene, camera, false, expected);
  ASSERT_EQ(withResponses.size(), kFrames);
  // Its 40 ms dwarf the frame's render work: after a few frames it keeps about its least share.
  for (uint32_t f = 4; f < kFrames; ++f) EXPECT_LT(withResponses[f], 0.08) << "frame " << f;
  for (uint32_t f = 4; f < kFrames; ++f) EXPECT_GT(renderOnly[f], 0.12) << "frame " << f;
}

}  // namespace
}  // namespace sb::test
