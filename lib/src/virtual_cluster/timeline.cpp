// The virtual timeline: per-node programs replayed on a network model (see the header
// for the rules). Nodes are stepped in order of their clocks so that links are granted
// in time order; a node whose next receive has no posted message yet waits.
#include <algorithm>
#include <limits>
#include <map>
#include <unordered_map>

#include "sortboth/error.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "virtual_cluster/timeline.hpp"

namespace sb {

Timeline::Timeline(int nodes) : programs_(static_cast<size_t>(std::max(nodes, 0))) {
  if (nodes <= 0) throw Error(ErrorCode::InvalidArgument, "timeline: needs at least one node");
}

void Timeline::compute(int node, double ms, const std::string& label) {
  if (ms < 0) throw Error(ErrorCode::InvalidArgument, "timeline: negative work");
  programs_.at(size_t(node)).push_back({Op::Compute, ms, -1, 0, 0, label});
}

uint64_t Timeline::send(int from, int to, uint64_t bytes) {
  if (to < 0 || to >= nodes() || to == from)
    throw Error(ErrorCode::InvalidArgument, "timeline: bad message destination");
  const uint64_t id = nextMessage_.fetch_add(1);
  programs_.at(size_t(from)).push_back({Op::Send, 0, to, bytes, id, {}});
  return id;
}

void Timeline::send(int from, int to, uint64_t bytes, uint64_t message) {
  if (to < 0 || to >= nodes() || to == from)
    throw Error(ErrorCode::InvalidArgument, "timeline: bad message destination");
  if (message == 0) throw Error(ErrorCode::InvalidArgument, "timeline: message ids start at 1");
  programs_.at(size_t(from)).push_back({Op::Send, 0, to, bytes, message, {}});
  for (uint64_t next = nextMessage_.load();
       next <= message && !nextMessage_.compare_exchange_weak(next, message + 1);) {}
}

void Timeline::receive(int node, uint64_t message) {
  programs_.at(size_t(node)).push_back({Op::Receive, 0, -1, 0, message, {}});
}

void Timeline::mark(int node, const std::string& label) {
  programs_.at(size_t(node)).push_back({Op::Mark, 0, -1, 0, 0, label});
}

Timeline Timeline::pipelined(uint32_t frames, uint32_t depth, const std::string& submitted) const {
  if (frames == 0 || depth == 0)
    throw Error(ErrorCode::InvalidArgument, "timeline: pipelined needs frames and a depth");
  const std::vector<Op>& client = programs_.at(0);
  const auto cut = std::find_if(client.begin(), client.end(),
                                [&](const Op& op) { return op.kind == Op::Mark && op.label == submitted; });
  if (cut == client.end()) throw Error(ErrorCode::InvalidArgument, "timeline: node 0 has no mark " + submitted);
  const uint64_t ids = nextMessage_.load();  // copy c's message m is m + c * ids: unique across copies
  Timeline out(nodes());
  out.nextMessage_ = ids * frames + 1;
  auto append = [&](std::vector<Op>& to, auto first, auto last, uint32_t copy) {
    for (auto it = first; it != last; ++it) {
      Op op = *it;
      if (op.kind == Op::Send || op.kind == Op::Receive) op.message += uint64_t{copy} * ids;
      to.push_back(std::move(op));
    }
  };
  for (size_t node = 1; node < programs_.size(); ++node)
    for (uint32_t c = 0; c < frames; ++c)
      append(out.programs_[node], programs_[node].begin(), programs_[node].end(), c);
  std::vector<Op>& zero = out.programs_[0];
  auto collect = [&](uint32_t c) {
    append(zero, std::next(cut), client.end(), c);
    zero.push_back({Op::Mark, 0, -1, 0, 0, "done#" + std::to_string(c)});
  };
  for (uint32_t c = 0; c < frames; ++c) {
    zero.push_back({Op::Mark, 0, -1, 0, 0, "submit#" + std::to_string(c)});
    append(zero, client.begin(), cut, c);
    if (c + 1 >= depth) collect(c + 1 - depth);
  }
  for (uint32_t c = frames + 1 > depth ? frames + 1 - depth : 0; c < frames; ++c) collect(c);
  return out;
}

double Timeline::Result::endMs() const {
  return finishMs.empty() ? 0 : *std::max_element(finishMs.begin(), finishMs.end());
}

namespace {

// Each node's outgoing and incoming link as a calendar of busy intervals (start -> end):
// a transfer takes the earliest gap both links have, so a late reservation does not
// block an earlier free slot.
class LinkCalendar {
 public:
  explicit LinkCalendar(size_t nodes) : outBusy_(nodes), inBusy_(nodes) {}

