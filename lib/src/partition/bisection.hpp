#pragma once
// Recursive bisection over the partition-rate tree, shared by dpbp, static, median-cut
// and mahd: each region is cut along its longer side, into two children sized for their
// share of the leaves; a subclass only decides where along that side to cut. Units
// crossing a cut go to both children.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "partition/partition_rate_tree.hpp"
#include "partition/region_partitioner.hpp"
#include "sortboth/partition.hpp"

namespace sb::detail {

/// What the cut decision sees.
struct CutProblem {
  Rect region;
  bool alongX;                         ///< cut is a vertical line x = region.x + c
  uint32_t length;                     ///< region extent along the cut axis
  uint32_t minCut, maxCut;             ///< feasible c (both children big enough for their leaves)
  uint64_t leftWeight, rightWeight;    ///< integer target ratio left : right (sum 2^20)
  const std::vector<uint32_t>* items;  ///< indices into the interval list
};

/// Interval extent along the cut axis, relative to the region, clamped into it.
inline std::pair<uint32_t, uint32_t> extentAlong(const ScreenInterval& s, const CutProblem& p) {
  const uint32_t origin = p.alongX ? p.region.x : p.region.y;
  const uint32_t lo = p.alongX ? s.x0 : s.y0, hi = p.alongX ? s.x1 : s.y1;
  const uint32_t a = lo > origin ? lo - origin : 0, b = hi - origin;
  return {std::min(a, p.length - 1), std::min(b, p.length - 1)};
}

/// The area-proportional cut: where a static split would go; also the tie-breaker.
uint32_t proportionalCut(const CutProblem& p);

/// A partitioner that knows which units each node got (so lists need no second pass).
class ListingPartitioner : public RegionPartitioner {
 public:
  /// Units per node from the last regions() call (indices into workingIntervals()).
  virtual const std::vector<std::vector<uint32_t>>& nodeItems() const = 0;
  /// The intervals those indices refer to (the frame's, plus any refined ones).
  virtual const std::vector<ScreenInterval>& workingIntervals() const = 0;

