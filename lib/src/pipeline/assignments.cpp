// The client's tile assignments, the head's slab assignments, and their wire format
// (little-endian 32-bit words: the rectangle, the slab's two floats bit for bit, then
// the group IDs).
#include <bit>
#include <cstring>
#include <numeric>

#include "pipeline/assignments.hpp"
#include "pipeline/group_runs.hpp"
#include "sortboth/error.hpp"
#include "sortboth/pipeline.hpp"

namespace sb {
namespace {

std::vector<uint8_t> toBytes(const std::vector<uint32_t>& words) {
  std::vector<uint8_t> bytes(words.size() * 4);
  std::memcpy(bytes.data(), words.data(), bytes.size());
  return bytes;
}

std::vector<uint32_t> toWords(std::span<const uint8_t> bytes, size_t headerWords, const char* what) {
  if (bytes.size() < headerWords * 4 || bytes.size() % 4 != 0)
    throw Error(ErrorCode::Transport, std::string("malformed ") + what);
  std::vector<uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

}  // namespace

std::vector<uint8_t> TileAssignment::encode() const {
  std::vector<uint32_t> words{tile.x, tile.y, tile.width, tile.height};
  words.insert(words.end(), groups.begin(), groups.end());
  return toBytes(words);
}

TileAssignment TileAssignment::decode(std::span<const uint8_t> bytes) {
  const std::vector<uint32_t> w = toWords(bytes, 4, "tile assignment from the client");
  return {Rect{w[0], w[1], w[2], w[3]}, std::vector<uint32_t>(w.begin() + 4, w.end())};
}

std::vector<uint8_t> SlabAssignment::encode() const {
  std::vector<uint32_t> words{
      tile.x, tile.y, tile.width, tile.height, std::bit_cast<uint32_t>(slab.front), std::bit_cast<uint32_t>(slab.back)};
  words.insert(words.end(), groups.begin(), groups.end());
  return toBytes(words);
}

SlabAssignment SlabAssignment::decode(std::span<const uint8_t> bytes) {
  const std::vector<uint32_t> w = toWords(bytes, 6, "slab assignment from the cluster head");
  return {Rect{w[0], w[1], w[2], w[3]}, DepthSlab{std::bit_cast<float>(w[4]), std::bit_cast<float>(w[5])},
          std::vector<uint32_t>(w.begin() + 6, w.end())};
}

PartitionOptions pipelinePartitionOptions() {
  PartitionOptions options;
  options.subBoxesPerAxis = 4;  // for scenes without cost cells
  options.costCells = true;
  // One DPBP pass per frame, the feedback carried from frame to frame, no cut search: the
  // client's partition is on the frame's critical path, and more passes per frame bought
  // no server time in the virtual cluster for several times the client's (docs/partitioning.md).
  options.feedbackPasses = 0;
  options.warmStart = true;
  options.cutSearchMoves = 0;
  return options;
}

std::vector<SlabAssignment> splitTile(const Scene& scene, const Camera& camera, uint32_t frameWidth,
                                      uint32_t frameHeight, const TileAssignment& tile,
                                      const std::vector<float>& nodeWeights, PipelineMode mode) {
  const size_t n = nodeWeights.size();
  if (n == 0) throw Error(ErrorCode::InvalidArgument, "splitTile: a cluster needs at least one node");
  std::vector<SlabAssignment> out(n, SlabAssignment{tile.tile, DepthSlab{}, {}});
  if (n == 1) {
    out[0].groups = tile.groups;
  } else if (usesDepthCompositing(mode)) {
    // Object split: contiguous runs of the (ascending) group list, sized by triangles in
    // proportion to capability. Node j then holds earlier groups than node j + 1, so the
    // depth composite's tie rule (lower layer wins) matches the single render's draw order.
    std::vector<uint32_t> triangles;
    triangles.reserve(tile.groups.size());
    for (uint32_t g : tile.groups) triangles.push_back(scene.groups.at(g).triangleCount());
    const std::vector<GroupRange> runs =
        detail::runsByTriangles(triangles, nodeWeights);  // the cut of distributed ownership
    for (size_t j = 0; j < n; ++j)
      out[j].groups.assign(tile.groups.begin() + runs[j].first, tile.groups.begin() + runs[j].end());
  } else {
    SlabPartition split = partitionSlabs(scene, camera, frameWidth, frameHeight, tile.tile, nodeWeights, &tile.groups);
    for (size_t j = 0; j < n; ++j) {
      out[j].slab = split.slabs[j];
      out[j].groups = std::move(split.groups[j]);
    }
  }
  return out;
}

}  // namespace sb
