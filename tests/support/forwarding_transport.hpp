#pragma once
// A Transport that hands every call to another one (its subgroups wrapped the same way):
// the base of test transports that change one thing, such as a send that fails or is late.
#include <memory>

#include "sortboth/transport.hpp"

namespace sb::test {

class ForwardingTransport : public Transport {
 public:
  /// owned: the inner transport when this one owns it (a subgroup's), else null.
  explicit ForwardingTransport(Transport& inner, std::unique_ptr<Transport> owned = {})
      : inner_(inner), owned_(std::move(owned)) {}
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  int worldRank(int r) const override { return inner_.worldRank(r); }
  void send(int to, int tag, std::span<const uint8_t> bytes) override { inner_.send(to, tag, bytes); }
  void recv(int from, int tag, std::span<uint8_t> into) override { inner_.recv(from, tag, into); }
  std::vector<uint8_t> recvMessage(int from, int tag) override { return inner_.recvMessage(from, tag); }
  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override {
    return inner_.irecv(from, tag, into);
  }
  int waitForFirst(std::span<const int> from, int tag) override { return inner_.waitForFirst(from, tag); }
  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override {
    auto sub = inner_.subgroup(members);
    if (!sub) return nullptr;
    Transport& ref = *sub;
    return wrap(ref, std::move(sub));
  }
  LinkCounters& counters() override { return inner_.counters(); }
  void announceFailure(const std::string& what) override { inner_.announceFailure(what); }
  void setReceiveTimeout(double seconds) override { inner_.setReceiveTimeout(seconds); }

 protected:
  /// The same kind of transport around a subgroup's.
  virtual std::unique_ptr<Transport> wrap(Transport& inner, std::unique_ptr<Transport> owned) = 0;
  Transport& inner_;

 private:
  std::unique_ptr<Transport> owned_;
};

}  // namespace sb::test
