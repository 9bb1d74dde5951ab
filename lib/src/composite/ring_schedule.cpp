// ring (parallel pipeline, Lee et al.): strip k starts at position k and travels the ring
// k, k+1, ..., n-1, 0, ..., k-1, each rank adding its piece; the last one owns it. To stay
// order-aware across the wrap, the travelling message holds two runs: the back run
// [k .. n-1] and, after the wrap, the front run [0 .. ]; the owner joins them.
#include <cstring>

#include "composite/layer_rows.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

constexpr int kHopTag = 600;

class RingSchedule final : public CompositingSchedule {
 public:
  const char* name() const override { return "ring"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const auto n = static_cast<uint32_t>(t.size());
    const uint32_t p = positionOfRank(order, t.rank());
    CompositeResult result;
    if (n == 1) {
      result.strip = rowsOf(layer, 0, layer.height(), job.mode);
      return result;
    }
    const int next = order[(p + 1) % n], previous = order[(p + n - 1) % n];
    auto rowsOfStrip = [&](uint32_t k) { return stripRows(layer.height(), n, k); };
    // Step 0: start my strip with my own piece as the back run.
    {
      const auto [a, b] = rowsOfStrip(p);
      send(t, next, kHopTag, rowsOf(layer, a, b - a, job.mode), std::nullopt, false, job.mode, job.sparse);
    }
    for (uint32_t s = 1; s < n; ++s) {
      const uint32_t k = (p + n - s) % n;  // the strip arriving now
      const auto [a, b] = rowsOfStrip(k);
      // A front run exists once the strip has passed position n-1, i.e. when the sender lies before k.
      const bool hasFront = (p + n - 1) % n < k;
      auto [back, front] = receive(t, previous, kHopTag + int(s - 1), layer.width(), b - a, layer.format(), job.mode,
                                   hasFront, job.sparse);
      const Image piece = rowsOf(layer, a, b - a, job.mode);
      if (b > a) {
        if (p > k) {
          back = combine(std::move(back), piece, job);  // before the wrap: behind the run
        } else {
          front = front ? combine(std::move(*front), piece, job) : piece;  // after it: in front
        }
      }
      if (s + 1 < n) {
        send(t, next, kHopTag + int(s), back, front, p < k, job.mode, job.sparse);
      } else {
        result.firstRow = a;
        if (b > a) result.strip = front ? combine(std::move(*front), back, job) : std::move(back);
      }
    }
    return result;
  }

 private:
  // A hop: a flag byte (front run present), then the back run, then the front run; dense
  // runs have known sizes, sparse (active-pixel) ones are preceded by their byte count.
  // hasFront comes from the topology (the sender lies before the strip), so empty strips agree too.
  static void send(Transport& t, int to, int tag, const Image& back, const std::optional<Image>& front, bool hasFront,
                   CompositeMode mode, bool sparse) {
    std::vector<uint8_t> bytes{static_cast<uint8_t>(hasFront ? 1 : 0)};
    auto append = [&](const Image& run, bool sized) {
      const std::vector<uint8_t> b = sparse ? encodeSparse(run, mode) : encode(run, mode);
      if (sized) {
        const uint64_t size = b.size();
        const auto* s = reinterpret_cast<const uint8_t*>(&size);
        bytes.insert(bytes.end(), s, s + sizeof size);
      }
      bytes.insert(bytes.end(), b.begin(), b.end());
    };
    if (back.pixelCount() > 0) {
      append(back, sparse);
      if (front) append(*front, false);
    }
    t.sendOwned(to, tag, std::move(bytes));
  }

  static std::pair<Image, std::optional<Image>> receive(Transport& t, int from, int tag, uint32_t width, uint32_t rows,
                                                        PixelFormat format, CompositeMode mode, bool hasFront,
                                                        bool sparse) {
    auto corrupt = [] { throw Error(ErrorCode::Transport, "ring: unexpected message layout"); };
    std::vector<uint8_t> bytes;
    if (sparse) {
      bytes = t.recvMessage(from, tag);
    } else {
      const uint64_t one = rows > 0 ? wireBytes(width, rows, format, mode) : 0;
      bytes.resize(1 + one * (hasFront ? 2 : 1));
      t.recv(from, tag, bytes);
    }
    if (bytes.empty() || bytes[0] != (hasFront ? 1 : 0)) corrupt();
    if (rows == 0) return {Image{}, std::nullopt};
    // Where the back run ends: its byte count (sparse) or its known size (dense).
    uint64_t backBegin = 1, backSize = wireBytes(width, rows, format, mode);
    if (sparse) {
      if (bytes.size() < 1 + sizeof backSize) corrupt();
      std::memcpy(&backSize, bytes.data() + 1, sizeof backSize);
      backBegin += sizeof backSize;
    }
    if (backBegin + backSize > bytes.size()) corrupt();
    const auto at = [&](uint64_t offset) { return bytes.begin() + static_cast<std::ptrdiff_t>(offset); };
    const std::vector<uint8_t> backBytes(at(backBegin), at(backBegin + backSize));
    Image back =
        sparse ? decodeSparse(backBytes, width, rows, format, mode) : decode(backBytes, width, rows, format, mode);
    std::optional<Image> front;
    if (hasFront) {
      const std::vector<uint8_t> frontBytes(at(backBegin + backSize), bytes.end());
      front =
          sparse ? decodeSparse(frontBytes, width, rows, format, mode) : decode(frontBytes, width, rows, format, mode);
    }
    return {std::move(back), std::move(front)};
  }
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeRingSchedule() { return std::make_unique<RingSchedule>(); }

}  // namespace sb::detail
