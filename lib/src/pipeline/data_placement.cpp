// Data placement: which render node of a cluster owns which draw groups when the model
// is distributed (docs/data-distribution.md), and the head's split by owner.
#include <numeric>

#include "pipeline/assignments.hpp"
#include "pipeline/group_runs.hpp"
#include "sortboth/error.hpp"
#include "sortboth/pipeline.hpp"

namespace sb {

DataPlacement parseDataPlacement(const std::string& text) {
  if (text == "replicated") return DataPlacement::Replicated;
  if (text == "distributed") return DataPlacement::Distributed;
  throw Error(ErrorCode::InvalidArgument, "unknown data placement '" + text + "' (known: replicated, distributed)");
}

const char* dataPlacementName(DataPlacement placement) {
  return placement == DataPlacement::Distributed ? "distributed" : "replicated";
}

std::string placementRefusal(PipelineMode mode, DataPlacement placement) {
  if (placement == DataPlacement::Replicated || usesDepthCompositing(mode)) return "";
  if (mode == PipelineMode::SortFirst) {
    return "distributed data needs clusters of several nodes: sort-first gives every tile to one node, which must hold "
           "the whole "
           "model (use sort-both-depth)";
  }
  return std::string("distributed data needs a depth mode (sort-both-depth or sort-last-depth): ") +
         pipelineModeName(mode) + "'s ILCA slabs follow the view, so every node would need every group";
}

namespace detail {

std::vector<GroupRange> runsByTriangles(std::span<const uint32_t> triangles, const std::vector<float>& capability) {
  const size_t n = capability.size();
  if (n == 0) throw Error(ErrorCode::InvalidArgument, "group runs: a cluster needs at least one node");
  const double total = std::accumulate(triangles.begin(), triangles.end(), 0.0);
  const double capacity = std::accumulate(capability.begin(), capability.end(), 0.0);
  std::vector<GroupRange> runs(n);
  double share = 0, done = 0;
  uint32_t g = 0;
  for (size_t j = 0; j < n; ++j) {
    share += capability[j] / capacity;
    runs[j].first = g;
    // A group goes to the run its middle falls in; the last run takes the rest.
    while (g < triangles.size() && (j + 1 == n || done + 0.5 * triangles[g] < share * total)) done += triangles[g++];
    runs[j].count = g - runs[j].first;
  }
  return runs;
}

}  // namespace detail

std::vector<GroupRange> ownedGroupRuns(const std::vector<DrawGroup>& groups,
                                       const std::vector<float>& clusterCapability) {
  std::vector<uint32_t> triangles;
  triangles.reserve(groups.size());
  for (const DrawGroup& g : groups) triangles.push_back(g.triangleCount());
  return detail::runsByTriangles(triangles, clusterCapability);
}

uint64_t heldMemoryBytes(const Scene& whole, GroupRange held) {
  if (whole.heldGroups) throw Error(ErrorCode::InvalidArgument, "heldMemoryBytes needs a scene that holds every group");
  std::vector<uint8_t> used(whole.vertices.size(), 0);
  uint64_t vertices = 0, indices = 0;
  for (uint32_t g = held.first; g < held.end() && g < whole.groups.size(); ++g) {
    const DrawGroup& group = whole.groups[g];
    indices += group.indexCount;
    for (uint32_t i = group.firstIndex; i < group.firstIndex + group.indexCount; ++i) {
      if (!used[whole.indices[i]]) {
        used[whole.indices[i]] = 1;
        ++vertices;
      }
    }
  }
  // Held in the scene once and in the device buffers again (indices twice there: the culled copy).
  return metadataMemoryBytes(whole) + 2 * vertices * sizeof(Vertex) + 3 * indices * sizeof(uint32_t);
}

std::vector<SlabAssignment> splitTileByOwner(const TileAssignment& tile, const std::vector<GroupRange>& owners) {
  std::vector<SlabAssignment> out(owners.size(), SlabAssignment{tile.tile, DepthSlab{}, {}});
  for (uint32_t g : tile.groups) {
    size_t j = 0;
    while (j < owners.size() && !owners[j].contains(g)) ++j;
    if (j == owners.size())
      throw Error(ErrorCode::Internal, "group " + std::to_string(g) + " has no owner in the cluster");
    out[j].groups.push_back(g);
  }
  return out;
}

}  // namespace sb
