// ClientRole: DPBP plus the screen cost map it learns (docs/partitioning.md).
#include "pipeline/client_role.hpp"

#include <numeric>

#include "sortboth/error.hpp"

namespace sb::detail {

ClientRole::ClientRole(const Scene& scene, const ClusterLayout& layout, const std::vector<float>& capability, bool renderFeedback,
                       ComputeDevice dpbpDevice, VulkanDevice* device, PartitionOptions options)
    : scene_(scene),
      layout_(layout),
      nodeCapability_(capability),
      feedback_(renderFeedback),
      options_(options),
      dpbp_(makeDpbpPartitioner(dpbpDevice, device)) {
  if (nodeCapability_.size() != layout_.nodes()) throw Error(ErrorCode::Internal, "client: one capability per node expected");
  for (uint32_t k = 0; k < layout_.clusters(); ++k) {
    const auto first = nodeCapability_.begin() + layout_.firstNode(k);
    clusterCapability_.push_back(std::accumulate(first, first + layout_.sizes[k], 0.0f));
  }
}

Partition ClientRole::partition(const Camera& camera, uint32_t width, uint32_t height) {
  // A map learnt at another frame size says nothing about this one.
  if (feedback_ && (!costMap_ || costMap_->frameWidth() != width || costMap_->frameHeight() != height)) costMap_.emplace(width, height);
  const PartitionRequest request{.frameWidth = width,
                                 .frameHeight = height,
                                 .camera = &camera,
                                 .scene = &scene_,
                                 .capability = clusterCapability_,
                                 .options = options_,
                                 .costMap = feedback_ && costMap_ ? &*costMap_ : nullptr};
  Partition partition = dpbp_->partition(request);
  for (const NodeWork& work : partition.nodes)
    if (work.rects.size() != 1) throw Error(ErrorCode::Internal, "client: DPBP gave a cluster other than one tile");
  return partition;
}

TileAssignment ClientRole::assignment(const Partition& partition, uint32_t cluster) {
  const NodeWork& work = partition.nodes.at(cluster);
  return {work.rects.at(0), work.groups};
}

void ClientRole::learn(const Partition& partition, const std::vector<double>& nodeRenderMs) {
  if (!feedback_ || !costMap_) return;
  if (nodeRenderMs.size() != layout_.nodes()) throw Error(ErrorCode::Internal, "client: one render time per node expected");
  // Each cluster's render work at reference speed against the cost DPBP gave it.
  std::vector<double> work(layout_.clusters(), 0.0);
  for (uint32_t j = 0; j < layout_.nodes(); ++j) work[layout_.clusterOf(j)] += nodeRenderMs[j] * nodeCapability_[j];
  costMap_->learn(partition, work);
}

}  // namespace sb::detail
