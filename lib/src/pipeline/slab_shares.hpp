#pragma once
// sb::SlabShares: how much of its cluster's tile each node's depth slab should get, learned
// from measured render times. The slab split balances estimated triangles per capability,
// but slabs cost different amounts per triangle (the front one shades the visible surface,
// deep ones shade their own front surfaces, a boundary cuts groups that are drawn twice);
// over coherent frames the times a cluster's nodes took say which way to move each share.
#include <cstdint>
#include <vector>

namespace sb {

/// One cluster's slab shares, all 1 at first.
class SlabShares {
 public:
  /// Throws sb::Error(InvalidArgument) for nodes == 0.
  explicit SlabShares(uint32_t nodes);

  /// The weights to split the next tile by: capability[j] * share[j]. Throws
  /// sb::Error(InvalidArgument) when the sizes differ.
  std::vector<float> weights(const std::vector<float>& capability) const;

  /// Learns from one frame: node j's render took renderMs[j] at its own speed (capability
  /// already taken out). A node slower than the cluster's mean gets a smaller share next
  /// frame, by (mean / its time)^gain; shares are scaled back to a mean of 1, then kept in [1/4, 4]. Nodes
  /// that drew nothing (0 ms) teach nothing. Throws sb::Error(InvalidArgument) for a wrong
  /// size or a negative or non-finite time.
  void learn(const std::vector<double>& renderMs, double gain = 0.5);

  const std::vector<double>& shares() const { return shares_; }

 private:
  std::vector<double> shares_;
};

}  // namespace sb
