#pragma once
// The DPBP cut of one region, exactly as the GPU kernels compute it: integer weights,
// integer ratio, ties to the cut nearest the area-proportional one, then the smaller.
#include "partition/bisection.hpp"

namespace sb::detail {

/// Bucket arrays kept between cuts, so a partition does not allocate them per region.
struct DpbpCutScratch {
  std::vector<uint64_t> start, end, right;
};

uint32_t dpbpCut(const CutProblem& p, const std::vector<ScreenInterval>& intervals, const std::vector<uint32_t>& items,
                 DpbpCutScratch& scratch);

}  // namespace sb::detail
