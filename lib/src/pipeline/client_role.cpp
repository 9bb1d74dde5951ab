// ClientRole: DPBP plus the screen cost map it learns (docs/partitioning.md).
#include "pipeline/client_role.hpp"

#include <algorithm>
#include <numeric>

#include "sortboth/error.hpp"

namespace sb::detail {

ClientRole::ClientRole(const Scene& scene, const ClusterLayout& layout, const std::vector<float>& capability,
                       bool renderFeedback, ComputeDevice dpbpDevice, VulkanDevice* device, PartitionOptions options,
                       bool responseFeedback)
    : scene_(scene),
      layout_(layout),
      nodeCapability_(capability),
      feedback_(renderFeedback),
      options_(options),
      dpbp_(makeDpbpPartitioner(dpbpDevice, device)) {
  if (nodeCapability_.size() != layout_.nodes())
    throw Error(ErrorCode::Internal, "client: one capability per node expected");
  for (uint32_t k = 0; k < layout_.clusters(); ++k) {
    const auto first = nodeCapability_.begin() + layout_.firstNode(k);
    clusterCapability_.push_back(std::accumulate(first, first + layout_.sizes[k], 0.0f));
  }
  if (responseFeedback) responseShares_.emplace(clusterCapability_);
}

Partition ClientRole::partition(const Camera& camera, uint32_t width, uint32_t height) {
  constexpr size_t kSizesKept = 4;
  if (feedback_) {
    const auto same = std::find_if(costMaps_.begin(), costMaps_.end(), [&](const ScreenCostMap& m) {
      return m.frameWidth() == width && m.frameHeight() == height;
    });
    if (same == costMaps_.end()) {
      costMaps_.emplace_front(width, height);
      if (costMaps_.size() > kSizesKept) costMaps_.pop_back();
    } else if (same != costMaps_.begin()) {
      ScreenCostMap map = std::move(*same);
      costMaps_.erase(same);
      costMaps_.push_front(std::move(map));
    }
  }
  const PartitionRequest request{
      .frameWidth = width,
      .frameHeight = height,
      .camera = &camera,
      .scene = &scene_,
      .capability = feedback_ && responseShares_ ? responseShares_->weights() : clusterCapability_,
      .options = options_,
      .costMap = feedback_ ? &costMaps_.front() : nullptr};
  Partition partition = dpbp_->partition(request);
  for (const NodeWork& work : partition.nodes)
    if (work.rects.size() != 1) throw Error(ErrorCode::Internal, "client: DPBP gave a cluster other than one tile");
  return partition;
}

TileAssignment ClientRole::assignment(const Partition& partition, uint32_t cluster) {
  const NodeWork& work = partition.nodes.at(cluster);
  return {work.rects.at(0), work.groups};
}

void ClientRole::learn(const Partition& partition, const std::vector<double>& nodeRenderMs,
                       const std::vector<double>& clusterResponseMs) {
  if (!feedback_ || costMaps_.empty()) return;
  if (nodeRenderMs.size() != layout_.nodes())
    throw Error(ErrorCode::Internal, "client: one render time per node expected");
  // Each cluster's render work at reference speed against the cost DPBP gave it.
  std::vector<double> work(layout_.clusters(), 0.0), slowest(layout_.clusters(), 0.0);
  for (uint32_t j = 0; j < layout_.nodes(); ++j) {
    work[layout_.clusterOf(j)] += nodeRenderMs[j] * nodeCapability_[j];
    slowest[layout_.clusterOf(j)] = std::max(slowest[layout_.clusterOf(j)], nodeRenderMs[j]);
  }
  costMaps_.front().learn(partition, work);
  if (responseShares_ && !clusterResponseMs.empty()) responseShares_->learn(clusterResponseMs, slowest);
}

}  // namespace sb::detail
