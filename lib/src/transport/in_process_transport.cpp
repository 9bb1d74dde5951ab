// The in-process network: one thread per rank, a mailbox per (context, from, to, tag).
// Used by unit tests and by anything that wants the distributed code paths without MPI.
#include <chrono>
#include <condition_variable>
#include <algorithm>
#include <deque>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <tuple>

#include "sortboth/error.hpp"
#include "sortboth/transport.hpp"

namespace sb {

uint64_t LinkCounters::sentBy(int from) const {
  std::lock_guard lock(mutex_);
  uint64_t sum = 0;
  for (int to = 0; to < size_; ++to) sum += bytes_[size_t(from) * size_t(size_) + size_t(to)];
  return sum;
}

uint64_t LinkCounters::total() const {
  std::lock_guard lock(mutex_);
  uint64_t sum = 0;
  for (uint64_t b : bytes_) sum += b;
  return sum;
}

namespace {

using MailboxKey = std::tuple<uint64_t, int, int, int>;  // context, world from, world to, tag

// Shared by all ranks of one runInProcess call.
class Network {
 public:
  explicit Network(int size, LinkCounters& counters)
      : size_(size),
        counters_(counters),
        arrived_(size_t(std::max(size, 0))),
        timeoutS_(size_t(std::max(size, 0)), 0.0) {}

  void post(const MailboxKey& key, std::vector<uint8_t> bytes) {
    counters_.add(std::get<1>(key), std::get<2>(key), bytes.size());
    {
      std::lock_guard lock(mutex_);
      boxes_[key].push_back(std::move(bytes));
    }
    // Only the receiver's thread waits for it: waking every rank on every message cost each
    // of 64 ranks thousands of wake-ups per frame, which the virtual cluster then timed
    // as compositing work.
    arrived_[size_t(std::get<2>(key))].notify_all();
  }

  std::vector<uint8_t> take(const MailboxKey& key) {
    std::unique_lock lock(mutex_);
    waitUntil(lock, std::get<1>(key), std::get<2>(key), [&] { return boxes_.count(key) && !boxes_[key].empty(); });
    std::vector<uint8_t> bytes = std::move(boxes_[key].front());
    boxes_[key].pop_front();
    return bytes;
  }

  // The first of keys whose mailbox has a message (waiting as take does).
  size_t waitForAny(const std::vector<MailboxKey>& keys) {
    std::unique_lock lock(mutex_);
    size_t found = 0;
    waitUntil(lock, std::get<1>(keys.front()), std::get<2>(keys.front()), [&] {
      for (found = 0; found < keys.size(); ++found)
        if (const auto box = boxes_.find(keys[found]); box != boxes_.end() && !box->second.empty()) return true;
      return false;
    });
    return found;
  }

  // Wakes every waiting rank when one fails, so no rank hangs on a message that never
  // comes; the first failure's words are what every rank reports.
  void fail(int worldRank, const std::string& what) {
    {
      std::lock_guard lock(mutex_);
      if (failure_) return;
      failure_ = "rank " + std::to_string(worldRank) + " failed: " + what;
    }
    for (std::condition_variable& c : arrived_) c.notify_all();
  }

  int size() const { return size_; }
  LinkCounters& counters() { return counters_; }
  void setTimeout(int worldRank, double seconds) {
    std::lock_guard lock(mutex_);
    timeoutS_[size_t(worldRank)] = std::max(seconds, 0.0);
  }

 private:
  // Waits (lock held) until there() or a failure; with a receive timeout on `to`, a silent
  // `from` is named. A failure wins over a message that is there: its frame is lost anyway.
  template <typename There>
  void waitUntil(std::unique_lock<std::mutex>& lock, int from, int to, There there) {
    const auto ready = [&] { return failure_.has_value() || there(); };
    std::condition_variable& arrived = arrived_[size_t(to)];
    const double timeoutS = timeoutS_[size_t(to)];
    if (timeoutS <= 0) {
      arrived.wait(lock, ready);
    } else if (!arrived.wait_for(lock, std::chrono::duration<double>(timeoutS), ready)) {
      throw Error(ErrorCode::Transport, "rank " + std::to_string(from) + " did not answer rank " + std::to_string(to) +
                                            " within " + std::to_string(int(timeoutS)) +
                                            " s (stopped, stuck or cut off?)");
    }
    if (failure_) throw Error(ErrorCode::Transport, *failure_);
  }

  int size_;
  LinkCounters& counters_;
  std::mutex mutex_;
  std::vector<std::condition_variable> arrived_;  // per world rank: its messages
  std::map<MailboxKey, std::deque<std::vector<uint8_t>>> boxes_;
  std::optional<std::string> failure_;
  std::vector<double> timeoutS_;  // per world rank: how long its receives wait (0 = forever)
};

class InProcessTransport final : public Transport {
 public:
  InProcessTransport(Network& network, std::vector<int> worldRanks, int rank, uint64_t context)
      : network_(network), world_(std::move(worldRanks)), rank_(rank), context_(context) {}

