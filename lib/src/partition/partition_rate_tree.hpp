#pragma once
// The partition-rate tree (§4.2.5) that DPBP, the bisection baselines and the depth slabs
// split their nodes' shares over.
#include <cstdint>
#include <vector>

namespace sb {

/// A minimum-height binary tree over n leaves; each inner node splits its leaves
/// [first, first + count) as floor(count/2) : the rest, with split ratio
/// weight(left) : weight(right).
struct RateTreeNode {
  uint32_t firstLeaf = 0;
  uint32_t leafCount = 1;
  int32_t children[2] = {-1, -1};
  double weight = 0;  ///< sum of the leaves' capabilities
};

/// Throws sb::Error(InvalidArgument) unless there is at least one weight and every weight
/// is finite and positive.
void checkNodeWeights(const std::vector<float>& weights);

/// The tree over the nodes' weights (checked by checkNodeWeights first).
std::vector<RateTreeNode> buildPartitionRateTree(const std::vector<float>& weights);

}  // namespace sb
