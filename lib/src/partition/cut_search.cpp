// After the feedback passes: a local search that moves single cuts to shrink the gap
// between the most and the least loaded node, the imbalance metric itself. The passes
// balance sums of subtrees; at high n what is left is pixel quantisation (one column of
// a dense tile holds several percent of its load), which only a direct search on the
// extremes can trade off. Host code over the pass's intervals, so the CPU and GPU paths
// end identical.
#include "partition/cut_search.hpp"

#include <algorithm>
#include <memory>
#include <optional>

#include "partition/dpbp_cut.hpp"
#include "sortboth/error.hpp"
#include "support/statistics.hpp"

namespace sb::detail {
namespace {

// Cuts higher up move many tiles at once and each try re-cuts a big subtree; the passes
// already balance those sums well. Subtrees of up to n / 4 tiles (2..8): a try then
// re-cuts at most a quarter of the frame's units.
uint32_t maxSubtreeLeaves(size_t nodes) { return std::clamp<uint32_t>(static_cast<uint32_t>(nodes) / 4, 2, 8); }

// One rate-tree node as the search sees it: its region, its cut and the units reaching it.
struct NodeState {
  Rect region{};
  CutProblem problem{};
  uint32_t cut = 0;
  std::vector<uint32_t> items;
};

class CutSearch {
 public:
  CutSearch(const std::vector<RateTreeNode>& tree, const std::vector<float>& weights, const SplitRatios& ratios,
            const CutAxes& axes, const std::vector<ScreenInterval>& intervals, uint32_t width, uint32_t height)
      : tree_(tree),
        weights_(weights),
        ratios_(ratios),
        axes_(axes),
        intervals_(intervals),
        nodes_(tree.size()),
        loads_(weights.size(), 0.0),
        parent_(tree.size(), -1),
        leafNode_(weights.size(), 0) {
    for (size_t i = 0; i < tree.size(); ++i) {
      for (int32_t c : tree[i].children)
        if (c >= 0) parent_[static_cast<size_t>(c)] = static_cast<int32_t>(i);
      if (tree[i].leafCount == 1) leafNode_[tree[i].firstLeaf] = static_cast<int32_t>(i);
    }
    std::vector<uint32_t> all(intervals.size());
    for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
    uint32_t treeHeight = 0;
    for (uint32_t leaves = static_cast<uint32_t>(weights.size()); leaves > 1; leaves = (leaves + 1) / 2) ++treeHeight;
    scratch_.resize(treeHeight + 1);
    nodes_[0].region = Rect{0, 0, width, height};
    nodes_[0].items = std::move(all);
    resplit(0, std::nullopt);
  }

  double imbalance() const { return loadImbalance(loads_, weights_); }

  // Greedy: move a cut above the most (least) loaded node so its side shrinks (grows),
  // nearest ancestor first, steps of 1, 2, 4, 8 pixels; keep the first move that lowers the
  // imbalance; stop when none does or after maxMoves.
  // escalate: when no move of a small subtree helps, try the larger ones above before
  // giving up (each such try re-cuts up to the whole frame).
  void run(uint32_t maxMoves, bool escalate) {
    double current = imbalance();
    const uint32_t small = maxSubtreeLeaves(loads_.size()), all = static_cast<uint32_t>(loads_.size());
    for (uint32_t move = 0; move < maxMoves; ++move) {
      if (moveOnce(small, current)) continue;
      if (!escalate || small >= all || !moveOnce(all, current, small)) return;
    }
  }

  // One improving move of a cut above an extreme tile, in subtrees of (above, limit] tiles.
  bool moveOnce(uint32_t limit, double& current, uint32_t above = 0) {
    const auto [minLeaf, maxLeaf] = extremes();
    for (const auto& [leaf, shrink] : {std::pair{maxLeaf, true}, std::pair{minLeaf, false}}) {
      for (int32_t child = leafNode_[leaf], a = parent_[static_cast<size_t>(child)];
           a >= 0 && tree_[static_cast<size_t>(a)].leafCount <= limit; child = a, a = parent_[static_cast<size_t>(a)]) {
        if (tree_[static_cast<size_t>(a)].leafCount <= above) continue;
        const bool inLeft = tree_[static_cast<size_t>(a)].children[0] == child;
        const int32_t direction = (inLeft == shrink) ? -1 : +1;
        // Cuts of large subtrees (escalation) try the two smallest steps only: each try
        // re-cuts much of the frame, and big moves there are what the passes already did.
        const uint32_t steps = above > 0 ? 2 : 4;
        for (uint32_t s = 0; s < steps; ++s)
          if (tryMove(static_cast<size_t>(a), direction * (int32_t{1} << s), current)) return true;
      }
    }
    return false;
  }

  void writeTo(PassResult& pass) const {
    for (size_t i = 0; i < tree_.size(); ++i) {
      if (tree_[i].leafCount != 1) continue;
      pass.rects[tree_[i].firstLeaf] = {nodes_[i].region};
      pass.items[tree_[i].firstLeaf] = nodes_[i].items;
    }
  }

