#include "pipeline/response_shares.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "sortboth/error.hpp"

namespace sb {

ResponseShares::ResponseShares(std::vector<float> capability)
    : capability_(std::move(capability)), weights_(capability_), overheadMs_(capability_.size(), 0.0) {
  if (capability_.empty()) throw Error(ErrorCode::InvalidArgument, "response shares: no cluster");
  for (float c : capability_)
    if (!std::isfinite(c) || c <= 0)
      throw Error(ErrorCode::InvalidArgument, "response shares: a capability that is not positive");
}

void ResponseShares::learn(const std::vector<double>& responseMs, const std::vector<double>& renderMs) {
  const size_t n = capability_.size();
  if (responseMs.size() != n || renderMs.size() != n) {
    throw Error(ErrorCode::InvalidArgument, "response shares: " + std::to_string(responseMs.size()) +
                                                " responses and " + std::to_string(renderMs.size()) +
                                                " render times for " + std::to_string(n) + " clusters");
  }
  for (size_t k = 0; k < n; ++k) {
    for (double t : {responseMs[k], renderMs[k]})
      if (!std::isfinite(t) || t < 0)
        throw Error(ErrorCode::InvalidArgument, "response shares: a negative or non-finite time");
  }
  // All the render work at the speed of capability 1: what one such node would take.
  double work = 0;
  for (size_t k = 0; k < n; ++k) work += renderMs[k] * capability_[k];
  if (work <= 0) return;
  for (size_t k = 0; k < n; ++k) {
    const double overhead = std::max(responseMs[k] - renderMs[k], 0.0);
    overheadMs_[k] = learnt_ ? 0.5 * (overheadMs_[k] + overhead) : overhead;
  }
  learnt_ = true;

  // Water filling: a level T with overhead[k] + share[k] * work / capability[k] = T for
  // every cluster above its least share, and the frame's shares summing to 1.
  const double capabilitySum = std::accumulate(capability_.begin(), capability_.end(), 0.0);
  std::vector<bool> least(n, false);
  std::vector<double> share(n);
  for (size_t round = 0; round <= n; ++round) {
    double leastSum = 0, freeCapability = 0, freeOverhead = 0;
    for (size_t k = 0; k < n; ++k) {
      if (least[k]) {
        leastSum += kLeastShare * capability_[k] / capabilitySum;
      } else {
        freeCapability += capability_[k];
        freeOverhead += overheadMs_[k] * capability_[k];
      }
    }
    const double level = ((1 - leastSum) * work + freeOverhead) / freeCapability;
    bool changed = false;
    for (size_t k = 0; k < n; ++k) {
      const double floor = kLeastShare * capability_[k] / capabilitySum;
      share[k] = least[k] ? floor : (level - overheadMs_[k]) * capability_[k] / work;
      if (!least[k] && share[k] < floor) {
        least[k] = true;
        changed = true;
      }
    }
    if (!changed) break;
  }
  for (size_t k = 0; k < n; ++k) weights_[k] = float(share[k] * capabilitySum);
}

}  // namespace sb
