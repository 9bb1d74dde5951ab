#pragma once
// Phase 2 at a render node: render its slab of the tile, composite the cluster's layers
// with the schedule (and, when asked, the owner layers of the overlay), and say what it
// cost. The MPI pipeline runs run(); the virtual cluster, which renders its nodes one at
// a time, builds the same render request and compositing job from the two helpers.
#include <cstdint>
#include <optional>

#include "sortboth/composite.hpp"
#include "sortboth/frame_stats.hpp"
#include "pipeline/assignments.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/renderer.hpp"

namespace sb::detail {

/// The render request of one node's slab assignment.
RenderRequest slabRenderRequest(uint32_t width, uint32_t height, const SlabAssignment& slab, PipelineMode mode);
/// The compositing job of one node's layer (gathered at the head, cluster rank 0).
CompositeJob layerCompositeJob(const Image& layer, PipelineMode mode, bool sparse, bool balanceRows,
                               LayerMerger* merger);

/// What a node ends a frame with.
struct NodeOutput {
  std::optional<Image> tile;     ///< the finished tile (head only)
  std::optional<Image> overlay;  ///< the owner layers composited (head only, when asked)
  NodeFrameStats report;
};

class NodeRole {
 public:
  /// node: this node's index in the layout (its overlay colour).
  NodeRole(Renderer& renderer, CompositingSchedule& schedule, PipelineMode mode, bool sparse, bool balanceRows,
           uint32_t node)
      : renderer_(renderer),
        schedule_(schedule),
        mode_(mode),
        sparse_(sparse),
        balanceRows_(balanceRows),
        node_(node) {}

  /// Layer pieces in the active-pixel encoding from the next frame (strips balanced only then).
  void setSparse(bool on) { sparse_ = on; }

  /// Renders, then composites over `cluster` (every node of the cluster calls it).
  NodeOutput run(Transport& cluster, const Camera& camera, uint32_t width, uint32_t height, const SlabAssignment& slab,
                 bool overlay, LayerMerger* merger);

 private:
  Renderer& renderer_;
  CompositingSchedule& schedule_;
  PipelineMode mode_;
  bool sparse_, balanceRows_;
  uint32_t node_;
};

}  // namespace sb::detail
