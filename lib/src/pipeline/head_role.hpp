#pragma once
// Phase 2 at a cluster head: its tile's groups split into one depth slab (or, in the
// depth modes, one run of groups) per node by capability; with render feedback, slab
// shares learnt from the nodes' render times move the next split. The MPI pipeline and
// the virtual cluster both run this class.
#include <vector>

#include "pipeline/assignments.hpp"
#include "sortboth/pipeline.hpp"
#include "pipeline/slab_shares.hpp"

namespace sb::detail {

class HeadRole {
 public:
  /// capability: per node of this cluster. owners: with distributed data, the groups each
  /// node holds (ownedGroupRuns); the split then follows ownership and learns nothing.
  HeadRole(std::vector<float> capability, PipelineMode mode, bool renderFeedback, std::vector<GroupRange> owners = {});

  /// One assignment per node of the cluster; [0] is the head's own.
  std::vector<SlabAssignment> split(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                    const TileAssignment& tile) const;
  /// Whether learn() changes anything (render feedback on, more than one node).
  bool learns() const { return learns_; }
  /// Render feedback on or off from the next split; learnt shares are kept while off.
  void setFeedback(bool on) { learns_ = on && capability_.size() > 1 && owners_.empty(); }
  /// One frame's render times (at each node's own speed) and triangles drawn, per node.
  void learn(const std::vector<double>& renderMs, const std::vector<uint64_t>& trianglesDrawn);

 private:
  std::vector<float> capability_;
  PipelineMode mode_;
  std::vector<GroupRange> owners_;
  bool learns_;
  SlabShares shares_;
};

}  // namespace sb::detail
