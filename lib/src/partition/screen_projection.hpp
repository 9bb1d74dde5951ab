#pragma once
// The projection of draw-group units to screen intervals that every partitioner takes as
// input, and the pieces of it that DPBP's refinement reuses.
#include <cstdint>
#include <optional>
#include <vector>

#include "sortboth/partition.hpp"

namespace sb {

/// The screen footprint of one partition unit (a group or a coarse tree node): inclusive
/// pixel columns x0..x1 and rows y0..y1, clipped to the frame. Computed once per frame on
/// the host by projectUnits() and fed unchanged to every algorithm, CPU and GPU alike, so
/// both see bit-identical input.
struct ScreenInterval {
  uint32_t unit;  ///< index into Scene::groupTree
  uint32_t x0, x1, y0, y1;
  uint32_t weight;  ///< triangles + round(k * pixels of the interval), saturated
};

/// Projects the units (tree nodes coarseLevels above the leaves) to clipped pixel
/// intervals; units entirely off-screen or outside near/far are dropped. With
/// options.costCells a leaf with cells gives one interval per on-screen cell.
std::vector<ScreenInterval> projectUnits(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                         const PartitionOptions& options);

}  // namespace sb

namespace sb::detail {

/// Whether an interval's pixel box reaches rect r.
inline bool touches(const ScreenInterval& s, const Rect& r) {
  return s.x1 >= r.x && s.x0 < r.x + r.width && s.y1 >= r.y && s.y0 < r.y + r.height;
}

/// The interval of one tree node, or nothing when it is off-screen.
std::optional<ScreenInterval> projectUnit(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection,
                                          uint32_t width, uint32_t height, double k);

/// The intervals of a leaf unit's cost cells that are on screen (unit = the leaf), appended
/// to out; with cells, each one's index into Scene::costCells is appended there too.
void projectCostCells(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width,
                      uint32_t height, double k, std::vector<ScreenInterval>& out,
                      std::vector<uint32_t>* cells = nullptr);

/// Whether unit is a leaf whose group has cost cells.
bool hasCostCells(const Scene& scene, uint32_t unit);

/// Tree nodes coarseLevels above the leaves (leaves where the tree is shallower), in draw order.
std::vector<uint32_t> selectUnits(const Scene& scene, uint32_t coarseLevels);

}  // namespace sb::detail
