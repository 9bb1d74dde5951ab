// sb::Transport over MPI. Sends are non-blocking on an internal copy (MPI_Isend), so a
// schedule may send before it receives without the rendezvous deadlock that blocking
// sends of large messages cause; completed sends are reaped as new ones start.
// Receives poll (MPI_Iprobe / MPI_Test) instead of blocking in MPI: a blocking receive
// busy-polls a core in OpenMPI, which an idle render rank waiting seconds for the next
// camera must not do, and a poll can also look for a peer's failure notice.
#include "sortboth/mpi_transport.hpp"

#include <mpi.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <list>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sortboth/error.hpp"
#include "transport/message_header.hpp"

namespace sb {

struct MpiSession::Unfinished {
  std::vector<std::unique_ptr<uint8_t[]>> buffers;
  std::vector<std::vector<uint8_t>> messages;  // headers and payloads of unfinished sends
  std::vector<std::unique_ptr<std::string>> texts;
};

namespace {

constexpr size_t kHeader = detail::kMessageHeaderBytes;
constexpr int kFailureTag = 1;                               // on the failure communicator only
constexpr int kPingTag = 2, kPongTag = 3;                    // liveness checks, on it too
constexpr size_t kMaxFailureText = 2048;                     // small enough to be sent eagerly
constexpr size_t kMaxMessageBytes = size_t(INT32_MAX) - 64;  // MPI counts are int
constexpr size_t kInlineBytes = 4096 - kHeader;  // with its header, one eager message (OpenMPI's shared memory)

void check(int code, const char* call) {
  if (code != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    throw Error(ErrorCode::Transport, std::string(call) + " failed: " + std::string(text, size_t(length)));
  }
}

// What every transport of one world shares: a duplicate of MPI_COMM_WORLD that carries
// only failure notices and liveness pings, and the first failure this rank has seen.
struct FailureChannel {
  MPI_Comm comm = MPI_COMM_NULL;
  int worldRank = 0, worldSize = 1;
  std::optional<std::string> failure;  // set once: a peer's notice, or this rank's own
  double receiveTimeoutS = 0;          // 0 = receives wait forever
  std::list<std::pair<std::unique_ptr<std::string>, MPI_Request>> notices;  // this rank's, until sent
  std::shared_ptr<MpiSession::Unfinished> unfinished;                    // what MPI may still read, until MPI_Finalize
  std::list<std::pair<std::unique_ptr<uint8_t[]>, MPI_Request>> probes;  // pings and pongs in flight
  uint32_t lastPing = 0;

  explicit FailureChannel(std::shared_ptr<MpiSession::Unfinished> unfinishedSends)
      : unfinished(std::move(unfinishedSends)) {
    check(MPI_Comm_dup(MPI_COMM_WORLD, &comm), "MPI_Comm_dup");
    MPI_Comm_rank(comm, &worldRank);
    MPI_Comm_size(comm, &worldSize);
  }
  ~FailureChannel() {
    // Notices are small and go out eagerly; give them a moment, then let MPI finish any
    // still pending on its own (the text stays with the session until MPI_Finalize: MPI
    // may still read it). A peer that has ended never receives one, so no waiting for it.
    for (auto& [text, request] : notices) {
      int done = 0;
      for (int i = 0; i < 100 && !done; ++i) {
        MPI_Test(&request, &done, MPI_STATUS_IGNORE);
        if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      if (!done) {
        MPI_Request_free(&request);
        unfinished->texts.push_back(std::move(text));
      }
    }
    for (auto& [bytes, request] : probes) {
      int done = 0;
      MPI_Test(&request, &done, MPI_STATUS_IGNORE);
      if (!done) {
        MPI_Request_free(&request);
        unfinished->buffers.push_back(std::move(bytes));
      }
    }
    MPI_Comm_free(&comm);
  }

  // Liveness: a rank that has waited a whole timeout for a peer pings it. A peer that is
  // alive answers from its own wait (every poll() answers pings), so the waiter knows it
  // waits on a rank that itself waits on another, and waits on: only a rank that neither
  // sends nor answers is named. Numbered, so a late answer to an old ping does not count.
  uint32_t ping(int to) {
    sendNumber(to, kPingTag, ++lastPing);
    return lastPing;
  }
  bool answered(int from, uint32_t number) {
    for (;;) {
      int arrived = 0;
      MPI_Iprobe(from, kPongTag, comm, &arrived, MPI_STATUS_IGNORE);
      if (!arrived) return false;
      if (receiveNumber(from, kPongTag) == number) return true;
    }
  }
  void answerPings() {
    for (;;) {
      int arrived = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kPingTag, comm, &arrived, &status);
      if (!arrived) break;
      sendNumber(status.MPI_SOURCE, kPongTag, receiveNumber(status.MPI_SOURCE, kPingTag));
    }
    for (auto it = probes.begin(); it != probes.end();) {
      int done = 0;
      MPI_Test(&it->second, &done, MPI_STATUS_IGNORE);
      it = done ? probes.erase(it) : std::next(it);
    }
  }
  void sendNumber(int to, int tag, uint32_t number) {
    probes.emplace_back(std::make_unique<uint8_t[]>(sizeof number), MPI_REQUEST_NULL);
    auto& [bytes, request] = probes.back();
    std::memcpy(bytes.get(), &number, sizeof number);
    MPI_Isend(bytes.get(), sizeof number, MPI_BYTE, to, tag, comm, &request);
  }
  uint32_t receiveNumber(int from, int tag) {
    uint8_t bytes[sizeof(uint32_t)] = {};
    MPI_Recv(bytes, sizeof bytes, MPI_BYTE, from, tag, comm, MPI_STATUS_IGNORE);
    uint32_t number = 0;
    std::memcpy(&number, bytes, sizeof number);
    return number;
  }

