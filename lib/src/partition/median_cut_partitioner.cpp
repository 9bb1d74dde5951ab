// median-cut (Whelan): cut where the weighted unit centres split at the target ratio.
#include <algorithm>

#include "partition/bisection.hpp"

namespace sb::detail {
namespace {

class MedianCutPartitioner final : public BisectionPartitioner {
 public:
  const char* name() const override { return "median-cut"; }

 protected:
  uint32_t chooseCut(const CutProblem& p, const std::vector<ScreenInterval>& intervals) override {
    std::vector<std::pair<uint32_t, uint64_t>> centres;  // (2 x centre, weight)
    uint64_t total = 0;
    for (uint32_t i : *p.items) {
      const auto [a, b] = extentAlong(intervals[i], p);
      centres.emplace_back(a + b, intervals[i].weight);
      total += intervals[i].weight;
    }
    if (total == 0) return proportionalCut(p);
    std::sort(centres.begin(), centres.end());
    const uint64_t target = total * p.leftWeight / (p.leftWeight + p.rightWeight);
    uint64_t sum = 0;
    for (const auto& [twiceCentre, weight] : centres) {
      sum += weight;
      if (sum >= target) return std::clamp(twiceCentre / 2 + 1, p.minCut, p.maxCut);
    }
    return p.maxCut;
  }
};

}  // namespace

std::unique_ptr<Partitioner> makeMedianCutPartitioner() { return std::make_unique<MedianCutPartitioner>(); }

}  // namespace sb::detail
