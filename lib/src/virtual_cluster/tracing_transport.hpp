#pragma once
// A Transport that records what one virtual node does onto the Timeline: the thread CPU
// time spent between two transport calls becomes compute, every message a send and a
// receive matched by an id that travels in front of the payload. Waiting for messages
// and copying them are the network's part and are not counted as compute.
#include <memory>
#include <string>

#include "sortboth/transport.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "virtual_cluster/timeline.hpp"

namespace sb::detail {

/// CPU time of the calling thread in ms.
double threadCpuMs();

class TracingTransport final : public Transport {
 public:
  /// nodeOfRank maps the inner transport's world ranks to timeline nodes; label names the
  /// compute recorded (e.g. "composite").
  TracingTransport(std::unique_ptr<Transport> inner, Timeline& timeline,
                   std::shared_ptr<const std::vector<int>> nodeOfRank, std::string label);

  int rank() const override { return inner_->rank(); }
  int size() const override { return inner_->size(); }
  int worldRank(int r) const override { return inner_->worldRank(r); }
  void send(int to, int tag, std::span<const uint8_t> bytes) override;
  void recv(int from, int tag, std::span<uint8_t> into) override;
  std::vector<uint8_t> recvMessage(int from, int tag) override;
  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override;
  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override;
  LinkCounters& counters() override { return inner_->counters(); }
  void note(const char* what) override;
  void announceFailure(const std::string& what) override { inner_->announceFailure(what); }
  void setFrameId(uint32_t frame) override { inner_->setFrameId(frame); }
  void setReceiveTimeout(double seconds) override { inner_->setReceiveTimeout(seconds); }

  /// Records the compute since the last call (call at the end of the node's work).
  void flush();
  /// Payload bytes this node sent before and after it noted kStripsFinished (its part of
  /// the exchange among peers, and of the gather).
  uint64_t exchangeBytes() const { return clock_->exchangeBytes; }
  uint64_t gatherBytes() const { return clock_->gatherBytes; }

 private:
  struct NodeClock {
    double lastCpuMs = 0;
    bool stripsFinished = false;
    uint64_t exchangeBytes = 0, gatherBytes = 0;
  };
  TracingTransport(std::unique_ptr<Transport> inner, Timeline& timeline,
                   std::shared_ptr<const std::vector<int>> nodeOfRank, std::string label,
                   std::shared_ptr<NodeClock> clock);
  int node(int rank) const { return (*nodeOfRank_)[size_t(inner_->worldRank(rank))]; }
  uint64_t receiveId(std::span<const uint8_t> message, int from, int tag) const;
  void resume() { clock_->lastCpuMs = threadCpuMs(); }

  std::unique_ptr<Transport> inner_;
  Timeline& timeline_;
  std::shared_ptr<const std::vector<int>> nodeOfRank_;
  std::string label_;
  std::shared_ptr<NodeClock> clock_;  // shared with subgroups: the same thread, the same node
};

}  // namespace sb::detail