  // Throws the failure if one is known or a notice has arrived; answers pings.
  void poll() {
    if (!failure) {
      answerPings();
      int arrived = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kFailureTag, comm, &arrived, &status);
      if (!arrived) return;
      int count = 0;
      MPI_Get_count(&status, MPI_CHAR, &count);
      std::string text(size_t(std::clamp(count, 0, int(kMaxFailureText))), '\0');
      MPI_Recv(text.data(), int(text.size()), MPI_CHAR, status.MPI_SOURCE, kFailureTag, comm, MPI_STATUS_IGNORE);
      failure = text;
    }
    throw Error(ErrorCode::Transport, *failure);
  }

  void announce(const std::string& what) {
    if (failure) return;
    failure = ("rank " + std::to_string(worldRank) + " failed: " + what).substr(0, kMaxFailureText);
    for (int r = 0; r < worldSize; ++r) {
      if (r == worldRank) continue;
      notices.emplace_back(std::make_unique<std::string>(*failure), MPI_REQUEST_NULL);
      auto& [text, request] = notices.back();
      MPI_Isend(text->data(), int(text->size()), MPI_CHAR, r, kFailureTag, comm, &request);
    }
  }
};

// Waits for ready() to turn true without holding a core: a short spin for messages that
// are about to arrive (compositing steps), then sleeps that grow to 1 ms, and to 8 ms once
// the wait has lasted half a second (a render rank waiting for the next camera; each
// MPI_Iprobe runs OpenMPI's progress engine). Every round looks for failure notices. With
// a receive timeout, a peer silent that long is pinged; one that does not answer within
// kPingGrace either is named.
template <typename Ready>
void pollUntil(FailureChannel& failures, int worldFrom, Ready ready) {
  using namespace std::chrono;
  constexpr int kSpins = 64;
  constexpr auto kPingGrace = seconds(1);
  auto start = steady_clock::now();
  const double timeoutS = failures.receiveTimeoutS;
  auto nap = microseconds(20);
  std::optional<uint32_t> ping;
  steady_clock::time_point pinged;
  for (int round = 0;; ++round) {
    if (ready()) return;
    failures.poll();
    if (round < kSpins) {
      std::this_thread::yield();
      continue;
    }
    const auto now = steady_clock::now();
    if (timeoutS > 0 && duration<double>(now - start).count() > timeoutS) {
      if (!ping) {
        ping = failures.ping(worldFrom);
        pinged = now;
      } else if (failures.answered(worldFrom, *ping)) {
        ping.reset();  // alive, and waiting itself: its own timeout will name the culprit
        start = now;
      } else if (now - pinged > kPingGrace) {
        throw Error(ErrorCode::Transport, "rank " + std::to_string(worldFrom) + " did not answer rank " +
                                              std::to_string(failures.worldRank) + " within " +
                                              std::to_string(int(timeoutS)) + " s (stopped, stuck or cut off?)");
      }
    }
    std::this_thread::sleep_for(nap);
    const auto longest = steady_clock::now() - start > milliseconds(500) ? microseconds(8000) : microseconds(1000);
    nap = std::min(nap * 2, longest);
  }
}

class MpiTransport final : public Transport {
 public:
  MpiTransport(MPI_Comm comm, bool owned, std::shared_ptr<LinkCounters> counters,
               std::shared_ptr<FailureChannel> failures)
      : comm_(comm), owned_(owned), counters_(std::move(counters)), failures_(std::move(failures)) {
    check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
    MPI_Group group, worldGroup;
    MPI_Comm_group(comm_, &group);
    MPI_Comm_group(MPI_COMM_WORLD, &worldGroup);
    std::vector<int> local(static_cast<size_t>(size_)), world(static_cast<size_t>(size_));
    for (int i = 0; i < size_; ++i) local[size_t(i)] = i;
    MPI_Group_translate_ranks(group, size_, local.data(), worldGroup, world.data());
    MPI_Group_free(&group);
    MPI_Group_free(&worldGroup);
    world_ = world;
  }
  ~MpiTransport() override {
    for (auto& pending : sends_) {
      if (!failures_->failure) {
        MPI_Waitall(2, pending.requests, MPI_STATUSES_IGNORE);
        continue;
      }
      // After a failure the receiver may never post its receive: do not wait for it. The
      // buffers stay with the session until MPI_Finalize since a started transfer may
      // still read them.
      int done = 0;
      MPI_Testall(2, pending.requests, &done, MPI_STATUSES_IGNORE);
      if (done) continue;
      for (MPI_Request& r : pending.requests)
        if (r != MPI_REQUEST_NULL) MPI_Request_free(&r);
      failures_->unfinished->messages.push_back(std::move(pending.header));
      failures_->unfinished->messages.push_back(std::move(pending.payload));
    }
    if (owned_) MPI_Comm_free(&comm_);
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int worldRank(int r) const override { return world_.at(size_t(r)); }
  LinkCounters& counters() override { return *counters_; }
  void setFrameId(uint32_t frame) override { frame_ = frame; }

  // A payload of up to kInlineBytes travels behind its header in one MPI message. A larger
  // one is a second MPI message with the same tag (MPI keeps the two in order), sent
  // straight from its buffer and received straight into its destination: with the header
  // in front of it, it cost a copy on each side.
  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    if (bytes.size() <= kInlineBytes) return sendInline(to, tag, bytes);
    sendOwned(to, tag, std::vector<uint8_t>(bytes.begin(), bytes.end()));  // the caller may reuse bytes at once
  }

