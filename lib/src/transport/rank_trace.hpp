#pragma once
// One rank's recorded steps (RecordingTransport) as data, read back from their files and
// replayed on the virtual cluster's timeline.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sortboth/message_trace.hpp"

namespace sb {

/// One step of a rank's work.
struct TraceOp {
  enum class Kind { Compute, Send, Receive, Mark };
  Kind kind = Kind::Compute;
  double cpuMs = 0;   ///< compute: CPU time of the rank's process (one rank per process, as under MPI)
  double wallMs = 0;  ///< when the step ended (CLOCK_MONOTONIC ms: comparable across processes of one machine)
  int peer = -1;      ///< send: to; receive: from (world ranks)
  uint64_t bytes = 0;
  std::string key;    ///< send and receive: group, sender, receiver, tag and sequence number
  std::string label;  ///< mark: "frame#F", "from-client#F" or "strips-finished#F"
};

/// One world rank's steps, in order.
struct RankTrace {
  int rank = 0;
  std::vector<TraceOp> ops;
};

/// Reads a trace that writeRankTrace wrote, throwing sb::LoadError.
RankTrace readRankTrace(const std::filesystem::path& path);

/// Replays the traces of every world rank (traces[r].rank == r; rank 0 the client) on
/// network, node j being world rank j + 1 of layout. Throws sb::Error(InvalidArgument)
/// when a receive has no send or the ranks do not fit the layout.
TraceReplay replayTraces(const std::vector<RankTrace>& traces, const NetworkModel& network,
                         const ClusterLayout& layout);

}  // namespace sb
