// Recording a node's compositing onto the virtual timeline.
#include "virtual_cluster/tracing_transport.hpp"

#include <ctime>
#include <cstring>
#include <string_view>

#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

TracingTransport::TracingTransport(std::unique_ptr<Transport> inner, Timeline& timeline,
                                   std::shared_ptr<const std::vector<int>> nodeOfRank, std::string label)
    : TracingTransport(std::move(inner), timeline, std::move(nodeOfRank), std::move(label),
                       std::make_shared<NodeClock>()) {
  resume();
}

TracingTransport::TracingTransport(std::unique_ptr<Transport> inner, Timeline& timeline,
                                   std::shared_ptr<const std::vector<int>> nodeOfRank, std::string label,
                                   std::shared_ptr<NodeClock> clock)
    : inner_(std::move(inner)),
      timeline_(timeline),
      nodeOfRank_(std::move(nodeOfRank)),
      label_(std::move(label)),
      clock_(std::move(clock)) {}

void TracingTransport::flush() {
  const double now = threadCpuMs();
  timeline_.compute(node(rank()), std::max(0.0, now - clock_->lastCpuMs), label_);
  clock_->lastCpuMs = now;
}

void TracingTransport::send(int to, int tag, std::span<const uint8_t> bytes) {
  flush();
  const uint64_t id = timeline_.send(node(rank()), node(to), bytes.size());
  (clock_->stripsFinished ? clock_->gatherBytes : clock_->exchangeBytes) += bytes.size();
  std::vector<uint8_t> message(sizeof id + bytes.size());
  std::memcpy(message.data(), &id, sizeof id);
  std::memcpy(message.data() + sizeof id, bytes.data(), bytes.size());
  inner_->send(to, tag, message);
  resume();
}

uint64_t TracingTransport::receiveId(std::span<const uint8_t> message, int from, int tag) const {
  if (message.size() < sizeof(uint64_t)) {
    throw Error(ErrorCode::InvalidArgument, "virtual cluster: an untraced message from rank " + std::to_string(from) +
                                                " (tag " + std::to_string(tag) + ")");
  }
  uint64_t id = 0;
  std::memcpy(&id, message.data(), sizeof id);
  return id;
}

void TracingTransport::recv(int from, int tag, std::span<uint8_t> into) {
  flush();
  const std::vector<uint8_t> message = inner_->recvMessage(from, tag);
  const uint64_t id = receiveId(message, from, tag);
  if (message.size() - sizeof id != into.size()) {
    throw Error(ErrorCode::InvalidArgument, "virtual cluster: expected " + std::to_string(into.size()) +
                                                " bytes from rank " + std::to_string(from) + ", got " +
                                                std::to_string(message.size() - sizeof id));
  }
  std::memcpy(into.data(), message.data() + sizeof id, into.size());
  timeline_.receive(node(rank()), id);
  resume();
}

std::vector<uint8_t> TracingTransport::recvMessage(int from, int tag) {
  flush();
  std::vector<uint8_t> message = inner_->recvMessage(from, tag);
  const uint64_t id = receiveId(message, from, tag);
  timeline_.receive(node(rank()), id);
  message.erase(message.begin(), message.begin() + sizeof id);
  resume();
  return message;
}

std::unique_ptr<PendingReceive> TracingTransport::irecv(int from, int tag, std::span<uint8_t> into) {
  // The receive is matched when it is waited for, which is when the node needs the data.
  struct Pending final : PendingReceive {
    TracingTransport* self;
    int from, tag;
    std::span<uint8_t> into;
    void wait() override { self->recv(from, tag, into); }
  };
  auto pending = std::make_unique<Pending>();
  pending->self = this;
  pending->from = from;
  pending->tag = tag;
  pending->into = into;
  return pending;
}

std::unique_ptr<Transport> TracingTransport::subgroup(const std::vector<int>& members) {
  std::unique_ptr<Transport> inner = inner_->subgroup(members);
  if (!inner) return nullptr;
  return std::unique_ptr<Transport>(new TracingTransport(std::move(inner), timeline_, nodeOfRank_, label_, clock_));
}

void TracingTransport::note(const char* what) {
  flush();
  if (std::string_view(what) == kStripsFinished) clock_->stripsFinished = true;
  timeline_.mark(node(rank()), what);
  resume();
}

}  // namespace sb::detail