  void sendOwned(int to, int tag, std::vector<uint8_t> bytes) override {
    if (bytes.size() <= kInlineBytes) return sendInline(to, tag, bytes);
    if (bytes.size() > kMaxMessageBytes) {
      throw Error(ErrorCode::Transport, "a message of " + std::to_string(bytes.size()) + " bytes to rank " +
                                            std::to_string(worldRank(to)) + " is larger than MPI's " +
                                            std::to_string(kMaxMessageBytes) + "-byte limit (a smaller frame?)");
    }
    reap();
    Pending& p = sends_.emplace_back();
    p.header.resize(kHeader);
    detail::writeMessageHeader(std::span<uint8_t, kHeader>(p.header.data(), kHeader), tag, frame_, bytes.size());
    p.payload = std::move(bytes);
    check(MPI_Isend(p.header.data(), int(kHeader), MPI_BYTE, to, tag, comm_, &p.requests[0]), "MPI_Isend");
    check(MPI_Isend(p.payload.data(), int(p.payload.size()), MPI_BYTE, to, tag, comm_, &p.requests[1]), "MPI_Isend");
    counters_->add(worldRank(rank_), worldRank(to), p.payload.size());
  }

  void recv(int from, int tag, std::span<uint8_t> into) override {
    receive(from, tag, [&](uint64_t size) {
      if (size != into.size())
        fail(from, tag,
             "a " + std::to_string(size) + "-byte message where " + std::to_string(into.size()) + " were expected");
      return into;
    });
  }

