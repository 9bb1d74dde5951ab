// HeadRole: the slab split plus the slab shares it learns (docs/partitioning.md).
#include "pipeline/head_role.hpp"

#include "sortboth/error.hpp"

namespace sb::detail {

HeadRole::HeadRole(std::vector<float> capability, PipelineMode mode, bool renderFeedback,
                   std::vector<GroupRange> owners)
    : capability_(std::move(capability)),
      mode_(mode),
      owners_(std::move(owners)),
      learns_(renderFeedback && capability_.size() > 1 && owners_.empty()),
      shares_(static_cast<uint32_t>(capability_.size())) {}

std::vector<SlabAssignment> HeadRole::split(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                            const TileAssignment& tile) const {
  if (!owners_.empty()) return splitTileByOwner(tile, owners_);
  return splitTile(scene, camera, width, height, tile, learns_ ? shares_.weights(capability_) : capability_, mode_);
}

void HeadRole::learn(const std::vector<double>& renderMs, const std::vector<uint64_t>& trianglesDrawn) {
  if (!learns_) return;
  if (renderMs.size() != capability_.size() || trianglesDrawn.size() != capability_.size()) {
    throw Error(ErrorCode::Internal, "head: one render time per node expected");
  }
  // A node that drew nothing (an empty slab) teaches nothing: its time is only clear and readback.
  std::vector<double> times(renderMs.size(), 0.0);
  for (size_t j = 0; j < times.size(); ++j) times[j] = trianglesDrawn[j] > 0 ? renderMs[j] : 0.0;
  shares_.learn(times);
}

}  // namespace sb::detail
