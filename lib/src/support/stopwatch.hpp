#pragma once
// Wall-clock timing for stats and timings: milliseconds since a point, and a lap timer.
#include <chrono>

namespace sb::detail {

/// Milliseconds from start to now (steady clock).
inline double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

/// Lap timer for the loaders' LoadTimings.
class Stopwatch {
 public:
  /// Milliseconds since construction or the previous lap.
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace sb::detail
