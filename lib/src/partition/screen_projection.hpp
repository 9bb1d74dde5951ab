#pragma once
// Internal pieces of the projection that DPBP's refinement reuses.
#include <optional>
#include <vector>

#include "sortboth/partition.hpp"

namespace sb::detail {

/// Whether an interval's pixel box reaches rect r.
inline bool touches(const ScreenInterval& s, const Rect& r) {
  return s.x1 >= r.x && s.x0 < r.x + r.width && s.y1 >= r.y && s.y0 < r.y + r.height;
}

/// The interval of one tree node, or nothing when it is off-screen.
std::optional<ScreenInterval> projectUnit(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width,
                                          uint32_t height, double k);

/// The intervals of a leaf unit's cost cells that are on screen (unit = the leaf), appended
/// to out; with cells, each one's index into Scene::costCells is appended there too.
void projectCostCells(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width, uint32_t height, double k,
                      std::vector<ScreenInterval>& out, std::vector<uint32_t>* cells = nullptr);

/// Whether unit is a leaf whose group has cost cells.
bool hasCostCells(const Scene& scene, uint32_t unit);

/// Tree nodes coarseLevels above the leaves (leaves where the tree is shallower), in draw order.
std::vector<uint32_t> selectUnits(const Scene& scene, uint32_t coarseLevels);

}  // namespace sb::detail
