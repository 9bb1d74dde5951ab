#pragma once
// Contiguous runs of a group list by triangle count in proportion to capability: the
// cut both the depth modes' per-tile object split and distributed ownership make.
#include <cstdint>
#include <span>
#include <vector>

#include "sortboth/scene.hpp"

namespace sb::detail {

/// Run j of the list for node j; triangles[i]: the i-th listed group's triangles.
std::vector<GroupRange> runsByTriangles(std::span<const uint32_t> triangles, const std::vector<float>& capability);

}  // namespace sb::detail
