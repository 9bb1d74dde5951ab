#pragma once
// DPBP on intervals the caller made (the depth-slab split maps eye-space depth onto one
// axis and reuses the whole machinery: buckets, prefix sums, rate tree, feedback).
#include <vector>

#include "sortboth/partition.hpp"

namespace sb::detail {

struct IntervalPartition {
  std::vector<std::vector<Rect>> rects;         ///< per node
  std::vector<std::vector<uint32_t>> items;     ///< per node: indices into the intervals
};

/// Runs DPBP over intervals in a request.frameWidth x request.frameHeight space (no
/// refinement: request.options.coarseLevels must be 0).
IntervalPartition dpbpOnIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals);

}  // namespace sb::detail
