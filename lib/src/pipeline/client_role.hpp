#pragma once
// Phase 1 at rank 0: DPBP over the clusters' capabilities gives each cluster a tile and
// its group list; with render feedback, a ScreenCostMap learnt from the nodes' reported
// render times corrects the next frame's estimate; with response feedback, ResponseShares
// weigh the clusters by when their tiles arrive. The MPI pipeline and the virtual cluster
// both run this class.
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "pipeline/assignments.hpp"
#include "sortboth/compute_device.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/pipeline.hpp"
#include "pipeline/response_shares.hpp"
#include "sortboth/screen_cost_map.hpp"

namespace sb::detail {

class ClientRole {
 public:
  /// capability: per node of the layout. device may be null (DPBP then runs on the CPU).
  ClientRole(const Scene& scene, const ClusterLayout& layout, const std::vector<float>& capability, bool renderFeedback,
             ComputeDevice dpbpDevice, VulkanDevice* device, PartitionOptions options = pipelinePartitionOptions(),
             bool responseFeedback = false);

  /// Tiles and group lists for one frame, one per cluster.
  Partition partition(const Camera& camera, uint32_t width, uint32_t height);
  /// What the client sends cluster k's head.
  static TileAssignment assignment(const Partition& partition, uint32_t cluster);
  /// Render feedback: node j's measured render time at its own speed (a no-op when off);
  /// with response feedback also each cluster's response time (tile received at rank 0
  /// after its assignment was sent).
  void learn(const Partition& partition, const std::vector<double>& nodeRenderMs,
             const std::vector<double>& clusterResponseMs = {});
  /// The DPBP that ran last ("dpbp", "dpbp-gpu", "dpbp-auto").
  const char* partitionerName() const { return dpbp_->name(); }
  /// Render feedback on or off from the next frame; the learnt map is kept while off.
  void setFeedback(bool on) { feedback_ = on; }

 private:
  const Scene& scene_;
  ClusterLayout layout_;
  std::vector<float> nodeCapability_, clusterCapability_;
  bool feedback_;
  PartitionOptions options_;
  std::unique_ptr<Partitioner> dpbp_;
  std::optional<ResponseShares> responseShares_;  // with response feedback
  // One map per frame size seen lately (a map learnt at one size says nothing about
  // another), newest first: a live viewer alternates between moving and still sizes.
  std::deque<ScreenCostMap> costMaps_;
};

}  // namespace sb::detail