  std::vector<uint8_t> recvMessage(int from, int tag) override {
    std::vector<uint8_t> bytes;
    receive(from, tag, [&](uint64_t size) {
      bytes.resize(size);
      return std::span<uint8_t>(bytes);
    });
    return bytes;
  }

  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override {
    struct Receive final : PendingReceive {
      MpiTransport* self;
      int from, tag;
      std::span<uint8_t> into;
      std::array<uint8_t, kHeader + kInlineBytes> message;  // the header, and an inline payload
      MPI_Request requests[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};
      bool done = false;
      ~Receive() override {
        if (done) return;
        // Never waited for (or the wait threw): withdraw the receives before their buffers go.
        for (MPI_Request& r : requests) {
          if (r == MPI_REQUEST_NULL) continue;
          int finished = 0;
          MPI_Test(&r, &finished, MPI_STATUS_IGNORE);
          if (!finished) {
            MPI_Cancel(&r);
            MPI_Wait(&r, MPI_STATUS_IGNORE);
          }
        }
      }
      void wait() override {
        MPI_Status status[2];
        pollUntil(*self->failures_, self->worldRank(from), [&] {
          int finished = 0;
          check(MPI_Testall(2, requests, &finished, status), "MPI_Testall");
          return finished != 0;
        });
        done = true;
        int count = 0, payload = 0;
        MPI_Get_count(&status[0], MPI_BYTE, &count);
        if (count < int(kHeader)) self->fail(from, tag, "a message shorter than its header");
        const uint64_t size = self->checkHeader({message.data(), kHeader}, from, tag);
        const bool inlined = into.size() <= kInlineBytes;
        if (inlined) payload = count - int(kHeader);
        if (!inlined) MPI_Get_count(&status[1], MPI_BYTE, &payload);
        if (size != into.size() || uint64_t(std::max(payload, 0)) != into.size())
          self->fail(from, tag, "a message of the wrong size");
        if (inlined && !into.empty()) std::memcpy(into.data(), message.data() + kHeader, into.size());
      }
    };
    auto r = std::make_unique<Receive>();
    r->self = this;
    r->from = from;
    r->tag = tag;
    r->into = into;
    check(MPI_Irecv(r->message.data(), int(r->message.size()), MPI_BYTE, from, tag, comm_, &r->requests[0]),
          "MPI_Irecv");
    if (into.size() > kInlineBytes)
      check(MPI_Irecv(into.data(), int(into.size()), MPI_BYTE, from, tag, comm_, &r->requests[1]), "MPI_Irecv");
    return r;
  }

  int waitForFirst(std::span<const int> from, int tag) override {
    if (from.empty()) throw Error(ErrorCode::InvalidArgument, "waitForFirst: no rank to wait for");
    int first = -1;
    pollUntil(*failures_, worldRank(from.front()), [&] {  // a silent rank is named as recv names it
      for (const int r : from) {
        int arrived = 0;
        check(MPI_Iprobe(r, tag, comm_, &arrived, MPI_STATUS_IGNORE), "MPI_Iprobe");
        if (arrived) {
          first = r;
          return true;
        }
      }
      return false;
    });
    return first;
  }

  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override {
    int index = -1;
    for (size_t i = 0; i < members.size(); ++i)
      if (members[i] == rank_) index = static_cast<int>(i);
    MPI_Comm sub = MPI_COMM_NULL;
    check(MPI_Comm_split(comm_, index >= 0 ? 0 : MPI_UNDEFINED, index, &sub), "MPI_Comm_split");
    if (sub == MPI_COMM_NULL) return nullptr;
    auto t = std::make_unique<MpiTransport>(sub, true, counters_, failures_);
    t->frame_ = frame_;
    return t;
  }

  void announceFailure(const std::string& what) override { failures_->announce(what); }
  void setReceiveTimeout(double seconds) override { failures_->receiveTimeoutS = std::max(seconds, 0.0); }

 private:
  struct Pending {
    std::vector<uint8_t> header, payload;  // alive until both sends complete
    MPI_Request requests[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};
  };

  // Waits for a matching message to be there (MPI_Probe would busy-poll a core).
  void probe(int from, int tag, MPI_Status& status) {
    pollUntil(*failures_, worldRank(from), [&] {
      int arrived = 0;
      check(MPI_Iprobe(from, tag, comm_, &arrived, &status), "MPI_Iprobe");
      return arrived != 0;
    });
  }

  void sendInline(int to, int tag, std::span<const uint8_t> bytes) {
    reap();
    Pending& p = sends_.emplace_back();
    p.header.resize(kHeader + bytes.size());
    detail::writeMessageHeader(std::span<uint8_t, kHeader>(p.header.data(), kHeader), tag, frame_, bytes.size());
    if (!bytes.empty()) std::memcpy(p.header.data() + kHeader, bytes.data(), bytes.size());
    check(MPI_Isend(p.header.data(), int(p.header.size()), MPI_BYTE, to, tag, comm_, &p.requests[0]), "MPI_Isend");
    counters_->add(worldRank(rank_), worldRank(to), bytes.size());
  }