 private:
  std::pair<uint32_t, uint32_t> extremes() const {
    uint32_t lo = 0, hi = 0;
    for (uint32_t j = 1; j < loads_.size(); ++j) {
      if (loads_[j] / weights_[j] < loads_[lo] / weights_[lo]) lo = j;
      if (loads_[j] / weights_[j] > loads_[hi] / weights_[hi]) hi = j;
    }
    return {lo, hi};
  }

  // Tries the move on scratch lists first (no state touched); only a kept move is applied.
  bool tryMove(size_t node, int32_t delta, double& current) {
    const NodeState& n = nodes_[node];
    const int64_t cut = int64_t{n.cut} + delta;
    if (cut < n.problem.minCut || cut > n.problem.maxCut) return false;
    trialLoads_ = loads_;
    try {
      loadsBelow(node, n.region, n.items, static_cast<uint32_t>(cut), 0);
    } catch (const Error&) {
      return false;  // a child region the tree cannot split: not a move to make
    }
    const double candidate = loadImbalance(trialLoads_, weights_);
    if (!(candidate < current)) return false;
    resplit(node, static_cast<uint32_t>(cut));
    current = candidate;
    return true;
  }

  // The leaf loads under `node` for this region and these items, into trialLoads_, with
  // per-depth scratch lists so a try allocates nothing once the lists have grown.
  void loadsBelow(size_t node, const Rect& region, const std::vector<uint32_t>& items, std::optional<uint32_t> cut,
                  size_t depth) {
    const RateTreeNode& t = tree_[node];
    if (t.leafCount == 1) {
      double load = 0;
      for (uint32_t i : items) load += intervals_[i].weight;
      trialLoads_[t.firstLeaf] = load;
      return;
    }
    CutProblem p = cutProblem(tree_, node, region, axes_[node], ratios_);
    p.items = &items;
    const uint32_t c = cut ? *cut : dpbpCut(p, intervals_, items, cutScratch_);
    const auto [l, r] = childRegions(p, c);
    auto& [left, right] = scratch_[depth];  // sized to the tree's height up front: never reallocates here
    left.clear();
    right.clear();
    for (uint32_t i : items) {
      const auto [a, b] = extentAlong(intervals_[i], p);
      if (a < c) left.push_back(i);
      if (b >= c) right.push_back(i);
    }
    loadsBelow(static_cast<size_t>(t.children[0]), l, left, std::nullopt, depth + 1);
    loadsBelow(static_cast<size_t>(t.children[1]), r, right, std::nullopt, depth + 1);
  }

  // Re-cuts the subtree under `node` from its region and items: `cut` for the node itself
  // when given, DPBP cuts with the pass's ratios and axes below.
  void resplit(size_t node, std::optional<uint32_t> cut) {
    NodeState& n = nodes_[node];
    const RateTreeNode& t = tree_[node];
    if (t.leafCount == 1) {
      double load = 0;
      for (uint32_t i : n.items) load += intervals_[i].weight;
      loads_[t.firstLeaf] = load;
      return;
    }
    n.problem = cutProblem(tree_, node, n.region, axes_[node], ratios_);
    n.problem.items = &n.items;
    n.cut = cut ? *cut : dpbpCut(n.problem, intervals_, n.items, cutScratch_);
    const auto [l, r] = childRegions(n.problem, n.cut);
    auto [left, right] = childItems(n.problem, n.cut, intervals_, n.items);
    const auto a = static_cast<size_t>(t.children[0]), b = static_cast<size_t>(t.children[1]);
    nodes_[a].region = l;
    nodes_[a].items = std::move(left);
    nodes_[b].region = r;
    nodes_[b].items = std::move(right);
    resplit(a, std::nullopt);
    resplit(b, std::nullopt);
  }

  const std::vector<RateTreeNode>& tree_;
  const std::vector<float>& weights_;
  const SplitRatios& ratios_;
  const CutAxes& axes_;
  const std::vector<ScreenInterval>& intervals_;
  std::vector<NodeState> nodes_;
  std::vector<double> loads_;
  std::vector<int32_t> parent_;
  std::vector<int32_t> leafNode_;  // rate-tree node of each leaf (node index)
  std::vector<double> trialLoads_;
  DpbpCutScratch cutScratch_;
  std::vector<std::pair<std::vector<uint32_t>, std::vector<uint32_t>>> scratch_;
};

}  // namespace

PassResult searchCuts(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                      std::vector<PassResult> starts) {
  const uint32_t moves = request.options.cutSearchMoves * static_cast<uint32_t>(request.capability.size());
  std::unique_ptr<CutSearch> best;
  size_t bestStart = 0;
  for (size_t i = 0; i < starts.size(); ++i) {
    const PassResult& start = starts[i];
    if (tree.size() < 3 || start.intervals.empty() || moves == 0) break;
    auto search = std::make_unique<CutSearch>(tree, request.capability, start.ratios, start.axes, start.intervals,
                                              request.frameWidth, request.frameHeight);
    search->run(moves, false);
    if (!best || search->imbalance() < best->imbalance()) {
      best = std::move(search);
      bestStart = i;
    }
  }
  PassResult& out = starts[bestStart];
  if (best) {
    if (request.options.cutSearchEscalate) best->run(moves, true);
    best->writeTo(out);
  }
  return std::move(out);
}

}  // namespace sb::detail
