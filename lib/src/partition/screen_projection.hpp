#pragma once
// Internal pieces of the projection that DPBP's refinement reuses.
#include <optional>
#include <vector>

#include "sortboth/partition.hpp"

namespace sb::detail {

/// The interval of one tree node, or nothing when it is off-screen.
std::optional<ScreenInterval> projectUnit(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width,
                                          uint32_t height, double k);

/// Tree nodes coarseLevels above the leaves (leaves where the tree is shallower), in draw order.
std::vector<uint32_t> selectUnits(const Scene& scene, uint32_t coarseLevels);

}  // namespace sb::detail
