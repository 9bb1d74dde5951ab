#pragma once
// The thin transport every distributed stage talks through: ranks, tagged byte
// messages, non-blocking receives, sub-groups, and a byte counter per link. Compositing
// and partitioning code never includes mpi.h; MPI, an in-process network (tests) and a
// simulated network (virtual cluster) all implement this interface.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace sb {

/// Bytes sent on each directed link, in world ranks (thread-safe).
class LinkCounters {
 public:
  explicit LinkCounters(int worldSize = 0) : size_(worldSize), bytes_(size_t(worldSize) * size_t(worldSize), 0) {}
  void add(int from, int to, uint64_t bytes) {
    std::lock_guard lock(mutex_);
    bytes_[size_t(from) * size_t(size_) + size_t(to)] += bytes;
  }
  uint64_t between(int from, int to) const {
    std::lock_guard lock(mutex_);
    return bytes_[size_t(from) * size_t(size_) + size_t(to)];
  }
  /// All bytes sent by one rank.
  uint64_t sentBy(int from) const;
  /// All bytes on all links.
  uint64_t total() const;
  int worldSize() const { return size_; }

 private:
  int size_;
  mutable std::mutex mutex_;
  std::vector<uint64_t> bytes_;
};

/// A pending receive; wait() fills its buffer.
class PendingReceive {
 public:
  virtual ~PendingReceive() = default;
  /// Blocks until the message arrived and was copied into the buffer given to irecv.
  virtual void wait() = 0;
};

/// One rank's view of a group of ranks.
class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// This rank's number in the world (for counters and error messages).
  virtual int worldRank(int rank) const = 0;
  /// Sends bytes to `to` with `tag`; returns when the buffer may be reused.
  virtual void send(int to, int tag, std::span<const uint8_t> bytes) = 0;
  /// Sends bytes it may keep until they are on their way (no copy where the transport can
  /// send from them; the others copy them as send does).
  virtual void sendOwned(int to, int tag, std::vector<uint8_t> bytes) { send(to, tag, bytes); }
  /// Receives exactly into.size() bytes from `from` with `tag`; a size mismatch is an error.
  virtual void recv(int from, int tag, std::span<uint8_t> into) = 0;
  /// Receives one message of whatever size it has (variable-size payloads).
  virtual std::vector<uint8_t> recvMessage(int from, int tag) = 0;
  /// Starts a receive; the buffer must stay valid until wait().
  virtual std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) = 0;
  /// Waits until a message with `tag` from one of `from` is there and returns that rank
  /// (then received with recv or recvMessage): messages taken in the order they arrive.
  /// The receive timeout and failure notices apply as in recv. Transports that cannot
  /// look without receiving return from.front() at once, which is receiving in order.
  virtual int waitForFirst(std::span<const int> from, int /*tag*/) { return from.front(); }
  /// The transport of the members (ranks of this transport, in their new order), or null
  /// on ranks that are not members. Every rank of this transport must call it.
  virtual std::unique_ptr<Transport> subgroup(const std::vector<int>& members) = 0;
  /// The byte counters of the whole world.
  virtual LinkCounters& counters() = 0;
  /// Marks a point of this rank's work (e.g. "strips-finished" between compositing and
  /// the gather); tracing transports record it, the others ignore it.
  virtual void note(const char* /*what*/) {}
  /// Receives that wait longer than this many seconds throw sb::Error(Transport) naming
  /// the rank waited for (0 = wait forever, the default). One setting for the world and
  /// its subgroups: a rank that stops answering ends the wait instead of hanging it.
  virtual void setReceiveTimeout(double /*seconds*/) {}
  /// Sets the frame id that outgoing messages carry and incoming ones must match (0 = any);
  /// transports whose messages carry no header ignore it.
  virtual void setFrameId(uint32_t /*frame*/) {}
  /// Tells every rank of the world that this rank failed with `what`. From then on their
  /// blocking receives (those waiting now included) throw sb::Error(Transport) naming this
  /// rank and `what`, so a failure inside a frame stops every rank instead of leaving
  /// peers waiting. Idempotent; a no-op once this rank has seen a peer's failure.
  virtual void announceFailure(const std::string& what) = 0;
};

/// One link's speed, one way.
struct LinkSpeed {
  double latencyUs = 0;  ///< half the round trip of an 8-byte message
  double gbps = 0;       ///< from the round trip of a 4 MiB message, latency taken out
};

/// Measures the link between ranks 0 and 1 by bouncing small and large messages (what the
/// virtual cluster's network model is calibrated with). Collective on ranks 0 and 1 (the
/// others return at once, with zeros); throws sb::Error(InvalidArgument) for fewer than 2 ranks.
LinkSpeed measureLinkSpeed(Transport& transport);

/// Runs fn(transport) on `ranks` threads connected by an in-process network and rethrows
/// the first exception; a rank that throws announces its failure to the others first.
/// Counters cover every message.
void runInProcess(int ranks, const std::function<void(Transport&)>& fn, LinkCounters* counters = nullptr);

}  // namespace sb
