#pragma once
// Local search on single cuts after the DPBP feedback passes (shared by CPU and GPU).
#include "partition/bisection.hpp"

namespace sb::detail {

/// Runs the search from each start (passes of one DPBP frame, best first; none from
/// coarse-unit refinement): moves cuts of small subtrees (up to n / 4 tiles, 2..8) above
/// the most and the least loaded node while that lowers the imbalance, at most
/// request.options.cutSearchMoves * n moves; then, with cutSearchEscalate, lets the best
/// one also move larger subtrees' cuts when stuck. Returns the best start, updated.
PassResult searchCuts(const std::vector<RateTreeNode>& tree, const PartitionRequest& request,
                      std::vector<PassResult> starts);

}  // namespace sb::detail
