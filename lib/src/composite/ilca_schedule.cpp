// ilca: the dissertation's Algorithm 2 (peer-to-peer direct send with two accumulators).
// Position i owns strip i. For j = 1..n-1 it sends strip (i-j) mod n of its layer to
// position (i-j) mod n (all sends first) and receives strip i of layer (i+j) mod n, so
// layers arrive as i+1, ..., n-1 (behind it: the far accumulator) and then 0, ..., i-1 (in front: the near
// accumulator); the two runs are joined at the end. Only contiguous runs are combined.
#include "composite/layer_rows.hpp"
#include "composite/strip_split.hpp"

namespace sb::detail {
namespace {

constexpr int kStepTag = 300;

class IlcaSchedule final : public CompositingSchedule {
 public:
  const char* name() const override { return "ilca"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const auto n = static_cast<uint32_t>(t.size());
    const uint32_t i = positionOfRank(order, t.rank());
    const std::vector<uint32_t> strips = stripBoundaries(t, job);
    const uint32_t first = strips[i], rows = strips[i + 1] - strips[i];
    Image far = rowsOf(layer, first, rows, job.mode);  // the run i .. (behind)
    std::optional<Image> near;                         // the run 0 .. i-1 (in front)
    // Sparse pieces in front stay messages, merged run by run into far at the end, nearest
    // last. Depth mode keeps them all (nearest wins, ties to the nearer position, in any
    // grouping); over mode only a lone one (its rounding follows the accumulators).
    const bool runs = mergesRuns(layer, job);
    std::vector<std::vector<uint8_t>> nearRuns;
    // Every piece is sent before the first receive: sends do not wait (the transport
    // buffers them), so no rank's sending waits on another's receiving. With a send and a
    // receive per step, a late rank held up every rank that needed its piece, then every
    // rank that needed theirs: after the slowest render of 32 the steps ran as a chain.
    for (uint32_t j = 1; j < n; ++j) {
      const uint32_t to = (i + n - j) % n;
      sendRows(t, order[to], kStepTag + int(j), layer, strips[to], strips[to + 1] - strips[to], job.mode, job.sparse);
    }
    for (uint32_t j = 1; j < n; ++j) {
      const uint32_t from = (i + j) % n;
      if (rows == 0) continue;
      if (from > i) {
        receiveBehind(t, order[from], kStepTag + int(j), far, job);  // the new layer lies behind the run
      } else if (runs && (job.mode == CompositeMode::Depth || (!near && nearRuns.empty()))) {
        nearRuns.push_back(t.recvMessage(order[from], kStepTag + int(j)));
      } else if (near || !nearRuns.empty()) {
        if (!near) {
          near = decodeSparse(nearRuns[0], layer.width(), rows, layer.format(), job.mode);
          nearRuns.clear();
        }
        receiveBehind(t, order[from], kStepTag + int(j), *near, job);
      } else {
        near =
            receiveRows(t, order[from], kStepTag + int(j), layer.width(), rows, layer.format(), job.mode, job.sparse);
      }
    }
    CompositeResult result;
    result.firstRow = first;
    for (auto piece = nearRuns.rbegin(); piece != nearRuns.rend(); ++piece) mergeInFront(*piece, far, job.mode);
    if (rows > 0) result.strip = near ? combine(std::move(*near), far, job) : std::move(far);
    return result;
  }
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeIlcaSchedule() { return std::make_unique<IlcaSchedule>(); }

}  // namespace sb::detail
