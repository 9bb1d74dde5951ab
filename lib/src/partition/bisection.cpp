#include "partition/bisection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "partition/cut_search.hpp"
#include "sortboth/error.hpp"
#include "support/statistics.hpp"

namespace sb::detail {
namespace {

uint32_t leavesOf(const std::vector<RateTreeNode>& tree, int32_t node) {
  return tree[static_cast<size_t>(node)].leafCount;
}

}  // namespace

uint64_t quantizedLeftWeight(const std::vector<RateTreeNode>& tree, const RateTreeNode& node) {
  const double share = tree[static_cast<size_t>(node.children[0])].weight / node.weight;
  return std::clamp<uint64_t>(static_cast<uint64_t>(std::llround(share * double(kRatioScale))), 1, kRatioScale - 1);
}

uint32_t proportionalCut(const CutProblem& p) {
  const uint64_t c = (uint64_t{p.length} * p.leftWeight + kRatioScale / 2) / kRatioScale;
  return static_cast<uint32_t>(std::clamp<uint64_t>(c, p.minCut, p.maxCut));
}

SplitRatios initialRatios(const std::vector<RateTreeNode>& tree) {
  SplitRatios ratios(tree.size(), 0);
  for (size_t i = 0; i < tree.size(); ++i)
    if (tree[i].leafCount > 1) ratios[i] = quantizedLeftWeight(tree, tree[i]);
  return ratios;
}

namespace {

std::vector<uint64_t> loadsPerNode(const std::vector<std::vector<uint32_t>>& items,
                                   const std::vector<ScreenInterval>& intervals) {
  std::vector<uint64_t> loads(items.size(), 0);
  for (size_t j = 0; j < items.size(); ++j)
    for (uint32_t i : items[j]) loads[j] += intervals[i].weight;
  return loads;
}

}  // namespace

namespace {

uint64_t leafLoadSum(const std::vector<uint64_t>& loads, uint32_t first, uint32_t count) {
  uint64_t sum = 0;
  for (uint32_t j = first; j < first + count; ++j) sum += loads[j];
  return sum;
}

// Brings a and b below 2^bits by the same right shift, keeping both at least 1.
void normalizePair(uint64_t& a, uint64_t& b, uint32_t bits) {
  while (std::max(a, b) >> bits) {
    a >>= 1;
    b >>= 1;
  }
  a = std::max<uint64_t>(a, 1);
  b = std::max<uint64_t>(b, 1);
}

}  // namespace

// The full step sets the odds r : (S - r) to r * P : (S - r) * Q, with P = right load *
// target and Q = left load * (S - target): exact if the subtrees' overlap did not change
// with the cut. Per node the gain grows while the sign of Q - P holds and halves when it
// flips, so nodes sitting on a jump in the bucket sums (many units starting at one pixel)
// settle instead of swinging and shaking every cut below them. Integer only, so that
// shaders/dpbp_feedback.comp gives the same ratios bit for bit.
uint64_t correctedRatio(uint64_t ratio, uint64_t target, uint64_t leftLoad, uint64_t rightLoad, FeedbackState& state) {
  if (leftLoad == 0 || rightLoad == 0) return ratio;
  normalizePair(leftLoad, rightLoad, 24);
  uint64_t p = rightLoad * target, q = leftLoad * (kRatioScale - target);
  if (p == q) return ratio;
  const int32_t sign = q > p ? 1 : -1;  // +1: the left side carries too much
  if (state.lastSign != 0) {
    // Grows by a quarter (at least 1, so a small gain does not freeze), halves on a flip.
    state.gain =
        sign != state.lastSign ? state.gain / 2 : std::min(state.gain + std::max(state.gain / 4, 1u), kFullGain);
  }
  state.lastSign = sign;
  // At most a factor 11/4 (about e) in the odds per pass.
  if (4 * p > 11 * q) {
    p = 11 * q;
    q = 4 * q;
  } else if (4 * q > 11 * p) {
    q = 11 * p;
    p = 4 * p;
  }
  normalizePair(p, q, 22);
  const uint64_t x = ratio * p, sum = x + (kRatioScale - ratio) * q;
  const uint64_t full = (kRatioScale * x + sum / 2) / sum;
  const uint64_t next =
      full >= ratio ? ratio + state.gain * (full - ratio) / kFullGain : ratio - state.gain * (ratio - full) / kFullGain;
  return std::clamp<uint64_t>(next, 1, kRatioScale - 1);
}

SplitRatios correctedRatios(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios,
                            const std::vector<uint64_t>& loads, std::vector<FeedbackState>& states) {
  SplitRatios next = ratios;
  for (size_t i = 0; i < tree.size(); ++i) {
    const RateTreeNode& node = tree[i];
    if (node.leafCount <= 1) continue;
    const uint32_t leftLeaves = tree[static_cast<size_t>(node.children[0])].leafCount;
    next[i] = correctedRatio(ratios[i], quantizedLeftWeight(tree, node), leafLoadSum(loads, node.firstLeaf, leftLeaves),
                             leafLoadSum(loads, node.firstLeaf + leftLeaves, node.leafCount - leftLeaves), states[i]);
  }
  return next;
}

namespace {

bool warmStartFits(const PartitionRequest& request, const std::optional<FeedbackStart>& warm) {
  return request.options.warmStart && warm && warm->weights == request.capability &&
         warm->frameWidth == request.frameWidth && warm->frameHeight == request.frameHeight;
}

}  // namespace

SplitRatios firstPassRatios(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                            const std::optional<FeedbackStart>& warm) {
  return warmStartFits(request, warm) ? warm->ratios : initialRatios(tree);
}

PassResult runFeedbackPasses(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                             const PassFunction& pass, std::optional<FeedbackStart>& warm) {
  constexpr double kGoodEnough = 0.01;  // passes stop once the nodes are this close to balanced
  const auto imbalanceOf = [&](const std::vector<uint64_t>& loads) {
    return loadImbalance(std::vector<double>(loads.begin(), loads.end()), request.capability);
  };
  SplitRatios ratios = firstPassRatios(tree, request, warm);
  PassResult first = pass(ratios, CutAxes(tree.size(), CutAxis::LongerSide));
  first.ratios = ratios;
  // Later passes cut each region along the axis the first pass chose: with "the longer
  // side" a near-square region flips axis when its parent's cut moves by a pixel, and its
  // loads jump, which the feedback cannot follow.
  const CutAxes axes = first.axes;
  std::vector<uint64_t> loads = loadsPerNode(first.items, first.intervals);
  double bestImbalance = imbalanceOf(loads);
  std::vector<FeedbackState> states(tree.size());
  // The three best passes: each is a start for the cut search, which ends in a different
  // local minimum from each; three starts beat one, and more give no more.
  constexpr size_t kSearchStarts = 3;
  std::vector<std::pair<double, PassResult>> starts;
  starts.emplace_back(bestImbalance, std::move(first));
  for (uint32_t p = 0; p < request.options.feedbackPasses && bestImbalance > kGoodEnough; ++p) {
    ratios = correctedRatios(tree, ratios, loads, states);
    PassResult last = pass(ratios, axes);
    last.ratios = ratios;
    loads = loadsPerNode(last.items, last.intervals);
    const double imbalance = imbalanceOf(loads);
    bestImbalance = std::min(bestImbalance, imbalance);
    starts.emplace_back(imbalance, std::move(last));
    std::stable_sort(starts.begin(), starts.end(), [](const auto& u, const auto& v) { return u.first < v.first; });
    if (starts.size() > kSearchStarts) starts.pop_back();
  }
  if (request.options.warmStart) {
    // The next frame goes on from the last pass as if it were one more pass of this one.
    const SplitRatios next = correctedRatios(tree, ratios, loads, states);
    warm = FeedbackStart{next, request.capability, request.frameWidth, request.frameHeight};
  }
  if (request.options.coarseLevels > 0 && request.options.refineDepth > 0) return std::move(starts.front().second);
  std::vector<PassResult> ordered;
  for (auto& start : starts) ordered.push_back(std::move(start.second));
  return searchCuts(tree, request, std::move(ordered));
}

CutProblem cutProblem(const std::vector<RateTreeNode>& tree, size_t node, const Rect& region, CutAxis hint,
                      const SplitRatios& ratios) {
  const RateTreeNode& t = tree[node];
  const uint32_t leftLeaves = leavesOf(tree, t.children[0]), rightLeaves = leavesOf(tree, t.children[1]);
  CutProblem p{};
  p.region = region;
  // The hinted side (default: the longer); the other one when it cannot hold both children.
  const bool first = hint == CutAxis::LongerSide ? region.width >= region.height : hint == CutAxis::X;
  for (const bool alongX : {first, !first}) {
    const uint32_t length = alongX ? region.width : region.height, across = alongX ? region.height : region.width;
    const uint32_t minCut = (leftLeaves + across - 1) / across;  // left area c * across >= leftLeaves
    const uint32_t rightMin = (rightLeaves + across - 1) / across;
    if (length < minCut + rightMin || minCut == 0) continue;
    p.alongX = alongX;
    p.length = length;
    p.minCut = minCut;
    p.maxCut = length - rightMin;
    break;
  }
  if (p.length == 0) {
    throw Error(ErrorCode::InvalidArgument, "a " + std::to_string(region.width) + "x" + std::to_string(region.height) +
                                                " region cannot be split into " + std::to_string(t.leafCount) +
                                                " tiles");
  }
  p.leftWeight = ratios[node];
  p.rightWeight = kRatioScale - p.leftWeight;
  return p;
}

std::pair<Rect, Rect> childRegions(const CutProblem& p, uint32_t cut) {
  Rect l = p.region, r = p.region;
  if (p.alongX) {
    l.width = cut;
    r.x = p.region.x + cut;
    r.width = p.region.width - cut;
  } else {
    l.height = cut;
    r.y = p.region.y + cut;
    r.height = p.region.height - cut;
  }
  return {l, r};
}

std::pair<std::vector<uint32_t>, std::vector<uint32_t>> childItems(const CutProblem& p, uint32_t cut,
                                                                   const std::vector<ScreenInterval>& intervals,
                                                                   const std::vector<uint32_t>& items) {
  // Sized for the worst case and trimmed after: cheaper than growing both lists.
  std::vector<uint32_t> left(items.size()), right(items.size());
  size_t l = 0, r = 0;
  for (uint32_t i : items) {
    const auto [a, b] = extentAlong(intervals[i], p);
    left[l] = i;
    right[r] = i;
    l += a < cut;
    r += b >= cut;
  }
  left.resize(l);
  right.resize(r);
  return {std::move(left), std::move(right)};
}

std::vector<std::vector<Rect>> BisectionPartitioner::regions(const PartitionRequest& request,
                                                             const std::vector<ScreenInterval>& intervals) {
  const std::vector<RateTreeNode> tree = buildPartitionRateTree(request.capability);
  return bisect(request, intervals, initialRatios(tree), CutAxes(tree.size(), CutAxis::LongerSide));
}

std::vector<std::vector<Rect>> BisectionPartitioner::bisect(const PartitionRequest& request,
                                                            const std::vector<ScreenInterval>& intervals,
                                                            const SplitRatios& ratios, const CutAxes& axes) {
  const std::vector<RateTreeNode> tree = buildPartitionRateTree(request.capability);
  axesUsed_.assign(tree.size(), CutAxis::LongerSide);
  request_ = &request;
  working_ = intervals;
  beginFrame(intervals);
  nodeItems_.assign(request.capability.size(), {});
  std::vector<std::vector<Rect>> out(request.capability.size());
  std::vector<uint32_t> all(intervals.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  split(tree, ratios, axes, 0, Rect{0, 0, request.frameWidth, request.frameHeight}, std::move(all), out);
  return out;
}

void BisectionPartitioner::split(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios, const CutAxes& axes,
                                 int32_t node, const Rect& region, std::vector<uint32_t> items,
                                 std::vector<std::vector<Rect>>& out) {
  const RateTreeNode& t = tree[static_cast<size_t>(node)];
  if (t.leafCount == 1) {
    out[t.firstLeaf].push_back(region);
    nodeItems_[t.firstLeaf] = std::move(items);
    return;
  }
  CutProblem p = cutProblem(tree, static_cast<size_t>(node), region, axes[static_cast<size_t>(node)], ratios);
  axesUsed_[static_cast<size_t>(node)] = p.alongX ? CutAxis::X : CutAxis::Y;
  p.items = &items;
  uint32_t cut = chooseCut(p, working_);
  cut = std::clamp(refine(p, cut, working_, items), p.minCut, p.maxCut);

  auto [l, r] = childRegions(p, cut);
  auto [left, right] = childItems(p, cut, working_, items);
  items.clear();
  items.shrink_to_fit();
  split(tree, ratios, axes, t.children[0], l, std::move(left), out);
  split(tree, ratios, axes, t.children[1], r, std::move(right), out);
}

}  // namespace sb::detail
