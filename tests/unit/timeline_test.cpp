// The virtual cluster's network model and timeline: known transfers give known times,
// hand-built schedules give their hand-computed critical paths.
#include <gtest/gtest.h>

#include "pipeline/assignments.hpp"
#include "sortboth/error.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "virtual_cluster/timeline.hpp"

namespace sb {
namespace {

// One link class everywhere: 8 Mbit/s = 1 byte per microsecond, 1 ms latency.
NetworkModel slowNetwork() { return {"test", LinkModel{8e6, 1.0}, LinkModel{8e6, 1.0}}; }
LinkClass allIntra(int, int) { return LinkClass::InsideCluster; }

TEST(NetworkModel, PresetsHaveTheIssuesValues) {
  const NetworkModel old = NetworkModel::preset("2004");
  EXPECT_DOUBLE_EQ(old.intra.bitsPerSecond, 1e9);
  EXPECT_DOUBLE_EQ(old.intra.latencyMs, 0.05);
  EXPECT_DOUBLE_EQ(old.inter.bitsPerSecond, 100e6);
  EXPECT_DOUBLE_EQ(old.inter.latencyMs, 1.0);
  const NetworkModel now = NetworkModel::preset("modern");
  EXPECT_DOUBLE_EQ(now.intra.bitsPerSecond, 25e9);
  EXPECT_DOUBLE_EQ(now.inter.latencyMs, 0.5);
  // 1 MB over 100 Mbit/s: 80 ms plus 1 ms latency.
  EXPECT_NEAR(old.inter.transferMs(1'000'000), 81.0, 1e-9);
  EXPECT_THROW(NetworkModel::preset("1999"), Error);
}

TEST(Timeline, LargeMessagesPayARendezvousWhenTheLinkHasOne) {
  NetworkModel network = slowNetwork();
  for (const uint64_t rendezvous : {uint64_t{0}, uint64_t{65536}}) {
    network.intra.rendezvousBytes = network.inter.rendezvousBytes = rendezvous;
    Timeline t(2);
    const uint64_t small = t.send(0, 1, 1000), large = t.send(0, 1, 100'000);
    t.receive(1, small);
    t.receive(1, large);
    t.mark(1, "done");
    // 101,000 bytes at one per microsecond; the last one's latency: 1 ms, or 3 with a rendezvous.
    EXPECT_NEAR(t.run(network, allIntra).marks[1].at("done"), 101.0 + (rendezvous ? 3.0 : 1.0), 1e-9) << rendezvous;
  }
  const LinkModel link{.latencyMs = 2, .rendezvousBytes = 10};
  EXPECT_DOUBLE_EQ(link.latencyOf(10), 2.0);
  EXPECT_DOUBLE_EQ(link.latencyOf(11), 6.0);
}

TEST(Timeline, OneTransferTakesLatencyPlusBytesOverBandwidth) {
  Timeline t(2);
  t.compute(0, 2.0, "work");
  t.receive(1, t.send(0, 1, 3000));  // 3 ms on the wire
  t.compute(1, 0.5, "work");
  const auto r = t.run(slowNetwork(), allIntra);
  EXPECT_NEAR(r.finishMs[0], 2.0, 1e-9);  // sending does not block the sender
  EXPECT_NEAR(r.finishMs[1], 2.0 + 3.0 + 1.0 + 0.5, 1e-9);
  EXPECT_NEAR(r.endMs(), 6.5, 1e-9);
  EXPECT_EQ(r.bytes[0], 3000u);
  EXPECT_EQ(r.bytes[1], 0u);
}

TEST(Timeline, ANodeSendingToSeveralPeersSharesItsLink) {
  Timeline t(4);
  for (int to = 1; to <= 3; ++to) t.receive(to, t.send(0, to, 1000));  // 1 ms each, one after the other
  const auto r = t.run(slowNetwork(), allIntra);
  EXPECT_NEAR(r.finishMs[1], 1.0 + 1.0, 1e-9);
  EXPECT_NEAR(r.finishMs[2], 2.0 + 1.0, 1e-9);
  EXPECT_NEAR(r.finishMs[3], 3.0 + 1.0, 1e-9);
}

TEST(Timeline, AReceiverGettingFromSeveralPeersSharesItsLink) {
  Timeline t(3);
  t.receive(0, t.send(1, 0, 2000));
  t.receive(0, t.send(2, 0, 2000));
  const auto r = t.run(slowNetwork(), allIntra);
  EXPECT_NEAR(r.finishMs[0], 4.0 + 1.0, 1e-9);  // 2 + 2 ms serialised on node 0's link
}

TEST(Timeline, HandBuiltPipelineHasTheHandComputedCriticalPath) {
  // client 0 -> head 1 -> node 2; both render, node 2 returns a layer to the head, which
  // sends the tile to the client. Link classes: 0<->x between clusters, 1<->2 inside.
  NetworkModel net{"test", LinkModel{8e6, 0.1}, LinkModel{8e5, 2.0}};  // inside 1 B/us, between 0.1 B/us
  auto link = [](int a, int b) { return a == 0 || b == 0 ? LinkClass::BetweenClusters : LinkClass::InsideCluster; };
  Timeline t(3);
  t.compute(0, 1.0, "partition");
  t.receive(1, t.send(0, 1, 100));  // 1 ms serial + 2 ms latency: head has it at 4
  t.mark(1, "tile");
  t.compute(1, 0.5, "split");        // 4.5
  t.receive(2, t.send(1, 2, 400));   // 0.4 + 0.1: node 2 has it at 5.0
  t.compute(1, 10.0, "render");      // head renders until 14.5
  t.compute(2, 6.0, "render");       // node 2 renders until 11.0
  t.receive(1, t.send(2, 1, 2000));  // 2 ms + 0.1: arrives 13.1, head busy until 14.5
  t.compute(1, 1.0, "composite");    // 15.5
  t.mark(1, "done");
  t.receive(0, t.send(1, 0, 300));  // 3 ms + 2 ms: 20.5
  const auto r = t.run(net, link);
  EXPECT_NEAR(r.marks[1].at("tile"), 4.0, 1e-9);
  EXPECT_NEAR(r.marks[1].at("done"), 15.5, 1e-9);
  EXPECT_NEAR(r.finishMs[2], 11.0, 1e-9);
  EXPECT_NEAR(r.endMs(), 20.5, 1e-9);
  EXPECT_NEAR(r.computeMs[1].at("render"), 10.0, 1e-9);
  EXPECT_EQ(r.bytes[0], 2400u);
  EXPECT_EQ(r.bytes[1], 400u);
}

// The client submits (1 ms, then 1000 bytes to the node), the node renders 10 ms and
// sends 2000 bytes back, the client displays (1 ms).
Timeline oneFrame() {
  Timeline t(2);
  t.compute(0, 1.0, "partition");
  t.receive(1, t.send(0, 1, 1000));
  t.mark(0, "submitted");
  t.compute(1, 10.0, "render");
  t.receive(0, t.send(1, 0, 2000));
  t.compute(0, 1.0, "display");
  return t;
}

TEST(Timeline, PipelinedCopiesOverlapFramesUpToTheDepth) {
  const auto marks = [](uint32_t depth) {
    return oneFrame().pipelined(6, depth, "submitted").run(slowNetwork(), allIntra).marks[0];
  };
  const auto depth1 = marks(1);
  // One at a time: 1 + (1 + 1) + 10 + (2 + 1) + 1 = 17 ms per frame, each its own latency.
  EXPECT_NEAR(depth1.at("done#5") - depth1.at("done#4"), 17.0, 1e-9);
  EXPECT_NEAR(depth1.at("done#5") - depth1.at("submit#5"), 17.0, 1e-9);
  // Two in flight: the node's 10 ms render sets the pace; a frame waits one period in the
  // queue, so its latency is two periods.
  const auto depth2 = marks(2);
  EXPECT_NEAR(depth2.at("done#5") - depth2.at("done#4"), 10.0, 1e-9);
  EXPECT_NEAR(depth2.at("done#5") - depth2.at("submit#5"), 20.0, 1e-9);
  EXPECT_THROW(oneFrame().pipelined(6, 2, "no such mark"), Error);
}

TEST(Timeline, AReceiveThatIsNeverSentIsAnError) {
  Timeline t(2);
  t.receive(1, 12345);
  EXPECT_THROW(t.run(slowNetwork(), allIntra), Error);
  EXPECT_THROW(Timeline(0), Error);
  EXPECT_THROW(t.send(0, 0, 1), Error);
}

TEST(ClusterLayout, ParsesAndMapsNodes) {
  const ClusterLayout l = ClusterLayout::parse("2,3,1");
  EXPECT_EQ(l.nodes(), 6u);
  EXPECT_EQ(l.firstNode(2), 5u);
  EXPECT_EQ(l.clusterOf(4), 1u);
  EXPECT_EQ(l.text(), "2,3,1");
  EXPECT_EQ(ClusterLayout::parse("4x8").text(), "4x8");
  EXPECT_EQ(ClusterLayout::parse("4x8").forMode(PipelineMode::SortLast).text(), "1x32");
  EXPECT_EQ(ClusterLayout::parse("4x8").forMode(PipelineMode::SortFirst).text(), "32x1");
  for (const char* bad : {"", "x", "0x4", "4x", "2,,3", "-1x2", "3x2x1", "1,a", "5000x1"}) {
    EXPECT_THROW(ClusterLayout::parse(bad), Error) << bad;
  }
}

TEST(PipelineAssignments, RoundTripBitForBit) {
  const SlabAssignment a{Rect{1, 2, 3, 4}, DepthSlab{0.25f, 0.75f}, {5, 6, 7}};
  const SlabAssignment b = SlabAssignment::decode(a.encode());
  EXPECT_EQ(b.tile.width, 3u);
  EXPECT_EQ(b.slab.front, 0.25f);
  EXPECT_EQ(b.groups, a.groups);
  const TileAssignment t = TileAssignment::decode(TileAssignment{Rect{9, 8, 7, 6}, {1}}.encode());
  EXPECT_EQ(t.tile.x, 9u);
  EXPECT_EQ(t.groups.size(), 1u);
  EXPECT_THROW(SlabAssignment::decode(std::vector<uint8_t>(7)), Error);
  EXPECT_THROW(TileAssignment::decode(std::vector<uint8_t>(12)), Error);
}

}  // namespace
}  // namespace sb
