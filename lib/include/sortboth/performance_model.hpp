#pragma once
// The analytical performance model of §6.3.2 / §6.3.6 (eqs. 6.3.4, 6.3.5) and the
// resource-mapping planner built on it: for N nodes, which K clusters of n = N / K.
//
//   T(K, N) = beta (t0 + M (1 + e (O - 1)) / (N DC) + kP · P/K) + P/(K C) + sigma P b/(K B) (n - 1)/n + (n - 1) (L + tau)
//   O = (1 + w sqrt(K/P))^2 (1 + z (n - 1))
//
// P pixels, M triangles, n = N / K, w the typical screen box edge (pixels), B the
// intra-cluster bandwidth, C the per-node compositing rate (pixels/ms), DC the node
// triangle rate, b = 32 bits/pixel for ILCA and 64 for depth compositing. z is the depth
// overlap of ILCA's slabs: each extra slab of a tile adds z of its triangles (groups
// crossing a slab boundary are drawn by both slabs); the depth modes split objects, z = 0.
// (The dissertation's (1 + w sqrt(K/P))^3 treats depth like a third screen axis cut K
// ways; the slabs are n per tile, and they draw far more overlap than that predicts:
// docs/virtual-cluster.md, "Performance model".)
// Three terms are ours, all calibrated: t0, the fixed cost of one render call,
// kP · P/K, the per-pixel cost of a software rasterizer (clear, scan conversion and
// readback of the node's tile), and e, the cost of an overlap copy of a triangle
// relative to a triangle of the node's own share: the renderer culls runs of triangles
// to the tile, and what it still draws outside the tile the scissor rejects cheaply. The dissertation's model assumes perfect balance and
// dense layers; calibrated factors say how far from that the runs are: beta, the slowest
// node's render over the mean (one value for one node per tile, one for slabs, whose
// split adds its own imbalance), and sigma, the bytes actually sent over the dense count
// (below 1 with active-pixel pieces). Sort-first (n = 1) has no compositing terms.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sortboth/pipeline.hpp"
#include "sortboth/virtual_cluster.hpp"

namespace sb {

/// The calibrated constants.
struct PerformanceModel {
  double msPerTriangle = 1e-4;  ///< 1 / DC: a triangle of the node's share of the frame
  /// A triangle drawn beyond that share (the overlap copies of tiles and slabs), which the
  /// scissor or the slab test mostly rejects, far more cheaply than lavapipe rasterises
  /// one (docs/partitioning.md, "Render feedback"). 0 = the same as msPerTriangle.
  double msPerExtraTriangle = 0;
  double msPerTilePixel = 0;     ///< kP
  double fixedMs = 1.0;          ///< t0
  double pixelsPerMs = 1e5;      ///< C (compositing, per node)
  double boxEdgePixels = 20;     ///< w at the calibration size: from the overlap the nodes drew
  double slabOverlap = 0;        ///< z: extra triangles per extra ILCA slab, as a fraction
  double renderImbalance = 1.0;  ///< beta: slowest / mean node render, one node per tile (sort-first)
  double slabImbalance = 1.0;    ///< beta_s: the same with slabs, which split each tile's cost again
  double byteFraction = 1.0;     ///< sigma: bytes sent / dense layer bytes inside clusters
  /// tau: what a compositing node spends per peer after the slowest render beyond the
  /// even exchange and its compositing work: it takes the pieces in a fixed order, waits
  /// for each, and ILCA's equal-row strips give the nodes that own the geometry's rows most
  /// of the active pixels (docs/virtual-cluster.md, "Performance model").
  double perPeerMs = 0;
  uint32_t calibrationWidth = 1280, calibrationHeight = 960;
  std::string device;

