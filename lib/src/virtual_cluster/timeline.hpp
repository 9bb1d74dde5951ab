#pragma once
// The virtual cluster's timeline: each node's recorded work and messages, replayed on a
// network model to give the modelled times.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sortboth/virtual_cluster.hpp"

namespace sb {

/// Per-node programs of computation and messages, replayed on a network model. A send
/// is posted without blocking the node; it takes the earliest time at or after posting
/// when the sender's outgoing link and the receiver's incoming link are both free (each
/// node has one full-duplex link, so a node sending to several peers serialises them,
/// and so does one receiving from several), occupies both for bytes / bandwidth and
/// arrives one latency later. A receive waits for its message. Nodes are stepped in
/// order of their clocks, so links are granted first come, first served.
class Timeline {
 public:
  explicit Timeline(int nodes);
  Timeline(Timeline&& other) noexcept
      : programs_(std::move(other.programs_)), nextMessage_(other.nextMessage_.load()) {}
  int nodes() const { return static_cast<int>(programs_.size()); }
  /// Adds work to node's program (thread-safe across nodes; one thread per node).
  void compute(int node, double ms, const std::string& label);
  /// Posts a message; returns its id for the matching receive (thread-safe).
  uint64_t send(int from, int to, uint64_t bytes);
  /// Posts a message under an id the caller chose (replaying recorded runs, whose
  /// receives may come before their sends are added); ids must be unique and above 0.
  void send(int from, int to, uint64_t bytes, uint64_t message);
  void receive(int node, uint64_t message);
  /// Records the node's clock under label when it gets there.
  void mark(int node, const std::string& label);

  struct Result {
    std::vector<double> finishMs;                          ///< per node
    std::vector<std::map<std::string, double>> marks;      ///< per node: label -> clock (first time reached)
    std::vector<std::map<std::string, double>> computeMs;  ///< per node: label -> summed work
    uint64_t bytes[2] = {0, 0};                            ///< per LinkClass
    double endMs() const;                                  ///< the critical path: the last node to finish
  };
  /// Replays every program; linkOf(from, to) gives the class of each message's link.
  /// Throws sb::Error(InvalidArgument) when a receive never gets its message.
  Result run(const NetworkModel& network, const std::function<LinkClass(int, int)>& linkOf) const;
  /// `frames` back-to-back copies of this one-frame timeline, as a pipelined client runs
  /// them: node 0's program is cut at its mark `submitted` into submit and collect, and
  /// frame i + depth - 1 is submitted before frame i is collected. Node 0 marks
  /// "submit#i" and "done#i"; the other nodes run their copies in order.
  Timeline pipelined(uint32_t frames, uint32_t depth, const std::string& submitted) const;

 private:
  struct Op {
    enum Kind { Compute, Send, Receive, Mark } kind;
    double ms = 0;
    int peer = -1;
    uint64_t bytes = 0;
    uint64_t message = 0;
    std::string label;
  };
  std::vector<std::vector<Op>> programs_;
  std::atomic<uint64_t> nextMessage_{1};
};

}  // namespace sb
