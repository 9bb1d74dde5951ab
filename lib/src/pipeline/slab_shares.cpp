#include "pipeline/slab_shares.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sortboth/error.hpp"

namespace sb {

SlabShares::SlabShares(uint32_t nodes) : shares_(nodes, 1.0) {
  if (nodes == 0) throw Error(ErrorCode::InvalidArgument, "slab shares: a cluster needs at least one node");
}

std::vector<float> SlabShares::weights(const std::vector<float>& capability) const {
  if (capability.size() != shares_.size()) {
    throw Error(ErrorCode::InvalidArgument, "slab shares: " + std::to_string(capability.size()) + " capabilities for " +
                                                std::to_string(shares_.size()) + " nodes");
  }
  std::vector<float> out(capability.size());
  for (size_t j = 0; j < out.size(); ++j) out[j] = capability[j] * static_cast<float>(shares_[j]);
  return out;
}

void SlabShares::learn(const std::vector<double>& renderMs, double gain) {
  if (renderMs.size() != shares_.size()) {
    throw Error(ErrorCode::InvalidArgument, "slab shares: " + std::to_string(renderMs.size()) + " times for " +
                                                std::to_string(shares_.size()) + " nodes");
  }
  double sum = 0;
  size_t timed = 0;
  for (double t : renderMs) {
    if (!std::isfinite(t) || t < 0)
      throw Error(ErrorCode::InvalidArgument, "slab shares: a negative or non-finite render time");
    if (t > 0) {
      sum += t;
      ++timed;
    }
  }
  if (timed < 2) return;
  const double mean = sum / double(timed);
  for (size_t j = 0; j < shares_.size(); ++j)
    if (renderMs[j] > 0) shares_[j] *= std::pow(mean / renderMs[j], gain);
  double shareSum = 0;
  for (double s : shares_) shareSum += s;
  for (double& s : shares_) s = std::clamp(s * double(shares_.size()) / shareSum, 0.25, 4.0);
}

}  // namespace sb