  /// Server time (ms) of mode with K clusters over N nodes, P = width x height, M triangles.
  double serverMs(PipelineMode mode, uint32_t clusters, uint32_t nodes, uint32_t width, uint32_t height,
                  uint64_t triangles, const NetworkModel& network) const;
  /// The same with the render term's imbalance given (> 0): with distributed data the
  /// slowest node is the owner most of its tile falls on, not the calibrated slab split.
  double serverMs(PipelineMode mode, uint32_t clusters, uint32_t nodes, uint32_t width, uint32_t height,
                  uint64_t triangles, const NetworkModel& network, double renderImbalanceGiven) const;
  /// sigma P b/(K B) (n - 1)/n + (n - 1) latency: the exchange with its bytes spread evenly.
  double evenExchangeMs(double tilePixels, double n, double bitsPerPixel, const NetworkModel& network) const;
};

/// One observation for the fit: a virtual frame and what it rendered.
struct ModelSample {
  PipelineMode mode;
  VirtualFrame frame;
};

/// Fits 1/DC, e and kP by least squares on every frame's summed render ms against its
/// triangles on screen, the triangles drawn beyond them and the pixels of all its nodes'
/// tiles (t0 from a per-node fit; with one N per calibration it folds into 1/DC), C from every compositing node's (tile pixels / composite ms), w by solving the
/// overlap term for the triangles the sort-first runs' nodes drew (the groups' mean box
/// size without one), z from what the ILCA slab runs drew beyond that, beta, sigma and
/// tau as medians over the frames. Throws sb::Error(InvalidArgument) with too few samples.
PerformanceModel fitPerformanceModel(const std::vector<ModelSample>& samples, uint32_t width, uint32_t height);

/// Writes / reads the model as JSON.
void savePerformanceModel(const std::string& path, const PerformanceModel& model);
PerformanceModel loadPerformanceModel(const std::string& path);

/// The mode a layout of K clusters over N nodes runs: sort-last at K = 1, sort-first at
/// K = N, sort-both between.
PipelineMode layoutMode(uint32_t clusters, uint32_t nodes);

/// What a node must hold in memory, for the planner's budget (docs/data-distribution.md).
struct NodeMemory {
  uint64_t modelBytes = 0;     ///< the whole model on one rank: scene plus its device buffers
  uint64_t metadataBytes = 0;  ///< groups, cells and tree, which every rank holds
  uint64_t overheadBytes = 0;  ///< the process without a scene (driver, frame targets)
  uint64_t budgetBytes = 0;    ///< per node; 0 = no budget
  /// With distributed data at K clusters: the slowest node's triangles over the mean, when
  /// each node draws only the groups it owns (ownerImbalance); unset: the model's beta_s.
  std::function<double(uint32_t clusters)> ownerImbalance;
  /// Per node of a cluster of n: the model replicated, or its 1/n share (distributed).
  uint64_t nodeBytes(uint32_t n, DataPlacement placement) const;
};
/// The model and device buffers of a scene that holds every group, as NodeMemory wants.
NodeMemory nodeMemoryOf(const Scene& scene);
/// MODELLED from the metadata alone: DPBP's K tiles for each camera, each tile's groups
/// summed per owner (ownedGroupRuns of n = nodes / K), the largest owner's triangles over
/// the mean of all nodes; the median over the cameras (1 = balanced).
double ownerImbalance(const Scene& metadata, uint32_t clusters, uint32_t nodes, const std::vector<Camera>& cameras,
                      uint32_t width, uint32_t height);

/// T(K) for every K that divides N, and the best.
struct LayoutPlan {
  struct Option {
    uint32_t clusters;
    double serverMs;  ///< NaN when infeasible
    PipelineMode mode = PipelineMode::SortBoth;
    DataPlacement data = DataPlacement::Replicated;
    uint64_t nodeBytes = 0;  ///< what each node holds (0 without a memory model)
    std::string infeasible;  ///< why the layout cannot run in the budget; empty when it can
  };
  std::vector<Option> options;  ///< ascending K; K = 1 is sort-last, K = N sort-first
  uint32_t bestClusters = 1;
  ClusterLayout layout() const;
  const Option& best() const;
  uint32_t nodes = 0;
};

/// Evaluates the model for sort-both at every K | N (sort-last at K = 1, sort-first at
/// K = N). With a memory budget, a layout whose replicated model does not fit runs its
/// depth mode with distributed data (1/n of the model per node) when that fits, and is
/// ruled out otherwise (sort-first always holds the whole model). Throws
/// sb::Error(InvalidArgument) when no layout fits.
LayoutPlan planLayout(const PerformanceModel& model, uint32_t nodes, uint32_t width, uint32_t height,
                      uint64_t triangles, const NetworkModel& network, const NodeMemory& memory = {});

/// Constants measured on lavapipe (LP_NUM_THREADS=0) on the development machine, used by
/// `--layout auto` when no calibration file is given (docs/virtual-cluster.md, "Planner").
PerformanceModel defaultLavapipeModel();

}  // namespace sb
