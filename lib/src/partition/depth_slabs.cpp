// ILCA's slab decomposition (§5.3): each group's eye-distance interval becomes a bucket
// interval on one axis, and DPBP over that axis gives slabs balanced by capability.
// Boundaries are eye distances turned into window depths once, so the two neighbours of
// a boundary get the identical float.
#include <algorithm>
#include <cmath>
#include <string>

#include "partition/dpbp.hpp"
#include "partition/partition_rate_tree.hpp"
#include "partition/screen_projection.hpp"
#include "sortboth/error.hpp"
#include "sortboth/slabs.hpp"
#include "support/statistics.hpp"

namespace sb {
namespace {

constexpr uint32_t kDepthBuckets = 4096;
// A group's depth range is cut into this many slices sharing its weight: the renderer
// culls runs of triangles per slab, so a group costs a slab only the part inside it.
constexpr uint32_t kDepthSlicesPerGroup = 8;

// A unit with cost cells gives one item per cell that reaches the tile (its own depth
// range and triangles, whole); others give one item of the unit, cut into slices later.
struct DepthItem {
  uint32_t unit;
  float near, far;
  uint32_t weight;
  uint64_t triangles;
  uint32_t slices;
};

struct DepthItems {
  std::vector<DepthItem> items;
  float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();

