#pragma once
// A Transport that fails on one rank's n-th send (counted over its subgroups too): a
// failure in the middle of a frame, for the failure-propagation tests.
#include <atomic>
#include <chrono>
#include <thread>
#include <memory>

#include "sortboth/error.hpp"
#include "sortboth/transport.hpp"

namespace sb::test {

class FailingTransport final : public Transport {
 public:
  /// stallSeconds > 0: the n-th send stalls that long, then goes on (a rank that stops
  /// answering for a while) instead of failing.
  FailingTransport(Transport& inner, std::shared_ptr<std::atomic<int>> sendsLeft, std::unique_ptr<Transport> owned = {},
                   double stallSeconds = 0)
      : inner_(inner), sendsLeft_(std::move(sendsLeft)), owned_(std::move(owned)), stallSeconds_(stallSeconds) {}
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  int worldRank(int r) const override { return inner_.worldRank(r); }
  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    if (--*sendsLeft_ == 0) {
      if (stallSeconds_ <= 0) throw Error(ErrorCode::Io, "injected failure");
      std::this_thread::sleep_for(std::chrono::duration<double>(stallSeconds_));
    }
    inner_.send(to, tag, bytes);
  }
  void recv(int from, int tag, std::span<uint8_t> into) override { inner_.recv(from, tag, into); }
  std::vector<uint8_t> recvMessage(int from, int tag) override { return inner_.recvMessage(from, tag); }
  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override { return inner_.irecv(from, tag, into); }
  int waitForFirst(std::span<const int> from, int tag) override { return inner_.waitForFirst(from, tag); }
  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override {
    auto sub = inner_.subgroup(members);
    if (!sub) return nullptr;
    Transport& ref = *sub;
    return std::make_unique<FailingTransport>(ref, sendsLeft_, std::move(sub), stallSeconds_);
  }
  LinkCounters& counters() override { return inner_.counters(); }
  void announceFailure(const std::string& what) override { inner_.announceFailure(what); }
  void setReceiveTimeout(double seconds) override { inner_.setReceiveTimeout(seconds); }

 private:
  Transport& inner_;
  std::shared_ptr<std::atomic<int>> sendsLeft_;
  std::unique_ptr<Transport> owned_;
  double stallSeconds_ = 0;
};

}  // namespace sb::test
