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

}  // namespace

constexpr uint32_t kPiecesPerGroup = 8;

SlabPartition partitionSlabs(const Scene& scene, const Camera& camera, uint32_t frameWidth, uint32_t frameHeight,
                             const Rect& tile, const std::vector<float>& weights, const std::vector<uint32_t>* groups) {
  const auto n = static_cast<uint32_t>(weights.size());
  checkNodeWeights(weights);
  if (n > kDepthBuckets) throw Error(ErrorCode::InvalidArgument, "at most " + std::to_string(kDepthBuckets) + " slabs");
  // Leaf units that are on screen and reach the tile, with their eye-distance range.
  std::vector<uint32_t> units;
  if (groups) {
    for (uint32_t g : *groups) {
      if (g >= scene.groups.size())
        throw Error(ErrorCode::InvalidArgument, "group " + std::to_string(g) + " does not exist");
    }
  }
  std::vector<char> wanted(scene.groups.size(), groups ? 0 : 1);
  if (groups)
    for (uint32_t g : *groups) wanted[g] = 1;
  for (uint32_t u : detail::selectUnits(scene, 0))
    if (wanted[scene.groupTree[u].firstGroup]) units.push_back(u);
  const glm::mat4 viewProjection = camera.viewProjection();
  // A unit with cost cells gives one item per cell that reaches the tile (its own depth
  // range and triangles, whole); others give one item of the unit, cut into pieces below.
  struct Item {
    uint32_t unit;
    float near, far;
    uint32_t weight;
    uint64_t triangles;
    uint32_t pieces;
  };
  std::vector<Item> items;
  float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
  auto addItem = [&](uint32_t unit, glm::vec2 range, uint32_t weight, uint64_t triangles, uint32_t pieces) {
    range = {std::max(range.x, camera.nearPlane), std::min(range.y, camera.farPlane)};
    if (range.x > range.y) return;  // wholly before near or beyond far: no fragments
    items.push_back({unit, range.x, range.y, weight, triangles, pieces});
    lo = std::min(lo, range.x);
    hi = std::max(hi, range.y);
  };
  std::vector<ScreenInterval> cellIntervals;
  std::vector<uint32_t> cellIndices;
  for (uint32_t u : units) {
    if (detail::hasCostCells(scene, u)) {
      cellIntervals.clear();
      cellIndices.clear();
      detail::projectCostCells(scene, u, viewProjection, frameWidth, frameHeight, 0.0, cellIntervals, &cellIndices);
      for (size_t i = 0; i < cellIntervals.size(); ++i) {
        if (!detail::touches(cellIntervals[i], tile)) continue;
        const CostCell& cell = scene.costCells[cellIndices[i]];
        addItem(u, camera.eyeDistanceRange(cell.bounds), cellIntervals[i].weight, cell.triangles, 1);
      }
      continue;
    }
    const auto s = detail::projectUnit(scene, u, viewProjection, frameWidth, frameHeight, 0.0);
    if (!s || !detail::touches(*s, tile)) continue;
    addItem(u, camera.eyeDistanceRange(scene.groupTree[u].box), s->weight, scene.groupTree[u].triangles,
            kPiecesPerGroup);
  }

  SlabPartition out;
  out.slabs.resize(n);
  out.groups.assign(n, {});
  out.triangles.assign(n, 0);
  if (items.empty() || !(hi > lo)) {
    // Nothing (or nothing with depth) to split: slab 0 takes everything, the rest are empty.
    out.slabs[0] = DepthSlab{};
    for (uint32_t i = 1; i < n; ++i)
      out.slabs[i] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
    for (const Item& it : items) {
      const GroupNode& node = scene.groupTree[it.unit];
      for (uint32_t g = node.firstGroup; g < node.firstGroup + node.groupCount; ++g) out.groups[0].push_back(g);
      out.triangles[0] += it.triangles;
    }
    std::sort(out.groups[0].begin(), out.groups[0].end());
    out.groups[0].erase(std::unique(out.groups[0].begin(), out.groups[0].end()), out.groups[0].end());
    out.trianglesInTile = out.triangles[0];
    return out;
  }
  // Depth onto the x axis of a kDepthBuckets x 1 "frame"; a margin keeps assignment conservative.
  const float scale = float(kDepthBuckets) / (hi - lo);
  const float margin = (hi - lo) * 1e-4f;
  auto bucket = [&](float d) {
    return static_cast<uint32_t>(std::clamp((d - lo) * scale, 0.0f, float(kDepthBuckets - 1)));
  };
  // A group item's depth range is cut into kPiecesPerGroup pieces sharing its weight: the
  // renderer culls runs of triangles per slab, so a group costs a slab only the part of
  // it that lies inside. A group still goes to every slab any of its pieces (or cells) reaches.
  std::vector<ScreenInterval> intervals;
  std::vector<uint32_t> itemOfPiece;
  for (size_t i = 0; i < items.size(); ++i) {
    const uint32_t pieces = items[i].pieces;
    const float step = (items[i].far - items[i].near) / float(pieces);
    const uint32_t weight = std::max(1u, items[i].weight / pieces);
    for (uint32_t p = 0; p < pieces; ++p) {
      const float near = items[i].near + step * float(p), far = p + 1 == pieces ? items[i].far : near + step;
      intervals.push_back(
          {static_cast<uint32_t>(intervals.size()), bucket(near - margin), bucket(far + margin), 0, 0, weight});
      itemOfPiece.push_back(static_cast<uint32_t>(i));
    }
  }
  PartitionRequest request{.frameWidth = kDepthBuckets, .frameHeight = 1, .capability = weights};
  // No cut search: on one axis it bought little (64 slabs of 1.45M triangles: estimated
  // imbalance 5.1 -> 4.1 %, which the heads' slab shares correct anyway) for most of the
  // split's time (8 -> 23 ms; a 2-slab tile 0.7 -> 1.0 ms), and the heads split inside
  // the frame's critical path.
  request.options.cutSearchMoves = 0;
  const detail::IntervalPartition split = detail::dpbpOnIntervals(request, intervals);

  // Slab j covers buckets [x, x + width); boundaries as window depths, computed once each.
  std::vector<std::pair<uint32_t, uint32_t>> spans(n);
  for (uint32_t j = 0; j < n; ++j) spans[j] = {split.rects[j][0].x, split.rects[j][0].x + split.rects[j][0].width};
  if (!std::is_sorted(spans.begin(), spans.end())) {
    throw Error(ErrorCode::Internal, "depth slabs out of order");  // the rate tree keeps leaf order
  }
  std::vector<float> boundary(n + 1);
  boundary[0] = -std::numeric_limits<float>::infinity();
  boundary[n] = std::numeric_limits<float>::infinity();
  for (uint32_t j = 1; j < n; ++j) boundary[j] = camera.windowDepth(lo + float(spans[j].first) / scale);
  double meanDepth = 0;
  for (const Item& it : items) meanDepth += it.far - it.near;
  meanDepth /= double(items.size());
  double predicted = 0, sum = 0;
  for (uint32_t j = 0; j < n; ++j) {
    out.slabs[j] = {boundary[j], boundary[j + 1]};
    std::vector<uint32_t> reached;
    double pieceTriangles = 0;  // what the renderer draws after culling runs: the pieces inside
    for (uint32_t piece : split.items[j]) {
      const Item& item = items[itemOfPiece[intervals[piece].unit]];
      reached.push_back(itemOfPiece[intervals[piece].unit]);
      pieceTriangles += double(item.triangles) / item.pieces;
    }
    std::sort(reached.begin(), reached.end());
    reached.erase(std::unique(reached.begin(), reached.end()), reached.end());
    for (uint32_t i : reached) {
      const GroupNode& node = scene.groupTree[items[i].unit];
      for (uint32_t g = node.firstGroup; g < node.firstGroup + node.groupCount; ++g) out.groups[j].push_back(g);
    }
    out.triangles[j] = static_cast<uint64_t>(std::llround(pieceTriangles));
    std::sort(out.groups[j].begin(), out.groups[j].end());
    out.groups[j].erase(std::unique(out.groups[j].begin(), out.groups[j].end()), out.groups[j].end());
    sum += double(out.triangles[j]);
    predicted += (double(spans[j].second - spans[j].first) / scale + meanDepth) / double(hi - lo);
  }
  for (const Item& it : items) out.trianglesInTile += it.triangles;
  out.overlapMeasured = out.trianglesInTile ? sum / double(out.trianglesInTile) : 1.0;
  out.overlapPredicted = predicted;
  out.imbalance = detail::loadImbalance(std::vector<double>(out.triangles.begin(), out.triangles.end()), weights);
  return out;
}

}  // namespace sb
