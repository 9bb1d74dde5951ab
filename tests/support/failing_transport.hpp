#pragma once
// A Transport that fails on one rank's n-th send (counted over its subgroups too): a
// failure in the middle of a frame, for the failure-propagation tests.
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "sortboth/error.hpp"
#include "support/forwarding_transport.hpp"

namespace sb::test {

class FailingTransport final : public ForwardingTransport {
 public:
  /// stallSeconds > 0: the n-th send stalls that long, then goes on (a rank that stops
  /// answering for a while) instead of failing.
  FailingTransport(Transport& inner, std::shared_ptr<std::atomic<int>> sendsLeft, std::unique_ptr<Transport> owned = {},
                   double stallSeconds = 0)
      : ForwardingTransport(inner, std::move(owned)), sendsLeft_(std::move(sendsLeft)), stallSeconds_(stallSeconds) {}
  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    if (--*sendsLeft_ == 0) {
      if (stallSeconds_ <= 0) throw Error(ErrorCode::Io, "injected failure");
      std::this_thread::sleep_for(std::chrono::duration<double>(stallSeconds_));
    }
    inner_.send(to, tag, bytes);
  }

 protected:
  std::unique_ptr<Transport> wrap(Transport& inner, std::unique_ptr<Transport> owned) override {
    return std::make_unique<FailingTransport>(inner, sendsLeft_, std::move(owned), stallSeconds_);
  }

 private:
  std::shared_ptr<std::atomic<int>> sendsLeft_;
  double stallSeconds_ = 0;
};

}  // namespace sb::test
