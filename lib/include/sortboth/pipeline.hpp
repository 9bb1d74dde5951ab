#pragma once
// What every executor of a frame shares (the MPI viewer and the virtual cluster): the
// modes, where the data lives, the layout of clusters and the pipeline's DPBP options.
// The assignments that travel between client, heads and nodes are internal
// (lib/src/pipeline/assignments.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/slabs.hpp"

namespace sb {

/// How the nodes divide the work (docs/architecture.md, "Modes").
enum class PipelineMode {
  SortFirst,      ///< one node per cluster: DPBP tiles only
  SortLast,       ///< one cluster: ILCA depth slabs of the whole frame, over-compositing
  SortLastDepth,  ///< one cluster: object split (contiguous runs of groups), depth compositing
  SortBoth,       ///< DPBP tiles across clusters, ILCA slabs inside each
  SortBothDepth,  ///< DPBP tiles across clusters, object split + depth compositing inside (the baseline of Fig. 6.10)
};

/// Whether the mode composites by depth (colour + 32-bit depth per pixel) instead of over.
inline bool usesDepthCompositing(PipelineMode mode) {
  return mode == PipelineMode::SortLastDepth || mode == PipelineMode::SortBothDepth;
}

/// "sort-first", "sort-last", "sort-last-depth", "sort-both", "sort-both-depth"; throws sb::Error on others.
PipelineMode parsePipelineMode(const std::string& text);
const char* pipelineModeName(PipelineMode mode);

/// Where the model's triangles live (docs/data-distribution.md).
enum class DataPlacement {
  Replicated,   ///< every rank holds the whole model
  Distributed,  ///< inside each cluster every group has one owner; rank 0 holds metadata only
};

/// "replicated", "distributed"; throws sb::Error(InvalidArgument) on others.
DataPlacement parseDataPlacement(const std::string& text);
const char* dataPlacementName(DataPlacement placement);

/// The distributed placement inside one cluster: node j owns the j-th contiguous run of
/// all groups, sized by triangles in proportion to capability. Contiguous runs keep the
/// depth composite's tie rule (the lower node wins) the single render's draw order.
std::vector<GroupRange> ownedGroupRuns(const std::vector<DrawGroup>& groups,
                                       const std::vector<float>& clusterCapability);

/// Bytes a rank holding only `held` of `whole`'s groups keeps: the share's vertices and
/// indices, the metadata (groups, cells, tree) and the renderer's device buffers.
uint64_t heldMemoryBytes(const Scene& whole, GroupRange held);

/// How heads send finished tiles to the display (docs/architecture.md, "Step 3"): raw
/// RGBA8, or the active-pixel runs compressed with LZ4 or zstd. Images do not change.
enum class DisplayCompression { None, Lz4, Zstd };

/// "none", "lz4", "zstd"; throws sb::Error(InvalidArgument) on others.
DisplayCompression parseDisplayCompression(const std::string& text);
const char* displayCompressionName(DisplayCompression compression);

/// K clusters of n_k render nodes; node j (0-based) is world rank j + 1, rank 0 is
/// client and display. The first node of a cluster is its head.
struct ClusterLayout {
  std::vector<uint32_t> sizes;

  /// "KxN" or "a,b,c"; throws sb::Error(InvalidArgument) on anything else.
  static ClusterLayout parse(const std::string& text);
  /// The layout the mode runs on the same nodes (sort-first: N clusters of 1,
  /// sort-last: one cluster of N, sort-both: unchanged).
  ClusterLayout forMode(PipelineMode mode) const;
  uint32_t clusters() const { return static_cast<uint32_t>(sizes.size()); }
  uint32_t nodes() const;
  /// Index of the first node of cluster k.
  uint32_t firstNode(uint32_t k) const;
  /// The cluster node j belongs to.
  uint32_t clusterOf(uint32_t node) const;
  /// "KxN" when even, "a,b,c" otherwise.
  std::string text() const;
};

/// DPBP's options in the pipeline: cost cells, and group boxes cut into 4 x 4 pieces for
/// scenes without them, because the renderer culls runs of triangles inside groups (a
/// group crossing a tile border costs each side only its share; docs/partitioning.md,
/// "Pieces" and "Cost cells"); one pass per frame with the feedback carried over from the
/// previous frame (warmStart) and no cut search, because the partition is on the critical
/// path (docs/partitioning.md, "The pipeline's DPBP").
PartitionOptions pipelinePartitionOptions();

}  // namespace sb
