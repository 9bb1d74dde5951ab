#pragma once
// The statistics the library reports and decides by, one definition each.
#include <algorithm>
#include <limits>
#include <span>
#include <vector>

namespace sb::detail {

/// The upper of the two middle values (the middle one for an odd count); 0 when empty.
inline double median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// The dissertation's load imbalance, (max - min) * n / sum of loads[j] / capability[j]
/// (capability empty: all 1): 0 when balanced, 0 for no load.
inline double loadImbalance(std::span<const double> loads, std::span<const float> capability = {}) {
  double lo = std::numeric_limits<double>::max(), hi = 0, sum = 0;
  for (size_t j = 0; j < loads.size(); ++j) {
    const double v = capability.empty() ? loads[j] : loads[j] / capability[j];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  return sum > 0 ? (hi - lo) * double(loads.size()) / sum : 0.0;
}

}  // namespace sb::detail
