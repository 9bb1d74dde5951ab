#pragma once
// Local search on single cuts after the DPBP feedback passes (shared by CPU and GPU).
#include "partition/bisection.hpp"

namespace sb::detail {

/// Moves cuts of small subtrees (up to n / 4 tiles, 2..8) above the most and the least loaded node
/// while that lowers the imbalance, at most request.options.cutSearchMoves * n moves; the
/// pass must come from DPBP without coarse-unit refinement. Updates rects and items.
void searchCuts(const std::vector<RateTreeNode>& tree, const PartitionRequest& request, PassResult& pass);

}  // namespace sb::detail
