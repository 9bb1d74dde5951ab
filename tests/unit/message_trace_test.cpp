// Recording a run's messages and replaying it on the network model: every receive finds
// its send without ids in the payload (groups, tags and posting order), bytes land in the
// right link class, and a trace that does not add up is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"
#include "sortboth/message_trace.hpp"
#include "transport/rank_trace.hpp"

namespace sb {
namespace {

std::vector<uint8_t> bytes(size_t n) { return std::vector<uint8_t>(n, 7); }

// Three ranks, layout 1x2: rank 0 hands out work, ranks 1 and 2 (one cluster) swap a
// piece through their subgroup and answer; then frame 2 starts.
std::vector<RankTrace> recordedRun() {
  std::vector<RankTrace> traces(3);
  runInProcess(3, [&](Transport& world) {
    RecordingTransport r(world);
    r.setFrameId(1);
    const std::unique_ptr<Transport> pair = r.subgroup({1, 2});
    if (r.rank() == 0) {
      r.send(1, 5, bytes(1000));
      r.send(2, 5, bytes(2000));
      EXPECT_EQ(r.recvMessage(1, 6).size(), 300u);
      std::vector<uint8_t> ten(10);
      r.recv(2, 6, ten);
    } else if (r.rank() == 1) {
      std::vector<uint8_t> in(1000);
      r.recv(0, 5, in);
      pair->send(1, 7, bytes(500));
      pair->note(kStripsFinished);
      r.send(0, 6, bytes(300));
    } else {
      std::vector<uint8_t> in(2000), piece(500);
      const std::unique_ptr<PendingReceive> pending = r.irecv(0, 5, in);
      pending->wait();
      pair->recv(0, 7, piece);
      pair->note(kStripsFinished);
      r.send(0, 6, bytes(10));
    }
    r.setFrameId(2);
    if (r.rank() == 0) {
      r.send(1, 8, bytes(1));
      r.send(2, 8, bytes(1));
      r.setFrameId(1);  // a pipelined client collects the older frame after starting the newer
    } else {
      std::vector<uint8_t> one(1);
      r.recv(0, 8, one);
    }
    traces[size_t(r.rank())] = r.trace();
  });
  return traces;
}

TEST(MessageTrace, AReplayMatchesEveryMessageAndCountsItsLink) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "sortboth-message-trace";
  std::filesystem::create_directories(folder);
  std::vector<RankTrace> traces;
  for (const RankTrace& t : recordedRun()) {  // through files, as sortboth-bench replay reads them
    const auto path = folder / ("t." + std::to_string(t.rank) + ".jsonl");
    writeRankTrace(t, path);
    traces.push_back(readRankTrace(path));
    EXPECT_EQ(traces.back().ops.size(), t.ops.size());
  }
  std::filesystem::remove_all(folder);
  // 8 Mbit/s (one byte per microsecond) and 1 ms latency on every link.
  const NetworkModel slow{"test", LinkModel{8e6, 1.0}, LinkModel{8e6, 1.0}};
  const TraceReplay replay = replayTraces(traces, slow, ClusterLayout::parse("1x2"));
  EXPECT_EQ(replay.bytes[int(LinkClass::InsideCluster)], 500u);
  EXPECT_EQ(replay.bytes[int(LinkClass::BetweenClusters)], 1000u + 2000u + 300u + 10u + 2u);
  ASSERT_EQ(replay.frames.size(), 1u);  // frame 2 is the last: its end is the shutdown
  const TraceReplay::Frame& f = replay.frames[0];
  EXPECT_EQ(f.frame, 1u);
  // Rank 0's 3,000 bytes leave one after the other, the answers come back: at least
  // 3 ms of sending and two latencies.
  EXPECT_GT(f.modelledMs, 5.0);
  EXPECT_GT(f.modelledServerMs, 1.5);  // the 500-byte piece and its latency, at least
  EXPECT_LT(f.modelledServerMs, f.modelledMs);
  EXPECT_GT(f.measuredMs, 0.0);
}

TEST(MessageTrace, TracesThatDoNotAddUpAreRefused) {
  std::vector<RankTrace> traces = recordedRun();
  const NetworkModel net = NetworkModel::preset("2004");
  EXPECT_THROW(replayTraces(traces, net, ClusterLayout::parse("1x3")), Error);  // 3 traces, 4 ranks
  std::vector<RankTrace> swapped = traces;
  std::swap(swapped[1], swapped[2]);
  EXPECT_THROW(replayTraces(swapped, net, ClusterLayout::parse("1x2")), Error);
  auto& ops = traces[0].ops;
  ops.erase(std::find_if(ops.begin(), ops.end(), [](const TraceOp& op) { return op.kind == TraceOp::Kind::Send; }));
  try {
    replayTraces(traces, net, ClusterLayout::parse("1x2"));
    ADD_FAILURE() << "a receive without its send was replayed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("which nobody sent"), std::string::npos) << e.what();
  }
  const auto bad = std::filesystem::temp_directory_path() / "sortboth-bad-trace.jsonl";
  for (const char* step :
       {R"({"op":"compute","wall_ms":1,"cpu_ms":-1})", R"({"op":"send","wall_ms":1,"peer":1,"bytes":-1,"key":"k"})",
        R"({"op":"send","wall_ms":1,"peer":1e20,"bytes":1,"key":"k"})", R"({"op":"jump","wall_ms":1})", "not json"}) {
    std::ofstream(bad) << "{\"rank\":0}\n" << step << "\n";
    EXPECT_THROW(readRankTrace(bad), LoadError) << step;
  }
  std::ofstream(bad) << "{\"rank\":4294967296}\n";
  EXPECT_THROW(readRankTrace(bad), LoadError);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace sb
