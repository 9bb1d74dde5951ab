// measureLinkSpeed: ping-pong between ranks 0 and 1 over any transport.
#include <chrono>

#include "sortboth/error.hpp"
#include "sortboth/transport.hpp"

namespace sb {

LinkSpeed measureLinkSpeed(Transport& t) {
  if (t.size() < 2) throw Error(ErrorCode::InvalidArgument, "measuring a link needs at least 2 ranks");
  if (t.rank() > 1) return {};
  constexpr int kPing = 50, kPong = 51;
  auto roundTripMs = [&](size_t bytes, int repeats) {
    std::vector<uint8_t> buffer(bytes, 1);
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) {
      if (t.rank() == 0) {
        t.send(1, kPing, buffer);
        t.recv(1, kPong, buffer);
      }
      if (t.rank() == 1) {
        t.recv(0, kPing, buffer);
        t.send(0, kPong, buffer);
      }
    }
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / repeats;
  };
  roundTripMs(8, 20);  // warm-up
  const double smallMs = roundTripMs(8, 500) / 2, largeMs = roundTripMs(4 << 20, 20) / 2;
  // A large message faster than a small one says nothing about bandwidth: report none.
  const double gbps = largeMs > smallMs ? double(4 << 20) * 8 / ((largeMs - smallMs) * 1e-3) / 1e9 : 0.0;
  return {.latencyUs = smallMs * 1e3, .gbps = gbps};
}

}  // namespace sb