  int rank() const override { return rank_; }
  int size() const override { return static_cast<int>(world_.size()); }
  int worldRank(int r) const override { return world_.at(static_cast<size_t>(r)); }

  void send(int to, int tag, std::span<const uint8_t> bytes) override {
    check(to);
    network_.post({context_, world_[size_t(rank_)], world_[size_t(to)], tag},
                  std::vector<uint8_t>(bytes.begin(), bytes.end()));
  }

  void recv(int from, int tag, std::span<uint8_t> into) override {
    check(from);
    const std::vector<uint8_t> bytes = network_.take({context_, world_[size_t(from)], world_[size_t(rank_)], tag});
    if (bytes.size() != into.size()) {
      throw Error(ErrorCode::InvalidArgument, "rank " + std::to_string(worldRank(rank_)) + " expected " +
                                                  std::to_string(into.size()) + " bytes from rank " +
                                                  std::to_string(worldRank(from)) + " (tag " + std::to_string(tag) +
                                                  "), got " + std::to_string(bytes.size()));
    }
    std::copy(bytes.begin(), bytes.end(), into.begin());
  }

  std::vector<uint8_t> recvMessage(int from, int tag) override {
    check(from);
    return network_.take({context_, world_[size_t(from)], world_[size_t(rank_)], tag});
  }

  int waitForFirst(std::span<const int> from, int tag) override {
    if (from.empty()) throw Error(ErrorCode::InvalidArgument, "waitForFirst: no rank to wait for");
    std::vector<MailboxKey> keys;
    for (const int r : from) {
      check(r);
      keys.emplace_back(context_, world_[size_t(r)], world_[size_t(rank_)], tag);
    }
    return from[network_.waitForAny(keys)];
  }

  std::unique_ptr<PendingReceive> irecv(int from, int tag, std::span<uint8_t> into) override {
    struct Pending final : PendingReceive {
      InProcessTransport* self;
      int from, tag;
      std::span<uint8_t> into;
      void wait() override { self->recv(from, tag, into); }
    };
    check(from);
    auto pending = std::make_unique<Pending>();
    pending->self = this;
    pending->from = from;
    pending->tag = tag;
    pending->into = into;
    return pending;
  }

  std::unique_ptr<Transport> subgroup(const std::vector<int>& members) override {
    uint64_t context = context_ * 1099511628211ULL + 0x9e3779b97f4a7c15ULL;
    std::vector<int> world;
    int mine = -1;
    for (size_t i = 0; i < members.size(); ++i) {
      check(members[i]);
      context = (context ^ uint64_t(members[i] + 1)) * 1099511628211ULL;
      world.push_back(world_[size_t(members[i])]);
      if (members[i] == rank_) mine = static_cast<int>(i);
    }
    if (mine < 0) return nullptr;
    return std::make_unique<InProcessTransport>(network_, std::move(world), mine, context);
  }

  LinkCounters& counters() override { return network_.counters(); }
  void announceFailure(const std::string& what) override { network_.fail(world_[size_t(rank_)], what); }
  void setReceiveTimeout(double seconds) override { network_.setTimeout(world_[size_t(rank_)], seconds); }

 private:
  void check(int r) const {
    if (r < 0 || r >= size())
      throw Error(ErrorCode::InvalidArgument, "rank " + std::to_string(r) + " is not in this group");
  }

  Network& network_;
  std::vector<int> world_;
  int rank_;
  uint64_t context_;
};

}  // namespace

void runInProcess(int ranks, const std::function<void(Transport&)>& fn, LinkCounters* counters) {
  if (ranks < 1) throw Error(ErrorCode::InvalidArgument, "runInProcess needs at least one rank");
  if (counters && counters->worldSize() != ranks) {
    throw Error(ErrorCode::InvalidArgument, "runInProcess: the counters are sized for " +
                                                std::to_string(counters->worldSize()) + " ranks, not " +
                                                std::to_string(ranks));
  }
  LinkCounters local(ranks);
  LinkCounters& used = counters ? *counters : local;
  Network network(ranks, used);
  std::vector<int> world(static_cast<size_t>(ranks));
  for (int r = 0; r < ranks; ++r) world[size_t(r)] = r;
  std::mutex errorMutex;
  std::exception_ptr firstError;  // the cause; ranks woken by it fail afterwards
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      try {
        InProcessTransport transport(network, world, r, 1);
        fn(transport);
      } catch (const std::exception& e) {
        {
          std::lock_guard lock(errorMutex);
          if (!firstError) firstError = std::current_exception();
        }
        network.fail(r, e.what());
      } catch (...) {
        {
          std::lock_guard lock(errorMutex);
          if (!firstError) firstError = std::current_exception();
        }
        network.fail(r, "an exception that is not a std::exception");
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (firstError) std::rethrow_exception(firstError);
}

}  // namespace sb
