// NodeRole: one node's render and composite (docs/architecture.md, phase 2).
#include "pipeline/node_role.hpp"

#include "pipeline/owner_overlay.hpp"

namespace sb::detail {

RenderRequest slabRenderRequest(uint32_t width, uint32_t height, const SlabAssignment& slab, PipelineMode mode) {
  return {.frameWidth = width,
          .frameHeight = height,
          .tile = slab.tile,
          .slab = slab.slab,
          .readDepth = usesDepthCompositing(mode),
          .groups = slab.groups};
}

CompositeJob layerCompositeJob(const Image& layer, PipelineMode mode, bool sparse, bool balanceRows,
                               LayerMerger* merger) {
  return {.layer = &layer,
          .mode = usesDepthCompositing(mode) ? CompositeMode::Depth : CompositeMode::Over,
          .gatherRank = 0,
          .sparse = sparse,
          .balanceRows = balanceRows,
          .merger = merger};
}

NodeOutput NodeRole::run(Transport& cluster, const Camera& camera, uint32_t width, uint32_t height,
                         const SlabAssignment& slab, bool overlay, LayerMerger* merger) {
  const Image layer = renderer_.render(camera, slabRenderRequest(width, height, slab, mode_));
  NodeOutput out;
  out.report.renderMs = renderer_.lastStats().totalMs;
  out.report.trianglesDrawn = renderer_.lastStats().trianglesDrawn;
  const int me = cluster.worldRank(cluster.rank());
  const uint64_t sentBefore = cluster.counters().sentBy(me);
  const CompositeJob job = layerCompositeJob(layer, mode_, sparse_, balanceRows_ && sparse_, merger);
  CompositeResult result = schedule_.run(cluster, job);
  out.report.compositeMs = result.compositeMs + result.gatherMs;
  out.report.bytesInCluster = cluster.counters().sentBy(me) - sentBefore;
  if (result.image) out.tile = std::move(*result.image);
  if (overlay) {  // the same schedule over the owner layers tells which node made each pixel
    Image ids = ownerLayer(layer, node_);
    if (usesDepthCompositing(mode_)) ids.depth() = layer.depth();
    const CompositeJob idJob{.layer = &ids, .mode = job.mode, .gatherRank = 0};
    CompositeResult owners = schedule_.run(cluster, idJob);
    if (owners.image) out.overlay = std::move(*owners.image);
  }
  return out;
}

}  // namespace sb::detail
