#include "partition/dpbp_cut.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace sb::detail {

uint32_t dpbpCut(const CutProblem& p, const std::vector<ScreenInterval>& intervals, const std::vector<uint32_t>& items,
                 DpbpCutScratch& scratch) {
  // start[x]: weight of units whose first column is x; end[x]: whose last column is x.
  std::vector<uint64_t>& start = scratch.start;
  std::vector<uint64_t>& end = scratch.end;
  start.assign(p.length, 0);
  end.assign(p.length, 0);
  for (uint32_t i : items) {
    const auto [a, b] = extentAlong(intervals[i], p);
    start[a] += intervals[i].weight;
    end[b] += intervals[i].weight;
  }
  // L(c) = sum start[0..c-1] touches the left child [0, c); R(c) = sum end[c..] the right.
  std::vector<uint64_t>& right = scratch.right;
  right.assign(p.length + 1, 0);
  for (uint32_t x = p.length; x-- > 0;) right[x] = right[x + 1] + end[x];
  uint64_t left = 0;
  for (uint32_t x = 0; x < p.minCut; ++x) left += start[x];
  const uint32_t proportional = proportionalCut(p);
  uint32_t best = p.minCut;
  uint64_t bestError = UINT64_MAX, bestDistance = UINT64_MAX;
  for (uint32_t c = p.minCut; c <= p.maxCut; ++c) {
    if (c > p.minCut) left += start[c - 1];
    const int64_t diff = static_cast<int64_t>(left * p.rightWeight) - static_cast<int64_t>(right[c] * p.leftWeight);
    const auto error = static_cast<uint64_t>(std::llabs(diff));
    const auto distance = static_cast<uint64_t>(std::abs(static_cast<int64_t>(c) - static_cast<int64_t>(proportional)));
    if (error < bestError || (error == bestError && distance < bestDistance)) {
      best = c;
      bestError = error;
      bestDistance = distance;
    }
  }
  return best;
}

}  // namespace sb::detail
