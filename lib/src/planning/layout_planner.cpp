// Resource mapping (§6.3.6): the K that minimises the modelled server time for N nodes,
// among the layouts whose nodes can hold their part of the model.
#include <algorithm>
#include <cmath>
#include <memory>
#include <fmt/core.h>

#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/performance_model.hpp"

namespace sb {

ClusterLayout LayoutPlan::layout() const { return {std::vector<uint32_t>(bestClusters, nodes / bestClusters)}; }

const LayoutPlan::Option& LayoutPlan::best() const {
  for (const Option& o : options)
    if (o.clusters == bestClusters) return o;
  throw Error(ErrorCode::Internal, "layout plan without its best option");
}

uint64_t NodeMemory::nodeBytes(uint32_t n, DataPlacement placement) const {
  const uint64_t model = placement == DataPlacement::Distributed && n > 1 ? modelBytes / n + metadataBytes : modelBytes;
  return model + overheadBytes;
}

double ownerImbalance(const Scene& metadata, uint32_t clusters, uint32_t nodes, const std::vector<Camera>& cameras,
                      uint32_t width, uint32_t height) {
  if (clusters == 0 || nodes % clusters != 0)
    throw Error(ErrorCode::InvalidArgument, "ownerImbalance: K must divide N");
  const uint32_t n = nodes / clusters;
  const std::vector<GroupRange> owners = ownedGroupRuns(metadata.groups, std::vector<float>(n, 1.0f));
  const std::unique_ptr<Partitioner> dpbp = makeDpbpPartitioner(ComputeDevice::Cpu, nullptr);
  std::vector<double> ratios;
  for (const Camera& camera : cameras) {
    const Partition partition = dpbp->partition({.frameWidth = width,
                                                 .frameHeight = height,
                                                 .camera = &camera,
                                                 .scene = &metadata,
                                                 .capability = std::vector<float>(clusters, float(n)),
                                                 .options = pipelinePartitionOptions()});
    double slowest = 0, sum = 0;
    for (const NodeWork& tile : partition.nodes) {
      std::vector<double> perOwner(n, 0.0);
      for (uint32_t g : tile.groups) {
        size_t j = 0;
        while (j + 1 < n && !owners[j].contains(g)) ++j;
        perOwner[j] += metadata.groups[g].triangleCount();
      }
      for (double t : perOwner) {
        slowest = std::max(slowest, t);
        sum += t;
      }
    }
    if (sum > 0) ratios.push_back(slowest * nodes / sum);
  }
  if (ratios.empty()) return 1.0;
  std::sort(ratios.begin(), ratios.end());
  return ratios[ratios.size() / 2];
}

NodeMemory nodeMemoryOf(const Scene& scene) {
  // The renderer's buffers: vertices, indices and the culled copy of the indices.
  const uint64_t buffers = scene.vertices.size() * sizeof(Vertex) + 2 * scene.indices.size() * sizeof(uint32_t);
  return {.modelBytes = scene.memoryBytes() + buffers, .metadataBytes = metadataMemoryBytes(scene)};
}

PipelineMode layoutMode(uint32_t clusters, uint32_t nodes) {
  return clusters == 1 ? PipelineMode::SortLast : clusters == nodes ? PipelineMode::SortFirst : PipelineMode::SortBoth;
}

LayoutPlan planLayout(const PerformanceModel& model, uint32_t nodes, uint32_t width, uint32_t height,
                      uint64_t triangles, const NetworkModel& network, const NodeMemory& memory) {
  if (nodes == 0) throw Error(ErrorCode::InvalidArgument, "planner: needs at least one node");
  LayoutPlan plan;
  plan.nodes = nodes;
  const auto mb = [](uint64_t bytes) { return fmt::format("{:.0f} MB", double(bytes) / 1e6); };
  for (uint32_t k = 1; k <= nodes; ++k) {
    if (nodes % k != 0) continue;
    const uint32_t n = nodes / k;
    LayoutPlan::Option option{.clusters = k, .serverMs = 0, .mode = layoutMode(k, nodes)};
    if (memory.modelBytes > 0) option.nodeBytes = memory.nodeBytes(n, DataPlacement::Replicated);
    if (memory.budgetBytes > 0 && option.nodeBytes > memory.budgetBytes) {
      const uint64_t shared = memory.nodeBytes(n, DataPlacement::Distributed);
      if (n == 1) {
        option.infeasible =
            "every node holds the whole model: " + mb(option.nodeBytes) + " > " + mb(memory.budgetBytes);
      } else if (shared > memory.budgetBytes) {
        option.infeasible =
            "even a 1/" + std::to_string(n) + " share needs " + mb(shared) + " > " + mb(memory.budgetBytes);
      } else {  // the model spread over each cluster, composited by depth
        option.mode = k == 1 ? PipelineMode::SortLastDepth : PipelineMode::SortBothDepth;
        option.data = DataPlacement::Distributed;
        option.nodeBytes = shared;
      }
    }
    // A distributed layout's slowest node is the owner most of its tile falls on.
    const double owners = option.data == DataPlacement::Distributed && memory.ownerImbalance
                              ? model.renderImbalance * memory.ownerImbalance(k)
                              : 0.0;
    option.serverMs = option.infeasible.empty()
                          ? model.serverMs(option.mode, k, nodes, width, height, triangles, network, owners)
                          : std::nan("");
    plan.options.push_back(option);
  }
  const LayoutPlan::Option* best = nullptr;
  for (const LayoutPlan::Option& o : plan.options)
    if (o.infeasible.empty() && (!best || o.serverMs < best->serverMs)) best = &o;
  if (!best) {
    throw Error(ErrorCode::InvalidArgument, "no layout of " + std::to_string(nodes) + " nodes fits in " +
                                                mb(memory.budgetBytes) +
                                                " per node: " + plan.options.front().infeasible);
  }
  plan.bestClusters = best->clusters;
  return plan;
}

}  // namespace sb
