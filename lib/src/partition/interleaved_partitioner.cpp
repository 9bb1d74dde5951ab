// interleaved (Fig. 2.5): a fixed grid of about g tiles per node, dealt out so that
// neighbouring tiles go to different nodes; each node gets several rectangles.
#include <algorithm>
#include <cmath>

#include "sortboth/error.hpp"
#include "partition/region_partitioner.hpp"
#include "sortboth/partition.hpp"

namespace sb::detail {
namespace {

class InterleavedPartitioner final : public detail::RegionPartitioner {
 public:
  const char* name() const override { return "interleaved"; }

 protected:
  std::vector<std::vector<Rect>> regions(const PartitionRequest& request, const std::vector<ScreenInterval>&) override {
    const auto n = static_cast<uint32_t>(request.capability.size());
    const uint32_t w = request.frameWidth, h = request.frameHeight;
    const double tiles = double(n) * std::max(1u, request.options.granularity);
    uint32_t cols = std::clamp<uint32_t>(static_cast<uint32_t>(std::lround(std::sqrt(tiles * w / h))), 1, w);
    uint32_t rows = std::clamp<uint32_t>(static_cast<uint32_t>(std::ceil(tiles / cols)), 1, h);
    while (uint64_t{cols} * rows < n) {  // tiny frames: make sure every node gets a tile
      if (cols < w)
        ++cols;
      else if (rows < h)
        ++rows;
      else
        throw Error(ErrorCode::InvalidArgument, "frame too small for the tiles");
    }
    std::vector<std::vector<Rect>> out(n);
    for (uint32_t row = 0; row < rows; ++row) {
      for (uint32_t col = 0; col < cols; ++col) {
        const uint32_t x0 = w * col / cols, x1 = w * (col + 1) / cols, y0 = h * row / rows, y1 = h * (row + 1) / rows;
        if (x1 == x0 || y1 == y0) continue;
        // Raster order, shifted per row when rows would otherwise line up.
        out[(row * cols + col + (cols % n == 0 ? row : 0)) % n].push_back({x0, y0, x1 - x0, y1 - y0});
      }
    }
    for (const auto& rects : out) {
      if (rects.empty()) throw Error(ErrorCode::InvalidArgument, "frame too small: a node got no interleaved tile");
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Partitioner> makeInterleavedPartitioner() { return std::make_unique<InterleavedPartitioner>(); }

}  // namespace sb::detail
