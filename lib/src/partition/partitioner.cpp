// The common part of every partitioner: checks, projection, group lists, metrics, and
// the registry that picks an algorithm by name.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include "partition/bisection.hpp"
#include "partition/partition_rate_tree.hpp"
#include "partition/region_partitioner.hpp"
#include "partition/screen_projection.hpp"
#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/screen_cost_map.hpp"
#include "support/statistics.hpp"
#include "support/stopwatch.hpp"

namespace sb {

namespace {

// Units per node when the algorithm did not track them: every unit touching a rect.
std::vector<std::vector<uint32_t>> assignByOverlap(const std::vector<std::vector<Rect>>& rects,
                                                   const std::vector<ScreenInterval>& intervals) {
  std::vector<std::vector<uint32_t>> items(rects.size());
  for (size_t j = 0; j < rects.size(); ++j) {
    for (uint32_t i = 0; i < intervals.size(); ++i) {
      if (std::any_of(rects[j].begin(), rects[j].end(),
                      [&](const Rect& r) { return detail::touches(intervals[i], r); }))
        items[j].push_back(i);
    }
  }
  return items;
}

// Each interval as p x p pieces of its box sharing its weight (at least 1 each); the
// intervals of cost cells stay whole.
std::vector<ScreenInterval> cutIntoSubBoxes(const Scene& scene, const std::vector<ScreenInterval>& intervals,
                                            uint32_t p, bool costCells) {
  std::vector<ScreenInterval> pieces;
  pieces.reserve(intervals.size() * p * p);
  for (const ScreenInterval& s : intervals) {
    if (costCells && detail::hasCostCells(scene, s.unit)) {
      pieces.push_back(s);
      continue;
    }
    const uint32_t w = s.x1 - s.x0 + 1, h = s.y1 - s.y0 + 1;
    const uint32_t px = std::min(p, w), py = std::min(p, h);
    const uint32_t weight = std::max(1u, s.weight / (px * py));
    for (uint32_t j = 0; j < py; ++j)
      for (uint32_t i = 0; i < px; ++i) {
        pieces.push_back({s.unit, s.x0 + w * i / px, s.x0 + w * (i + 1) / px - 1, s.y0 + h * j / py,
                          s.y0 + h * (j + 1) / py - 1, weight});
      }
  }
  return pieces;
}

// The request as every algorithm sees it, checked: a camera, a scene, a frame of at
// least one pixel per node, positive capabilities (one per node when none are given).
PartitionRequest checkedRequest(const PartitionRequest& original, const Partitioner& partitioner) {
  if (!original.camera || !original.scene)
    throw Error(ErrorCode::InvalidArgument, "partition: camera and scene are required");
  if (original.frameWidth == 0 || original.frameHeight == 0)
    throw Error(ErrorCode::InvalidArgument, "partition: empty frame");
  PartitionRequest request = original;
  if (request.options.warmStart && !partitioner.capabilities().warmStart) {
    throw Error(ErrorCode::InvalidArgument,
                std::string("partitioner ") + partitioner.name() + " cannot warm-start (dpbp and dpbp-gpu can)");
  }
  if (request.capability.empty()) request.capability.assign(std::max(1u, request.nodes), 1.0f);
  checkNodeWeights(request.capability);
  const uint64_t n = request.capability.size();
  if (uint64_t{request.frameWidth} * request.frameHeight < n) {
    throw Error(ErrorCode::InvalidArgument, "a " + std::to_string(request.frameWidth) + "x" +
                                                std::to_string(request.frameHeight) + " frame is too small for " +
                                                std::to_string(n) + " tiles");
  }
  return request;
}

// The projected units, each weighed by the learnt screen cost map where one fits the frame.
std::vector<ScreenInterval> weighedUnits(const PartitionRequest& request) {
  std::vector<ScreenInterval> projected =
      projectUnits(*request.scene, *request.camera, request.frameWidth, request.frameHeight, request.options);
  if (const ScreenCostMap* map = request.costMap;
      map && map->frameWidth() == request.frameWidth && map->frameHeight() == request.frameHeight) {
    for (ScreenInterval& s : projected) {
      const double weight = std::round(double(s.weight) * map->factorAt((s.x0 + s.x1) / 2, (s.y0 + s.y1) / 2));
      s.weight = static_cast<uint32_t>(std::clamp(weight, 1.0, double(UINT32_MAX / 64)));
    }
  }
  return projected;
}

// Each node's rectangles, groups (sorted, once each), triangles and estimated cost.
std::vector<NodeWork> nodeWork(const Scene& scene, const std::vector<std::vector<Rect>>& rects,
                               const std::vector<std::vector<uint32_t>>& items,
                               const std::vector<ScreenInterval>& working) {
  std::vector<NodeWork> nodes(rects.size());
  // listedBy[g] = j + 1 once group g is in node j's list: pieces of one unit (and
  // overlapping units) list a group once without sorting the duplicates.
  std::vector<uint32_t> listedBy(scene.groups.size(), 0);
  for (size_t j = 0; j < nodes.size(); ++j) {
    NodeWork& work = nodes[j];
    work.rects = rects[j];
    const auto mark = static_cast<uint32_t>(j + 1);
    for (uint32_t i : items[j]) {
      const GroupNode& unit = scene.groupTree[working[i].unit];
      for (uint32_t g = unit.firstGroup; g < unit.firstGroup + unit.groupCount; ++g) {
        if (listedBy[g] != mark) {
          listedBy[g] = mark;
          work.groups.push_back(g);
        }
      }
      work.cost += working[i].weight;
    }
    std::sort(work.groups.begin(), work.groups.end());
    for (uint32_t g : work.groups) work.triangles += scene.groups[g].triangleCount();
  }
  return nodes;
}

// The metrics every algorithm is measured by: per unit on screen, whole boxes (Eq. 4.1.6
// predicts the overlap of group lists), the measured overlap and the imbalances.
void measure(const PartitionRequest& request, const std::vector<ScreenInterval>& projected, Partition& result) {
  const Scene& scene = *request.scene;
  PartitionMetrics& m = result.metrics;
  PartitionOptions wholeUnits = request.options;
  wholeUnits.costCells = false;
  const std::vector<ScreenInterval> units =
      request.options.costCells
          ? projectUnits(scene, *request.camera, request.frameWidth, request.frameHeight, wholeUnits)
          : projected;
  m.unitsInFrame = static_cast<uint32_t>(units.size());
  for (const ScreenInterval& s : units) {
    m.trianglesInFrame += scene.groupTree[s.unit].triangles;
    m.meanBoxWidth += s.x1 - s.x0 + 1;
    m.meanBoxHeight += s.y1 - s.y0 + 1;
  }
  if (!units.empty()) {
    m.meanBoxWidth /= double(units.size());
    m.meanBoxHeight /= double(units.size());
  }
  const size_t n = result.nodes.size();
  std::vector<double> triangles(n), cost(n);
  double sumTriangles = 0, predicted = 0;
  for (size_t j = 0; j < n; ++j) {
    triangles[j] = double(result.nodes[j].triangles);
    cost[j] = result.nodes[j].cost;
    sumTriangles += triangles[j];
    m.listBytes += 4 * result.nodes[j].groups.size() + 16 * result.nodes[j].rects.size();
    // Eq. 4.1.6 summed over regions: expected regions a box of the mean size touches.
    for (const Rect& r : result.nodes[j].rects) predicted += (r.width + m.meanBoxWidth) * (r.height + m.meanBoxHeight);
  }
  m.overlapMeasured = m.trianglesInFrame ? sumTriangles / double(m.trianglesInFrame) : 1.0;
  m.overlapPredicted = predicted / (double(request.frameWidth) * double(request.frameHeight));
  m.imbalanceTriangles = detail::loadImbalance(triangles, request.capability);
  m.imbalanceCost = detail::loadImbalance(cost, request.capability);
}

}  // namespace

Partition detail::RegionPartitioner::partition(const PartitionRequest& original) {
  const PartitionRequest request = checkedRequest(original, *this);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ScreenInterval> projected = weighedUnits(request);
  const uint32_t pieces = request.options.subBoxesPerAxis;
  const std::vector<ScreenInterval> intervals =
      pieces > 1 ? cutIntoSubBoxes(*request.scene, projected, pieces, request.options.costCells) : projected;
  const std::vector<std::vector<Rect>> rects = regions(request, intervals);
  const std::optional<detail::UnitListing> listing = unitListing();
  const std::vector<ScreenInterval>& working = listing ? *listing->intervals : intervals;
  std::vector<std::vector<uint32_t>> overlapItems;
  if (!listing) overlapItems = assignByOverlap(rects, intervals);
  Partition result;
  result.nodes = nodeWork(*request.scene, rects, listing ? *listing->nodeItems : overlapItems, working);
  result.metrics.partitionMs = detail::msSince(start);
  measure(request, projected, result);
  return result;
}

}  // namespace sb
