// DPBP (dissertation Algorithm 1): per region, start/end bucket arrays along the cut
// axis, prefix sums L(c) = weight of units starting left of c and suffix sums R(c) =
// weight of units ending at or right of c, and the cut where L : R best matches the
// partition-rate tree's ratio. Coarse units crossing the cut are refined into their
// descendants and the cut is recomputed once. O(m + m lg n) plus the bucket arrays.
#include <cstdlib>

#include "partition/bisection.hpp"
#include "partition/dpbp.hpp"
#include "partition/dpbp_cut.hpp"
#include "partition/screen_projection.hpp"

namespace sb::detail {
namespace {

class DpbpPartitioner final : public BisectionPartitioner {
 public:
  DpbpPartitioner() : warm_(ownWarm_) {}
  /// With the warm-start state kept by the caller (dpbpOnIntervals).
  explicit DpbpPartitioner(std::optional<FeedbackStart>& warm) : warm_(warm) {}
  DpbpPartitioner(const DpbpPartitioner&) = delete;
  DpbpPartitioner& operator=(const DpbpPartitioner&) = delete;

  const char* name() const override { return "dpbp"; }

  IntervalPartition onIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals) {
    IntervalPartition out;
    out.rects = regions(request, intervals);
    out.items = nodeItems_;
    return out;
  }

 protected:
  // Feedback passes (PartitionOptions::feedbackPasses); the best pass is kept.
  std::vector<std::vector<Rect>> regions(const PartitionRequest& request,
                                         const std::vector<ScreenInterval>& intervals) override {
    PassResult best = runFeedbackPasses(
        buildPartitionRateTree(request.capability), request,
        [&](const SplitRatios& ratios, const CutAxes& axes) {
          std::vector<std::vector<Rect>> rects = bisect(request, intervals, ratios, axes);
          return PassResult{std::move(rects), nodeItems_, working_, axesUsed()};
        },
        warm_);
    nodeItems_ = std::move(best.items);
    working_ = std::move(best.intervals);
    return std::move(best.rects);
  }

  uint32_t chooseCut(const CutProblem& p, const std::vector<ScreenInterval>& intervals) override {
    return dpbpCut(p, intervals, *p.items, scratch_);
  }

  uint32_t refine(const CutProblem& p, uint32_t cut, std::vector<ScreenInterval>& intervals,
                  std::vector<uint32_t>& items) override {
    if (!request_ || request_->options.refineDepth == 0 || request_->options.coarseLevels == 0) return cut;
    const Scene& scene = *request_->scene;
    const glm::mat4 viewProjection = request_->camera->viewProjection();
    bool changed = false;
    std::vector<uint32_t> refined;
    refined.reserve(items.size());
    for (uint32_t i : items) {
      const auto [a, b] = extentAlong(intervals[i], p);
      const GroupNode& node = scene.groupTree[intervals[i].unit];
      if (!(a < cut && b >= cut) || node.isLeaf()) {
        refined.push_back(i);
        continue;
      }
      // Replace the crossing unit by its descendants refineDepth levels down (or leaves).
      std::vector<std::pair<uint32_t, uint32_t>> stack{{intervals[i].unit, 0}};
      while (!stack.empty()) {
        const auto [n, depth] = stack.back();
        stack.pop_back();
        const GroupNode& g = scene.groupTree[n];
        if (depth < request_->options.refineDepth && !g.isLeaf()) {
          stack.push_back({static_cast<uint32_t>(g.children[1]), depth + 1});
          stack.push_back({static_cast<uint32_t>(g.children[0]), depth + 1});
          continue;
        }
        if (auto s = projectUnit(scene, n, viewProjection, request_->frameWidth, request_->frameHeight,
                                 request_->options.cost.k)) {
          // Only keep it if it still reaches this region.
          if (touches(*s, p.region)) {
            refined.push_back(static_cast<uint32_t>(intervals.size()));
            intervals.push_back(*s);
          }
        }
      }
      changed = true;
    }
    if (!changed) return cut;
    items = std::move(refined);
    return dpbpCut(p, intervals, items, scratch_);
  }

 private:
  DpbpCutScratch scratch_;
  // PartitionOptions::warmStart: runFeedbackPasses updates it only when a frame finishes.
  std::optional<FeedbackStart> ownWarm_;
  std::optional<FeedbackStart>& warm_;
};

}  // namespace

std::unique_ptr<Partitioner> makeDpbpPartitioner() { return std::make_unique<DpbpPartitioner>(); }

IntervalPartition dpbpOnIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals,
                                  std::optional<FeedbackStart>& warm) {
  DpbpPartitioner dpbp(warm);
  return dpbp.onIntervals(request, intervals);
}

IntervalPartition dpbpOnIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals) {
  std::optional<FeedbackStart> none;
  return dpbpOnIntervals(request, intervals, none);
}

}  // namespace sb::detail
