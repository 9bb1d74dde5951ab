// binary-swap (Ma et al.): in round k, partners whose positions differ in bit k hold
// adjacent runs; each keeps half of its current rows and swaps the other half, so every
// round halves the rows and doubles the run. Non-powers of two fold first: positions
// 2i+1 (i < n - 2^m) send their whole layer to 2i, which composites the pair.
#include <bit>

#include "composite/layer_rows.hpp"

namespace sb::detail {
namespace {

constexpr int kFoldTag = 400;
constexpr int kRoundTag = 410;

class BinarySwapSchedule final : public CompositingSchedule {
 public:
  const char* name() const override { return "binary-swap"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const auto n = static_cast<uint32_t>(t.size());
    const uint32_t pos = positionOfRank(order, t.rank());
    const uint32_t participants = std::bit_floor(n);
    const uint32_t extra = n - participants;
    CompositeResult result;
    Image mine = rowsOf(layer, 0, layer.height(), job.mode);

    // Fold: virtual participant v is position 2v (v < extra, holding 2v and 2v+1) or v + extra.
    if (pos < 2 * extra) {
      if (pos % 2 == 1) {
        sendRows(t, order[pos - 1], kFoldTag, layer, 0, layer.height(), job.mode, job.sparse);
        return result;  // folded away: owns no rows
      }
      mine = combine(
          std::move(mine),
          receiveRows(t, order[pos + 1], kFoldTag, layer.width(), layer.height(), layer.format(), job.mode, job.sparse),
          job);
    }
    const uint32_t v = pos < 2 * extra ? pos / 2 : pos - extra;
    auto rankOf = [&](uint32_t virtualIndex) {
      return order[virtualIndex < extra ? 2 * virtualIndex : virtualIndex + extra];
    };

    uint32_t first = 0, rows = layer.height();  // my current rows; `mine` holds exactly these
    for (uint32_t bit = 1; bit < participants; bit <<= 1) {
      const uint32_t partner = v ^ bit;
      const uint32_t lowerRows = rows / 2;
      const bool keepLower = (v & bit) == 0;
      const uint32_t keepFirst = keepLower ? 0 : lowerRows, keepRows = keepLower ? lowerRows : rows - lowerRows;
      const uint32_t giveFirst = keepLower ? lowerRows : 0, giveRows = rows - keepRows;
      const int tag = kRoundTag + int(std::countr_zero(bit));
      sendRows(t, rankOf(partner), tag, mine, giveFirst, giveRows, job.mode, job.sparse);
      Image kept = rowsOf(mine, keepFirst, keepRows, job.mode);
      if (keepRows > 0) {
        Image theirs =
            receiveRows(t, rankOf(partner), tag, layer.width(), keepRows, layer.format(), job.mode, job.sparse);
        kept = v < partner ? combine(std::move(kept), theirs, job) : combine(std::move(theirs), kept, job);
      }
      mine = std::move(kept);
      first += keepFirst;
      rows = keepRows;
    }
    result.firstRow = first;
    if (rows > 0) result.strip = std::move(mine);
    return result;
  }
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeBinarySwapSchedule() { return std::make_unique<BinarySwapSchedule>(); }

}  // namespace sb::detail