  /// Books d ms on from's outgoing and to's incoming link at or after `ready`; returns the start.
  double book(size_t from, size_t to, double ready, double d) {
    double start = ready;
    for (bool moved = true; moved && d > 0;) {
      moved = false;
      for (const auto* busy : {&outBusy_[from], &inBusy_[to]}) {
        const double later = overlapEnd(*busy, start, d);
        if (later >= 0) {
          start = later;
          moved = true;
        }
      }
    }
    if (d > 0) {
      outBusy_[from][start] = start + d;
      inBusy_[to][start] = start + d;
    }
    return start;
  }

 private:
  // Where a busy interval overlapping [t, t + d) ends, or -1 when none does.
  static double overlapEnd(const std::map<double, double>& busy, double t, double d) {
    auto it = busy.upper_bound(t);
    if (it != busy.begin()) {
      auto prev = std::prev(it);
      if (prev->second > t) return prev->second;
    }
    if (it != busy.end() && it->first < t + d) return it->second;
    return -1.0;
  }

  std::vector<std::map<double, double>> outBusy_, inBusy_;
};

}  // namespace

Timeline::Result Timeline::run(const NetworkModel& network, const std::function<LinkClass(int, int)>& linkOf) const {
  const size_t n = programs_.size();
  Result result;
  result.finishMs.assign(n, 0);
  result.marks.resize(n);
  result.computeMs.resize(n);
  std::vector<size_t> next(n, 0);
  std::vector<double>& clock = result.finishMs;
  LinkCalendar links(n);
  std::unordered_map<uint64_t, double> arrival;  // posted messages
  auto runnable = [&](size_t node) {
    if (next[node] >= programs_[node].size()) return false;
    const Op& op = programs_[node][next[node]];
    return op.kind != Op::Receive || arrival.count(op.message) > 0;
  };
  while (true) {
    size_t pick = n;
    for (size_t i = 0; i < n; ++i)
      if (runnable(i) && (pick == n || clock[i] < clock[pick])) pick = i;
    if (pick == n) break;
    const Op& op = programs_[pick][next[pick]++];
    switch (op.kind) {
      case Op::Compute:
        clock[pick] += op.ms;
        result.computeMs[pick][op.label] += op.ms;
        break;
      case Op::Send: {
        const LinkClass c = linkOf(int(pick), op.peer);
        const LinkModel& link = network.link(c);
        const double d = link.serialMs(op.bytes);
        const double start = links.book(pick, static_cast<size_t>(op.peer), clock[pick], d);
        arrival[op.message] = start + d + link.latencyOf(op.bytes);
        result.bytes[c == LinkClass::InsideCluster ? 0 : 1] += op.bytes;
        break;
      }
      case Op::Receive: {
        const auto it = arrival.find(op.message);
        clock[pick] = std::max(clock[pick], it->second);
        arrival.erase(it);
        break;
      }
      case Op::Mark:
        result.marks[pick].try_emplace(op.label, clock[pick]);
        break;
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (next[i] < programs_[i].size()) {
      throw Error(ErrorCode::InvalidArgument,
                  "timeline: node " + std::to_string(i) + " waits for a message that is never sent");
    }
  return result;
}

}  // namespace sb