  // Receives the next message from `from`; destination(size) says where its checked
  // payload goes. A payload's real size is known before anything is allocated for it.
  template <typename Destination>
  void receive(int from, int tag, Destination destination) {
    MPI_Status status;
    probe(from, tag, status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    if (count < int(kHeader)) fail(from, tag, "a message shorter than its header");
    if (count > int(kHeader)) {  // the payload inline
      if (count > int(kHeader + kInlineBytes))
        fail(from, tag, "an inline payload of " + std::to_string(count - int(kHeader)) + " bytes");
      std::array<uint8_t, kHeader + kInlineBytes> message;
      check(MPI_Recv(message.data(), count, MPI_BYTE, from, tag, comm_, &status), "MPI_Recv");
      const uint64_t size = checkHeader({message.data(), kHeader}, from, tag);
      if (size != uint64_t(count) - kHeader)
        fail(from, tag, "a header of " + std::to_string(size) + " bytes over an inline payload");
      const std::span<uint8_t> into = destination(size);
      std::memcpy(into.data(), message.data() + kHeader, size);
      return;
    }
    std::array<uint8_t, kHeader> header;
    check(MPI_Recv(header.data(), int(kHeader), MPI_BYTE, from, tag, comm_, &status), "MPI_Recv");
    const uint64_t size = checkHeader(header, from, tag);
    if (size == 0) {
      destination(0);
      return;
    }
    if (size <= kInlineBytes)
      fail(from, tag, "a header of " + std::to_string(size) + " bytes without its inline payload");
    probe(from, tag, status);
    MPI_Get_count(&status, MPI_BYTE, &count);
    if (uint64_t(std::max(count, 0)) != size)
      fail(from, tag, "a payload of " + std::to_string(count) + " bytes under a header of " + std::to_string(size));
    receivePayload(from, tag, destination(size));
  }

  uint64_t checkHeader(std::span<const uint8_t> header, int from, int tag) const {
    uint64_t size = 0;
    if (const auto problem = detail::messageHeaderProblem(header, tag, frame_, size)) fail(from, tag, *problem);
    return size;
  }

  // The payload after its header, straight into `into` (its size already checked).
  void receivePayload(int from, int tag, std::span<uint8_t> into) {
    if (into.empty()) return;
    MPI_Request request = MPI_REQUEST_NULL;
    check(MPI_Irecv(into.data(), int(into.size()), MPI_BYTE, from, tag, comm_, &request), "MPI_Irecv");
    MPI_Status status;
    try {
      pollUntil(*failures_, worldRank(from), [&] {
        int finished = 0;
        check(MPI_Test(&request, &finished, &status), "MPI_Test");
        return finished != 0;
      });
    } catch (...) {
      MPI_Cancel(&request);  // into may go away
      MPI_Wait(&request, MPI_STATUS_IGNORE);
      throw;
    }
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    if (uint64_t(std::max(count, 0)) != into.size()) fail(from, tag, "a payload of the wrong size");
  }

  void reap() {
    for (auto it = sends_.begin(); it != sends_.end();) {
      int done = 0;
      MPI_Testall(2, it->requests, &done, MPI_STATUSES_IGNORE);
      it = done ? sends_.erase(it) : std::next(it);
    }
  }

  [[noreturn]] void fail(int from, int tag, const std::string& what) const {
    throw Error(ErrorCode::Transport, "rank " + std::to_string(worldRank(rank_)) + " got " + what + " from rank " +
                                          std::to_string(worldRank(from)) + " (kind " + std::to_string(tag) + ")");
  }

  MPI_Comm comm_;
  bool owned_;
  std::shared_ptr<LinkCounters> counters_;
  std::shared_ptr<FailureChannel> failures_;
  int rank_ = 0, size_ = 1;
  std::vector<int> world_;
  uint32_t frame_ = 0;
  std::list<Pending> sends_;
};

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) : unfinished_(std::make_shared<Unfinished>()) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);  // failures become sb::Error
}

MpiSession::~MpiSession() { MPI_Finalize(); }  // then unfinished_ goes: MPI reads no buffer after MPI_Finalize

std::unique_ptr<Transport> MpiSession::world() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return std::make_unique<MpiTransport>(MPI_COMM_WORLD, false, std::make_shared<LinkCounters>(size),
                                        std::make_shared<FailureChannel>(unfinished_));
}

void MpiSession::abort(int code) {
  // Peers that got this rank's failure notice print their own message within a few
  // milliseconds of it; half a second lets them before MPI_Abort ends them all.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

bool MpiSession::allSucceeded(bool ok) {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all == 1;
}

void setMpiFrameId(Transport& transport, uint32_t frame) { transport.setFrameId(frame); }

}  // namespace sb
