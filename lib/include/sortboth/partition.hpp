#pragma once
// Sort-first partitioning: split a frame into one screen region per render node (or
// cluster) so that the estimated cost N_prim + k * N_pixel of each region follows the
// nodes' capabilities, and list the draw groups each region must render.
// Algorithms (one file each in lib/src/partition/, chosen by name): dpbp (the
// dissertation's Algorithm 1), dpbp-gpu (the same on Vulkan compute), static,
// interleaved, median-cut (Whelan) and mahd (Mueller).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/compute_device.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/scene.hpp"

namespace sb {

class VulkanDevice;
class ScreenCostMap;  // sortboth/screen_cost_map.hpp

/// The cost model of §4.1.1: cost = N_prim + k * N_pixel. k = 0 is pure primitive balance.
struct CostModel {
  double k = 0.0;  ///< cost of one pixel in units of one triangle (calibrated per device)
};

/// One timed render for calibrating CostModel::k.
struct CostSample {
  double triangles;  ///< triangles drawn
  double pixels;     ///< summed interval area of the drawn units (the N_pixel of the cost model)
  double ms;         ///< measured render time
};

/// What to render for one calibration sample: a tile and the groups to draw in it, with
/// the triangles and pixels (N_prim, N_pixel) the cost model counts for them.
struct CostProbe {
  Rect tile;
  std::vector<uint32_t> groups;
  double triangles = 0;
  double pixels = 0;
};

/// Probes of many sizes for calibrating k: centred tiles from 1/64 of the frame to all of
/// it, each with every 1st, 2nd or 4th on-screen unit (12 in all). Render each, time it,
/// and give the CostSamples to fitCostModel.
std::vector<CostProbe> costProbes(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height);

/// Least-squares fit ms = t0 + a * triangles + b * pixels; k = b / a.
struct CostCalibration {
  double k = 0;
  double msPerTriangle = 0;
  double msPerPixel = 0;
  double fixedMs = 0;
  std::string device;
};

/// Fits the samples; throws sb::Error(InvalidArgument) with fewer than 3 samples or when
/// triangles and pixels cannot be told apart.
CostCalibration fitCostModel(const std::vector<CostSample>& samples);
/// Writes / reads {"device","k","ms_per_triangle","ms_per_pixel","fixed_ms"}.
void saveCostCalibration(const std::string& path, const CostCalibration& calibration);
CostCalibration loadCostCalibration(const std::string& path);

/// Tunables of a partition call.
struct PartitionOptions {
  CostModel cost;
  /// Start from tree nodes this many levels above the leaves (0 = the draw groups).
  uint32_t coarseLevels = 0;
  /// DPBP: a coarse unit crossing a cut is replaced by its descendants this many levels down.
  uint32_t refineDepth = 2;
  /// DPBP: feedback passes. After a pass, each rate-tree node's split ratio is corrected
  /// by the per-capability loads its two subtrees actually got (overlap created further
  /// down makes them drift), and the best pass is kept; passes stop early below 1 %
  /// imbalance. 0 = the dissertation's single pass.
  uint32_t feedbackPasses = 8;
  /// DPBP: the first pass starts from the split ratios the previous call's last pass
  /// called for (same capabilities and frame size) instead of the capability ratios, so
  /// coherent frames carry the feedback on and need fewer passes. The result then depends
  /// on the frames before; the partitioner object keeps that state.
  bool warmStart = false;
  /// DPBP: after the passes, up to this many moves per node of single cuts of small
  /// subtrees (<= n / 4 tiles, 2..8) that lower the imbalance; the lever against pixel quantisation
  /// in dense tiles. 0 = off (the dissertation's rule).
  uint32_t cutSearchMoves = 2;
  /// DPBP: when the cut search is stuck, let the best start also move cuts of larger
  /// subtrees (one or two pixels; each try re-cuts up to the whole frame): a lower
  /// imbalance for a longer partition (docs/partitioning.md, "Cut search").
  bool cutSearchEscalate = true;
  /// interleaved: tiles per node (granularity ratio g).
  uint32_t granularity = 4;
  /// mahd: mesh cell size in pixels.
  uint32_t meshCell = 8;
  /// > 1: every unit's screen box is cut into p x p sub-boxes that share its weight, so a
  /// unit crossing a cut costs each side its share instead of its whole weight. Right for
  /// a renderer that culls inside groups (sb::Renderer does, per run of triangles); 1 is
  /// the dissertation's whole-group accounting (`--pieces` in the benches). Group lists
  /// are unchanged (a group goes to every region any of its sub-boxes touches).
  uint32_t subBoxesPerAxis = 1;
  /// Units that are draw groups with cost cells (Scene::costCells) are projected as one
  /// interval per cell instead: each cell's own box and triangles, so a region's cost
  /// follows the cells that reach it, which is what sb::Renderer draws after culling runs.
  /// Pieces are then cut only from units without cells. Group lists are unchanged in kind
  /// (a group goes to every region any of its cells touches).
  bool costCells = false;
};

/// One frame to partition.
struct PartitionRequest {
  uint32_t frameWidth = 0;
  uint32_t frameHeight = 0;
  const Camera* camera = nullptr;
  const Scene* scene = nullptr;
  std::vector<float> capability;  ///< one per node (> 0): its relative speed; empty = n equal nodes
  uint32_t nodes = 0;             ///< n, used when capability is empty
  PartitionOptions options;
  /// Measured cost corrections from earlier frames (same frame size, else ignored): each
  /// unit's weight is multiplied by the factor at the centre of its interval.
  const ScreenCostMap* costMap = nullptr;
};

/// What one node (or cluster) gets.
struct NodeWork {
  std::vector<Rect> rects;       ///< disjoint; one for every algorithm but interleaved
  std::vector<uint32_t> groups;  ///< draw-group IDs whose box touches the rects, ascending
  uint64_t triangles = 0;
  double cost = 0;  ///< estimated: triangles + k * pixels of the touching units
};

/// Per-frame metrics (docs/architecture.md, "Metrics and time definitions").
struct PartitionMetrics {
  uint64_t trianglesInFrame = 0;  ///< W': triangles of on-screen units
  uint32_t unitsInFrame = 0;
  double overlapMeasured = 0;     ///< sum_j W_j / W'
  double overlapPredicted = 0;    ///< eq. 4.1.6 with the measured mean box size, mean over regions
  double imbalanceTriangles = 0;  ///< (max - min) * J / sum of W_j / DC_j
  double imbalanceCost = 0;       ///< the same over estimated cost
  double meanBoxWidth = 0, meanBoxHeight = 0;
  double partitionMs = 0;  ///< the algorithm itself, projection included
  uint64_t listBytes = 0;  ///< bytes of the group lists sent to nodes (4 per ID + 16 per rect)
};

/// The result: node j of the request gets nodes[j].
struct Partition {
  std::vector<NodeWork> nodes;
  PartitionMetrics metrics;
};

/// What a partitioning algorithm can do; a request for anything else is refused.
struct PartitionerCapabilities {
  bool oneRectPerNode = true;  ///< every node gets one rectangle (what a pipeline tile needs)
  bool warmStart = false;      ///< PartitionOptions::warmStart (DPBP's carried feedback)
  bool needsDevice = false;    ///< runs on Vulkan compute: makePartitioner needs a VulkanDevice
};

/// One row of the partitioner registry.
struct PartitionerInfo {
  std::string name;
  PartitionerCapabilities capabilities;
};

/// A sort-first partitioning algorithm.
class Partitioner {
 public:
  virtual ~Partitioner() = default;
  /// The name it is chosen by.
  virtual const char* name() const = 0;
  /// What it can do (from the registry).
  virtual PartitionerCapabilities capabilities() const;
  /// Partitions one frame; throws sb::Error(InvalidArgument) for impossible requests
  /// (frame smaller than n pixels, zero/negative capabilities, no camera or scene, an option
  /// the algorithm does not have).
  virtual Partition partition(const PartitionRequest& request) = 0;
};

/// "dpbp", "static", "interleaved", "median-cut", "mahd"; "dpbp-gpu" needs a device.
std::unique_ptr<Partitioner> makePartitioner(const std::string& name, VulkanDevice* device = nullptr);
/// DPBP on the chosen device; Auto without a VulkanDevice is the CPU.
std::unique_ptr<Partitioner> makeDpbpPartitioner(ComputeDevice where, VulkanDevice* device);

/// Every name makePartitioner accepts.
std::vector<std::string> partitionerNames();
/// The registry: every algorithm with its capabilities, in the order of partitionerNames().
const std::vector<PartitionerInfo>& partitionerRegistry();

}  // namespace sb