  void add(const Camera& camera, const DepthItem& item) {
    const float near = std::max(item.near, camera.nearPlane), far = std::min(item.far, camera.farPlane);
    if (near > far) return;  // wholly before near or beyond far: no fragments
    items.push_back({item.unit, near, far, item.weight, item.triangles, item.slices});
    lo = std::min(lo, near);
    hi = std::max(hi, far);
  }
};

// The leaf units (of `groups`, or all) that are on screen and reach the tile, with their
// eye-distance ranges.
DepthItems depthItems(const Scene& scene, const Camera& camera, uint32_t frameWidth, uint32_t frameHeight,
                      const Rect& tile, const std::vector<uint32_t>* groups) {
  std::vector<char> wanted(scene.groups.size(), groups ? 0 : 1);
  if (groups) {
    for (uint32_t g : *groups) {
      if (g >= scene.groups.size())
        throw Error(ErrorCode::InvalidArgument, "group " + std::to_string(g) + " does not exist");
      wanted[g] = 1;
    }
  }
  const glm::mat4 viewProjection = camera.viewProjection();
  DepthItems out;
  std::vector<ScreenInterval> cellIntervals;
  std::vector<uint32_t> cellIndices;
  for (uint32_t u : detail::selectUnits(scene, 0)) {
    if (!wanted[scene.groupTree[u].firstGroup]) continue;
    if (detail::hasCostCells(scene, u)) {
      cellIntervals.clear();
      cellIndices.clear();
      detail::projectCostCells(scene, u, viewProjection, frameWidth, frameHeight, 0.0, cellIntervals, &cellIndices);
      for (size_t i = 0; i < cellIntervals.size(); ++i) {
        if (!detail::touches(cellIntervals[i], tile)) continue;
        const CostCell& cell = scene.costCells[cellIndices[i]];
        const glm::vec2 range = camera.eyeDistanceRange(cell.bounds);
        out.add(camera, {u, range.x, range.y, cellIntervals[i].weight, cell.triangles, 1});
      }
      continue;
    }
    const auto s = detail::projectUnit(scene, u, viewProjection, frameWidth, frameHeight, 0.0);
    if (!s || !detail::touches(*s, tile)) continue;
    const glm::vec2 range = camera.eyeDistanceRange(scene.groupTree[u].box);
    out.add(camera, {u, range.x, range.y, s->weight, scene.groupTree[u].triangles, kDepthSlicesPerGroup});
  }
  return out;
}

// The sorted, unique groups of the items' units.
void appendGroups(const Scene& scene, const std::vector<DepthItem>& items, const std::vector<uint32_t>& which,
                  std::vector<uint32_t>& groups) {
  for (uint32_t i : which) {
    const GroupNode& node = scene.groupTree[items[i].unit];
    for (uint32_t g = node.firstGroup; g < node.firstGroup + node.groupCount; ++g) groups.push_back(g);
  }
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
}

// Nothing (or nothing with depth) to split: slab 0 takes everything, the rest are empty.
SlabPartition everythingInTheFirstSlab(const Scene& scene, const DepthItems& depth, uint32_t n) {
  SlabPartition out;
  out.slabs.assign(n, {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()});
  out.slabs[0] = DepthSlab{};
  out.groups.assign(n, {});
  out.triangles.assign(n, 0);
  std::vector<uint32_t> all(depth.items.size());
  for (uint32_t i = 0; i < all.size(); ++i) {
    all[i] = i;
    out.triangles[0] += depth.items[i].triangles;
  }
  appendGroups(scene, depth.items, all, out.groups[0]);
  out.trianglesInTile = out.triangles[0];
  return out;
}

// Depth onto the x axis of a kDepthBuckets x 1 "frame": each item's slices as intervals
// (unit = the slice's index), itemOfSlice[s] its item. A margin keeps assignment
// conservative; a group still goes to every slab any of its slices (or cells) reaches.
struct DepthAxis {
  float lo, scale;
  std::vector<ScreenInterval> intervals;
  std::vector<uint32_t> itemOfSlice;
};

DepthAxis depthAxis(const DepthItems& depth) {
  DepthAxis axis{depth.lo, float(kDepthBuckets) / (depth.hi - depth.lo), {}, {}};
  const float margin = (depth.hi - depth.lo) * 1e-4f;
  const auto bucket = [&](float d) {
    return static_cast<uint32_t>(std::clamp((d - axis.lo) * axis.scale, 0.0f, float(kDepthBuckets - 1)));
  };
  for (size_t i = 0; i < depth.items.size(); ++i) {
    const DepthItem& item = depth.items[i];
    const float step = (item.far - item.near) / float(item.slices);
    const uint32_t weight = std::max(1u, item.weight / item.slices);
    for (uint32_t p = 0; p < item.slices; ++p) {
      const float near = item.near + step * float(p), far = p + 1 == item.slices ? item.far : near + step;
      axis.intervals.push_back(
          {static_cast<uint32_t>(axis.intervals.size()), bucket(near - margin), bucket(far + margin), 0, 0, weight});
      axis.itemOfSlice.push_back(static_cast<uint32_t>(i));
    }
  }
  return axis;
}

// Each slab's boundaries (window depths computed once, shared by neighbours), groups,
// triangles after run culling, and the overlap and imbalance of the split.
SlabPartition slabsFromSplit(const Scene& scene, const Camera& camera, const DepthItems& depth, const DepthAxis& axis,
                             const detail::IntervalPartition& split, const std::vector<float>& weights) {
  const auto n = static_cast<uint32_t>(weights.size());
  std::vector<std::pair<uint32_t, uint32_t>> spans(n);  // slab j covers buckets [first, second)
  for (uint32_t j = 0; j < n; ++j) spans[j] = {split.rects[j][0].x, split.rects[j][0].x + split.rects[j][0].width};
  if (!std::is_sorted(spans.begin(), spans.end())) {
    throw Error(ErrorCode::Internal, "depth slabs out of order");  // the rate tree keeps leaf order
  }
  std::vector<float> boundary(n + 1);
  boundary[0] = -std::numeric_limits<float>::infinity();
  boundary[n] = std::numeric_limits<float>::infinity();
  for (uint32_t j = 1; j < n; ++j) boundary[j] = camera.windowDepth(axis.lo + float(spans[j].first) / axis.scale);
  double meanDepth = 0;
  for (const DepthItem& it : depth.items) meanDepth += it.far - it.near;
  meanDepth /= double(depth.items.size());
  SlabPartition out;
  out.slabs.resize(n);
  out.groups.assign(n, {});
  out.triangles.assign(n, 0);
  double predicted = 0, sum = 0;
  for (uint32_t j = 0; j < n; ++j) {
    out.slabs[j] = {boundary[j], boundary[j + 1]};
    std::vector<uint32_t> reached;
    double sliceTriangles = 0;  // what the renderer draws after culling runs: the slices inside
    for (uint32_t slice : split.items[j]) {
      const uint32_t i = axis.itemOfSlice[axis.intervals[slice].unit];
      reached.push_back(i);
      sliceTriangles += double(depth.items[i].triangles) / depth.items[i].slices;
    }
    std::sort(reached.begin(), reached.end());
    reached.erase(std::unique(reached.begin(), reached.end()), reached.end());
    appendGroups(scene, depth.items, reached, out.groups[j]);
    out.triangles[j] = static_cast<uint64_t>(std::llround(sliceTriangles));
    sum += double(out.triangles[j]);
    predicted += (double(spans[j].second - spans[j].first) / axis.scale + meanDepth) / double(depth.hi - depth.lo);
  }
  for (const DepthItem& it : depth.items) out.trianglesInTile += it.triangles;
  out.overlapMeasured = out.trianglesInTile ? sum / double(out.trianglesInTile) : 1.0;
  out.overlapPredicted = predicted;
  out.imbalance = detail::loadImbalance(std::vector<double>(out.triangles.begin(), out.triangles.end()), weights);
  return out;
}

}  // namespace

SlabPartition partitionSlabs(const Scene& scene, const Camera& camera, uint32_t frameWidth, uint32_t frameHeight,
                             const Rect& tile, const std::vector<float>& weights, const std::vector<uint32_t>* groups) {
  const auto n = static_cast<uint32_t>(weights.size());
  checkNodeWeights(weights);
  if (n > kDepthBuckets) throw Error(ErrorCode::InvalidArgument, "at most " + std::to_string(kDepthBuckets) + " slabs");
  const DepthItems depth = depthItems(scene, camera, frameWidth, frameHeight, tile, groups);
  if (depth.items.empty() || !(depth.hi > depth.lo)) return everythingInTheFirstSlab(scene, depth, n);
  const DepthAxis axis = depthAxis(depth);
  PartitionRequest request{.frameWidth = kDepthBuckets, .frameHeight = 1, .capability = weights};
  // No cut search: on one axis it buys little that the heads' slab shares would not
  // correct anyway, for most of the split's time, inside the frame's critical path.
  request.options.cutSearchMoves = 0;
  return slabsFromSplit(scene, camera, depth, axis, detail::dpbpOnIntervals(request, axis.intervals), weights);
}

}  // namespace sb
