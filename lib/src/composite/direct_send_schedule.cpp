// direct-send: the tile is cut into n strips, position p owns strip p; every rank sends
// each strip of its layer straight to the strip's owner, which composites the n pieces
// back to front (the same order, hence the same rounding, as the serial reference).
#include "composite/layer_rows.hpp"
#include "composite/strip_split.hpp"

namespace sb::detail {
namespace {

constexpr int kPieceTag = 200;

class DirectSendSchedule final : public CompositingSchedule {
 public:
  const char* name() const override { return "direct-send"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const auto n = static_cast<uint32_t>(t.size());
    const uint32_t mine = positionOfRank(order, t.rank());
    const std::vector<uint32_t> strips = stripBoundaries(t, job);
    for (uint32_t q = 0; q < n; ++q) {  // my piece of every other strip
      if (q == mine) continue;
      sendRows(t, order[q], kPieceTag, layer, strips[q], strips[q + 1] - strips[q], job.mode, job.sparse);
    }
    const uint32_t first = strips[mine], end = strips[mine + 1];
    CompositeResult result;
    result.firstRow = first;
    if (end == first) return result;
    std::vector<Image> pieces(n);
    for (uint32_t p = 0; p < n; ++p) {
      pieces[p] = p == mine ? rowsOf(layer, first, end - first, job.mode)
                            : receiveRows(t, order[p], kPieceTag, layer.width(), end - first, layer.format(), job.mode,
                                          job.sparse);
    }
    result.strip = mergeLayers(pieces, job);
    return result;
  }
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeDirectSendSchedule() { return std::make_unique<DirectSendSchedule>(); }

}  // namespace sb::detail
