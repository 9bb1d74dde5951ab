#pragma once
// DPBP on intervals the caller made (the depth-slab split maps eye-space depth onto one
// axis and reuses the whole machinery: buckets, prefix sums, rate tree, feedback).
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "partition/screen_projection.hpp"
#include "sortboth/partition.hpp"

namespace sb::detail {

struct IntervalPartition {
  std::vector<std::vector<Rect>> rects;      ///< per node
  std::vector<std::vector<uint32_t>> items;  ///< per node: indices into the intervals
};

struct FeedbackStart;

/// Runs DPBP over intervals in a request.frameWidth x request.frameHeight space (no
/// refinement: request.options.coarseLevels must be 0); `warm` is the warm-start state
/// it reads and updates (PartitionOptions::warmStart).
IntervalPartition dpbpOnIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals,
                                  std::optional<FeedbackStart>& warm);
/// The same without a warm start kept between calls.
IntervalPartition dpbpOnIntervals(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals);

/// dpbp-gpu whose passes' archive (pairs of every pass of a submission) may take up to
/// archiveBytes (more passes than fit run in several submissions) and whose pair buffers
/// start at pairCapacity (doubled when a frame needs more). Tests make both tiny.
constexpr uint64_t kDpbpGpuArchiveBytes = uint64_t{1} << 30;
std::unique_ptr<Partitioner> makeDpbpGpuPartitioner(VulkanDevice& device, uint64_t archiveBytes, uint64_t pairCapacity);

}  // namespace sb::detail
