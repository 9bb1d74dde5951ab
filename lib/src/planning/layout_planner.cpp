// Resource mapping (§6.3.6): the K that minimises the modelled server time for N nodes.
#include "sortboth/error.hpp"
#include "sortboth/performance_model.hpp"

namespace sb {

ClusterLayout LayoutPlan::layout() const { return {std::vector<uint32_t>(bestClusters, nodes / bestClusters)}; }

PipelineMode layoutMode(uint32_t clusters, uint32_t nodes) {
  return clusters == 1 ? PipelineMode::SortLast : clusters == nodes ? PipelineMode::SortFirst : PipelineMode::SortBoth;
}

LayoutPlan planLayout(const PerformanceModel& model, uint32_t nodes, uint32_t width, uint32_t height, uint64_t triangles,
                      const NetworkModel& network) {
  if (nodes == 0) throw Error(ErrorCode::InvalidArgument, "planner: needs at least one node");
  LayoutPlan plan;
  plan.nodes = nodes;
  for (uint32_t k = 1; k <= nodes; ++k) {
    if (nodes % k != 0) continue;
    plan.options.push_back({k, model.serverMs(layoutMode(k, nodes), k, nodes, width, height, triangles, network)});
  }
  size_t best = 0;
  for (size_t i = 1; i < plan.options.size(); ++i)
    if (plan.options[i].serverMs < plan.options[best].serverMs) best = i;
  plan.bestClusters = plan.options[best].clusters;
  return plan;
}

}  // namespace sb
