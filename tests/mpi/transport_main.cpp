// The MPI transport under mpirun (3 ranks): payloads on both sides of the inline limit
// arrive intact through send, sendOwned, recv, recvMessage and irecv, in order and in a
// subgroup; waitForFirst takes them in the order they arrive; a size mismatch is an
// sb::Error naming the sender. Prints "transport: ok" on rank 0, exits non-zero otherwise.
#include <fmt/core.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "sortboth/error.hpp"
#include "sortboth/mpi_transport.hpp"

namespace {

std::vector<uint8_t> pattern(size_t size, uint32_t seed) {
  std::vector<uint8_t> bytes(size);
  for (size_t i = 0; i < size; ++i) bytes[i] = uint8_t((i * 131 + seed * 7) >> 3);
  return bytes;
}

void expect(bool ok, const std::string& what) {
  if (!ok) throw sb::Error(sb::ErrorCode::Internal, "transport test: " + what);
}

// Sizes around the inline limit (a 4096-byte MPI message with its 24-byte header).
const std::vector<size_t> kSizes{0, 1, 4071, 4072, 4073, 4096, 65536, 1 << 20};

void roundTrips(sb::Transport& t) {
  if (t.rank() == 1) {
    for (size_t k = 0; k < kSizes.size(); ++k) {
      t.send(0, 10, pattern(kSizes[k], uint32_t(k)));
      t.sendOwned(0, 11, pattern(kSizes[k], uint32_t(k + 50)));
      t.sendOwned(0, 12, pattern(kSizes[k], uint32_t(k + 100)));
    }
    return;
  }
  if (t.rank() != 0) return;
  for (size_t k = 0; k < kSizes.size(); ++k) {
    std::vector<uint8_t> into(kSizes[k]);
    t.recv(1, 10, into);
    expect(into == pattern(kSizes[k], uint32_t(k)), "recv of " + std::to_string(kSizes[k]) + " bytes");
    expect(t.recvMessage(1, 11) == pattern(kSizes[k], uint32_t(k + 50)),
           "recvMessage of " + std::to_string(kSizes[k]) + " bytes");
    std::vector<uint8_t> later(kSizes[k]);
    t.irecv(1, 12, later)->wait();
    expect(later == pattern(kSizes[k], uint32_t(k + 100)), "irecv of " + std::to_string(kSizes[k]) + " bytes");
  }
}

void arrivalOrder(sb::Transport& t) {
  if (t.rank() == 0) {
    const std::vector<int> both{1, 2};
    const int first = t.waitForFirst(both, 20);
    expect(first == 2, "waitForFirst returned rank " + std::to_string(first) + ", not the one that sent first");
    expect(t.recvMessage(2, 20) == pattern(5000, 2), "rank 2's message");
    const uint8_t go = 1;
    t.send(1, 21, {&go, 1});
    expect(t.waitForFirst(std::vector<int>{1}, 20) == 1, "waitForFirst of one rank");
    expect(t.recvMessage(1, 20) == pattern(5000, 1), "rank 1's message");
  } else if (t.rank() == 1) {
    uint8_t go = 0;
    t.recv(0, 21, {&go, 1});  // only after rank 0 took rank 2's
    t.sendOwned(0, 20, pattern(5000, 1));
  } else {
    t.sendOwned(0, 20, pattern(5000, 2));
  }
}

void subgroupAndMismatch(sb::Transport& t) {
  std::unique_ptr<sb::Transport> pair = t.subgroup({2, 0});  // world 2 is 0 here
  if (pair) {
    if (pair->rank() == 0) pair->sendOwned(1, 30, pattern(9000, 3));
    if (pair->rank() == 1) expect(pair->recvMessage(0, 30) == pattern(9000, 3), "a subgroup's message");
  }
  if (t.rank() == 1) t.send(0, 31, pattern(3000, 4));  // inline: a refused one leaves nothing behind
  if (t.rank() == 0) {
    std::vector<uint8_t> wrong(2999);
    try {
      t.recv(1, 31, wrong);
      expect(false, "a 3000-byte message into 2999 bytes was accepted");
    } catch (const sb::Error& e) {
      expect(std::string(e.what()).find("from rank 1") != std::string::npos,
             std::string("the error names no sender: ") + e.what());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  sb::MpiSession mpi(argc, argv);
  std::unique_ptr<sb::Transport> world = mpi.world();
  bool ok = true;
  try {
    expect(world->size() == 3, "run with 3 ranks");
    world->setReceiveTimeout(20);
    roundTrips(*world);
    arrivalOrder(*world);
    subgroupAndMismatch(*world);
  } catch (const std::exception& e) {
    fmt::print(stderr, "rank {}: {}\n", world->rank(), e.what());
    ok = false;
  }
  ok = mpi.allSucceeded(ok);
  if (ok && world->rank() == 0) fmt::print("transport: ok\n");
  return ok ? 0 : 1;
}
