// A recorded run replayed on the network model: every rank's measured CPU work and
// messages become one Timeline, run on the links of a layout, and its frame and server
// times are set beside the run's own wall clock.
#include <algorithm>
#include <charconv>
#include <optional>
#include <map>

#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"
#include "sortboth/message_trace.hpp"
#include "transport/rank_trace.hpp"
#include "virtual_cluster/timeline.hpp"

namespace sb {
namespace {

// The first wall time of each label on one rank.
std::map<std::string, double> wallMarks(const RankTrace& trace) {
  std::map<std::string, double> marks;
  for (const TraceOp& op : trace.ops)
    if (op.kind == TraceOp::Kind::Mark) marks.emplace(op.label, op.wallMs);
  return marks;
}

// From the first node told of frame f to the last strip finished, over render ranks.
double serverSpan(const std::vector<std::map<std::string, double>>& marks, uint32_t f) {
  double start = 1e300, end = -1e300;
  for (size_t r = 1; r < marks.size(); ++r) {
    if (const auto s = marks[r].find("from-client#" + std::to_string(f)); s != marks[r].end())
      start = std::min(start, s->second);
    if (const auto e = marks[r].find(std::string(kStripsFinished) + "#" + std::to_string(f)); e != marks[r].end())
      end = std::max(end, e->second);
  }
  return end >= start ? end - start : 0.0;
}

// The frame number of a "frame#F" label, if it is one.
std::optional<uint32_t> frameOf(const std::string& label) {
  if (!label.starts_with("frame#")) return std::nullopt;
  uint32_t f = 0;
  const char* end = label.data() + label.size();
  const auto [stop, error] = std::from_chars(label.data() + 6, end, f);
  if (error != std::errc() || stop != end || f == 0) return std::nullopt;
  return f;
}

double at(const std::map<std::string, double>& marks, const std::string& label, int rank) {
  const auto m = marks.find(label);
  if (m == marks.end())
    throw Error(ErrorCode::InvalidArgument, "trace replay: rank " + std::to_string(rank) + " never reached " + label);
  return m->second;
}

}  // namespace

TraceReplay replayTraces(const std::vector<RankTrace>& traces, const NetworkModel& network,
                         const ClusterLayout& layout) {
  const int ranks = int(traces.size());
  if (ranks != int(layout.nodes()) + 1)
    throw Error(ErrorCode::InvalidArgument, "trace replay: " + std::to_string(ranks) + " traces for a layout of " +
                                                std::to_string(layout.nodes()) +
                                                " nodes (one per rank, rank 0 included)");
  std::map<std::string, uint64_t> ids;
  for (int r = 0; r < ranks; ++r) {
    if (traces[size_t(r)].rank != r)
      throw Error(ErrorCode::InvalidArgument, "trace replay: trace " + std::to_string(r) + " is rank " +
                                                  std::to_string(traces[size_t(r)].rank) + "'s");
    for (const TraceOp& op : traces[size_t(r)].ops)
      if (op.kind == TraceOp::Kind::Send && !ids.emplace(op.key, ids.size() + 1).second)
        throw Error(ErrorCode::InvalidArgument, "trace replay: two sends are " + op.key);
  }
  Timeline timeline(ranks);
  TraceReplay out;
  out.cpuMs.assign(size_t(ranks), 0.0);
  for (int r = 0; r < ranks; ++r) {
    for (const TraceOp& op : traces[size_t(r)].ops) {
      switch (op.kind) {
        case TraceOp::Kind::Compute:
          timeline.compute(r, op.cpuMs, "work");
          out.cpuMs[size_t(r)] += op.cpuMs;
          break;
        case TraceOp::Kind::Send:
          if (op.peer < 0 || op.peer >= ranks)
            throw Error(ErrorCode::InvalidArgument, "trace replay: a send to rank " + std::to_string(op.peer));
          timeline.send(r, op.peer, op.bytes, ids.at(op.key));
          break;
        case TraceOp::Kind::Receive: {
          const auto id = ids.find(op.key);
          if (id == ids.end())
            throw Error(ErrorCode::InvalidArgument,
                        "trace replay: rank " + std::to_string(r) + " received " + op.key + ", which nobody sent");
          timeline.receive(r, id->second);
          break;
        }
        case TraceOp::Kind::Mark:
          timeline.mark(r, op.label);
          break;
      }
    }
  }
  const Timeline::Result run = timeline.run(network, [&](int a, int b) { return linkClassBetween(layout, a, b); });
  out.bytes[0] = run.bytes[0];
  out.bytes[1] = run.bytes[1];
  std::vector<std::map<std::string, double>> wall(static_cast<size_t>(ranks));
  for (int r = 0; r < ranks; ++r) wall[size_t(r)] = wallMarks(traces[size_t(r)]);
  // Rank 0's frames in the order it started them; a frame ends where the next starts.
  std::vector<uint32_t> frames;
  for (const TraceOp& op : traces[0].ops)
    if (const auto f = op.kind == TraceOp::Kind::Mark ? frameOf(op.label) : std::nullopt;
        f && (frames.empty() || *f > frames.back()))
      frames.push_back(*f);
  out.runFrames = uint32_t(frames.size());
  // The last frame has no next start (its end is the run's shutdown): it is left out.
  for (size_t i = 0; i + 1 < frames.size(); ++i) {
    const std::string label = "frame#" + std::to_string(frames[i]), next = "frame#" + std::to_string(frames[i + 1]);
    TraceReplay::Frame f{.frame = frames[i]};
    f.measuredMs = at(wall[0], next, 0) - at(wall[0], label, 0);
    f.modelledMs = at(run.marks[0], next, 0) - at(run.marks[0], label, 0);
    f.measuredServerMs = serverSpan(wall, frames[i]);
    f.modelledServerMs = serverSpan(run.marks, frames[i]);
    out.frames.push_back(f);
  }
  return out;
}

TraceReplay replayRecordedRun(const std::string& prefix, const NetworkModel& network, const ClusterLayout& layout) {
  std::vector<RankTrace> traces;
  for (uint32_t r = 0; r <= layout.nodes(); ++r)
    traces.push_back(readRankTrace(prefix + "." + std::to_string(r) + ".jsonl"));
  return replayTraces(traces, network, layout);
}

}  // namespace sb
