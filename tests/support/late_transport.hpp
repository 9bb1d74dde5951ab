#pragma once
// A Transport whose sends to world rank 0 leave late (counted in its subgroups too): a
// render rank behind a slow link to the display, for the response-feedback tests.
#include <chrono>
#include <memory>
#include <thread>

#include "sortboth/transport.hpp"

namespace sb::test {

class LateTransport final : public Transport {
 public:
  LateTransport(Transport& inner, double delayMs, std::unique_ptr<Transport> owned = {})
      : inner_(inner), owned_(std::move(owned)), delayMs_(delayMs) {}
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  int worldRank(int r) const override { return inner_.worldRank(r); }
  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    if (inner_.worldRank(to) == 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delayMs_));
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
    return std::make_unique<LateTransport>(ref, delayMs_, std::move(sub));
  }
  LinkCounters& counters() override { return inner_.counters(); }
  void announceFailure(const std::string& what) override { inner_.announceFailure(what); }
  void setReceiveTimeout(double seconds) override { inner_.setReceiveTimeout(seconds); }

 private:
  Transport& inner_;
  std::unique_ptr<Transport> owned_;
  double delayMs_;
};

}  // namespace sb::test