 protected:
  std::optional<UnitListing> unitListing() const override { return UnitListing{&nodeItems(), &workingIntervals()}; }
};

/// left : right of a rate-tree node as integers summing to 2^20 (shared by CPU and GPU).
uint64_t quantizedLeftWeight(const std::vector<RateTreeNode>& tree, const RateTreeNode& node);
constexpr uint64_t kRatioScale = 1u << 20;

/// The split ratio (left share of 2^20) every rate-tree node uses in one DPBP pass.
using SplitRatios = std::vector<uint64_t>;
/// Which way each rate-tree node cuts its region (the other way if that side is too short).
enum class CutAxis : uint8_t { LongerSide = 0, X = 1, Y = 2 };
using CutAxes = std::vector<CutAxis>;
/// The capability ratios of the tree (the first pass).
SplitRatios initialRatios(const std::vector<RateTreeNode>& tree);
/// The cut of rate-tree node `node` over `region`: along the hinted axis when that side can
/// hold both children's leaves, else the other; throws when neither can.
CutProblem cutProblem(const std::vector<RateTreeNode>& tree, size_t node, const Rect& region, CutAxis hint,
                      const SplitRatios& ratios);
/// The two children's rectangles for a cut c (the left/top one gets length c).
std::pair<Rect, Rect> childRegions(const CutProblem& p, uint32_t cut);
/// The units reaching each child (a unit crossing the cut goes to both), in input order.
std::pair<std::vector<uint32_t>, std::vector<uint32_t>> childItems(const CutProblem& p, uint32_t cut,
                                                                   const std::vector<ScreenInterval>& intervals,
                                                                   const std::vector<uint32_t>& items);

/// What the feedback keeps per rate-tree node between passes.
constexpr uint32_t kFullGain = 4096;  ///< gain 1 in the fixed point of FeedbackState::gain
struct FeedbackState {
  uint32_t gain = kFullGain * 9 / 16;  ///< fixed point, kFullGain = 1
  int32_t lastSign = 0;                ///< sign of the last correction (+1: left too heavy), 0 before the first
};
/// One node's next split ratio from its left and right subtree loads, the capability share
/// `target` (both in units of kRatioScale); integer only, mirrored by shaders/dpbp_feedback.comp.
uint64_t correctedRatio(uint64_t ratio, uint64_t target, uint64_t leftLoad, uint64_t rightLoad, FeedbackState& state);
/// correctedRatio for every inner node of the tree, from the per-leaf loads of one pass.
SplitRatios correctedRatios(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios,
                            const std::vector<uint64_t>& loads, std::vector<FeedbackState>& states);

/// One DPBP pass: rects and units per node, and the intervals the units index.
struct PassResult {
  std::vector<std::vector<Rect>> rects;
  std::vector<std::vector<uint32_t>> items;
  std::vector<ScreenInterval> intervals;
  CutAxes axes;        ///< the axis each inner rate-tree node actually cut along
  SplitRatios ratios;  ///< the ratios the pass ran with (set by runFeedbackPasses)
};
using PassFunction = std::function<PassResult(const SplitRatios&, const CutAxes&)>;

/// Where the last frame's feedback ended, for PartitionOptions::warmStart: the ratios its
/// last pass's loads call for (the gains restart and the first pass cuts the longer sides:
/// keeping the axes and gains as well was worse).
struct FeedbackStart {
  SplitRatios ratios;
  std::vector<float> weights;  ///< the capabilities it was found for
  uint32_t frameWidth = 0, frameHeight = 0;
};
/// The first pass's ratios: the warm start when it fits the request, else the capability
/// ratios. The first pass always cuts the longer sides.
SplitRatios firstPassRatios(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                            const std::optional<FeedbackStart>& warm);
/// The feedback loop shared by dpbp and dpbp-gpu: a pass with firstPassRatios(), then up
/// to request.options.feedbackPasses passes with corrected ratios and the first pass's
/// axes; returns the pass with the least imbalance (stopping early below 1 %), and with
/// warmStart leaves in `warm` where the next frame's first pass should start.
PassResult runFeedbackPasses(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                             const PassFunction& pass, std::optional<FeedbackStart>& warm);

class BisectionPartitioner : public ListingPartitioner {
 protected:
  std::vector<std::vector<Rect>> regions(const PartitionRequest& request,
                                         const std::vector<ScreenInterval>& intervals) override;
  /// One bisection pass with the given split ratios and axes; axesUsed() tells which it took.
  std::vector<std::vector<Rect>> bisect(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals,
                                        const SplitRatios& ratios, const CutAxes& axes);
  const CutAxes& axesUsed() const { return axesUsed_; }
  /// Called at the start of every regions() call with the frame's intervals.
  virtual void beginFrame(const std::vector<ScreenInterval>&) {}
  /// The cut c in [minCut, maxCut]: the left child gets length c.
  virtual uint32_t chooseCut(const CutProblem& problem, const std::vector<ScreenInterval>& intervals) = 0;
  const PartitionRequest* request_ = nullptr;  ///< the request of the running regions() call

  /// Called once per cut before children are formed (DPBP refines crossing units here);
  /// may append to intervals and change the items; returns the (possibly new) cut.
  virtual uint32_t refine(const CutProblem&, uint32_t cut, std::vector<ScreenInterval>&, std::vector<uint32_t>&) {
    return cut;
  }

 public:
  const std::vector<std::vector<uint32_t>>& nodeItems() const override { return nodeItems_; }
  const std::vector<ScreenInterval>& workingIntervals() const override { return working_; }

 private:
  void split(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios, const CutAxes& axes, int32_t node,
             const Rect& region, std::vector<uint32_t> items, std::vector<std::vector<Rect>>& out);

 protected:
  std::vector<std::vector<uint32_t>> nodeItems_;
  std::vector<ScreenInterval> working_;
  CutAxes axesUsed_;
};

}  // namespace sb::detail
