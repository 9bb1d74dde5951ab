#pragma once
// What each rank of a real run did, recorded for replay on the virtual cluster's network
// model (sb::Timeline): the process's CPU time between transport calls as compute, every
// message as a send and its receive, and marks (frames, strips finished). A transport
// delivers the messages of one sender, tag and group in order, so the n-th receive of a
// kind matches the n-th send of that kind: nothing is added to the payload, and the run
// is the run it would have been (docs/netlab.md, "The model against real links").
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sortboth/pipeline.hpp"
#include "sortboth/transport.hpp"
#include "sortboth/virtual_cluster.hpp"

namespace sb {

struct RankTrace;  // one rank's recorded steps (lib/src/transport/rank_trace.hpp)

/// A Transport that records its rank's steps around another transport. Subgroups record
/// into the same trace. An irecv is matched in the order posted, as MPI matches it (the
/// in-process transport matches at wait(): keep one kind's irecvs and recvs in order).
class RecordingTransport final : public Transport {
 public:
  explicit RecordingTransport(std::unique_ptr<Transport> inner);
  /// Around a transport owned elsewhere, which must outlive this.
  explicit RecordingTransport(Transport& inner);
  ~RecordingTransport() override;

  /// The steps so far (the compute since the last transport call included).
  const RankTrace& trace();

  int rank() const override;
  int size() const override;
  int worldRank(int rank) const override;
  void send(int to, int tag, std::span<const uint8_t> bytes) override;
  void sendOwned(int to, int tag, std::vector<uint8_t> bytes) override;
  void recv(int from, int tag, std::span<uint8_t> into) override;
  std::vector<uint8_t> recvMessage(int from, int tag) override;
  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override;
  int waitForFirst(std::span<const int> from, int tag) override;
  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override;
  LinkCounters& counters() override;
  void note(const char* what) override;
  void setReceiveTimeout(double seconds) override;
  void setFrameId(uint32_t frame) override;
  void announceFailure(const std::string& what) override;

  struct State;

 private:
  RecordingTransport(std::unique_ptr<Transport> inner, std::shared_ptr<State> state, std::string group);
  std::string key(int fromWorld, int toWorld, int tag, bool sending);
  void recordSend(int to, int tag, uint64_t bytes);  // then the inner send, then state_->resume()

  std::unique_ptr<Transport> owned_;
  Transport* inner_;
  std::shared_ptr<State> state_;
  std::string group_;  // the members' world ranks: part of every key
};

/// Writes a trace as JSON lines (atomically), for replayRecordedRun.
void writeRankTrace(const RankTrace& trace, const std::filesystem::path& path);

/// A recorded run replayed on a network model, against its own wall clock.
struct TraceReplay {
  struct Frame {
    uint32_t frame = 0;
    double measuredMs = 0, modelledMs = 0;              ///< rank 0, from one frame's start to the next's
    double measuredServerMs = 0, modelledServerMs = 0;  ///< first tile at a node to the last strip finished
  };
  std::vector<Frame> frames;   ///< every frame but the last (its end is the run's shutdown)
  uint64_t bytes[2] = {0, 0};  ///< whole run, per LinkClass
  uint32_t runFrames = 0;      ///< frames rank 0 started, the last included (bytes / runFrames: per frame)
  std::vector<double> cpuMs;   ///< per world rank, whole run
};

/// Replays the run recorded as PREFIX.<rank>.jsonl (sortboth-viewer --trace-messages
/// PREFIX; every world rank of layout, rank 0 the client) on network. Throws sb::LoadError
/// for a missing or malformed trace, sb::Error(InvalidArgument) when a receive has no send
/// or the ranks do not fit the layout.
TraceReplay replayRecordedRun(const std::string& prefix, const NetworkModel& network, const ClusterLayout& layout);

}  // namespace sb
