// The partition-rate tree (§4.2.5): minimum height for any n, split ratios from weights.
#include <cmath>
#include <string>

#include "sortboth/error.hpp"
#include "partition/partition_rate_tree.hpp"

namespace sb {
namespace {

int32_t build(std::vector<RateTreeNode>& nodes, const std::vector<float>& weights, uint32_t first, uint32_t count) {
  const auto index = static_cast<int32_t>(nodes.size());
  nodes.push_back({first, count, {-1, -1}, 0.0});
  for (uint32_t i = first; i < first + count; ++i) nodes[static_cast<size_t>(index)].weight += weights[i];
  if (count > 1) {
    const uint32_t left = count / 2;  // halves differ by at most one leaf: minimum height
    const int32_t a = build(nodes, weights, first, left);
    const int32_t b = build(nodes, weights, first + left, count - left);
    nodes[static_cast<size_t>(index)].children[0] = a;
    nodes[static_cast<size_t>(index)].children[1] = b;
  }
  return index;
}

}  // namespace

void checkNodeWeights(const std::vector<float>& weights) {
  if (weights.empty()) throw Error(ErrorCode::InvalidArgument, "the partition needs at least one node");
  for (float w : weights) {
    if (!(w > 0.0f) || !std::isfinite(w)) {
      throw Error(ErrorCode::InvalidArgument, "node capabilities must be positive numbers, got " + std::to_string(w));
    }
  }
}

std::vector<RateTreeNode> buildPartitionRateTree(const std::vector<float>& weights) {
  checkNodeWeights(weights);
  std::vector<RateTreeNode> nodes;
  nodes.reserve(2 * weights.size());
  build(nodes, weights, 0, static_cast<uint32_t>(weights.size()));
  return nodes;
}

}  // namespace sb
