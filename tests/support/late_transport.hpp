#pragma once
// A Transport whose sends to world rank 0 leave late (counted in its subgroups too): a
// render rank behind a slow link to the display, for the response-feedback tests.
#include <chrono>
#include <memory>
#include <thread>

#include "support/forwarding_transport.hpp"

namespace sb::test {

class LateTransport final : public ForwardingTransport {
 public:
  LateTransport(Transport& inner, double delayMs, std::unique_ptr<Transport> owned = {})
      : ForwardingTransport(inner, std::move(owned)), delayMs_(delayMs) {}
  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    if (inner_.worldRank(to) == 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delayMs_));
    inner_.send(to, tag, bytes);
  }

 protected:
  std::unique_ptr<Transport> wrap(Transport& inner, std::unique_ptr<Transport> owned) override {
    return std::make_unique<LateTransport>(inner, delayMs_, std::move(owned));
  }

 private:
  double delayMs_;
};

}  // namespace sb::test
