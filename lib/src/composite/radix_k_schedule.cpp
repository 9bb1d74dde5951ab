// radix-k (Peterka et al., as in IceT): n = k0 * k1 * ...; in round r the positions that
// differ only in mixed-radix digit r form a group of k_r adjacent runs; the group's rows
// are cut into k_r parts and each member gathers its part from the others (direct send
// inside the group), compositing the pieces in depth order. k = {2, 2, ...} is binary
// swap, k = {n} is direct send. The default factors n greedily into digits of at most 8.
#include <numeric>
#include <string>

#include "composite/layer_rows.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

constexpr int kRoundTag = 500;

std::vector<uint32_t> defaultFactors(uint32_t n) {
  std::vector<uint32_t> k;
  while (n > 1) {
    uint32_t f = std::min(n, 8u);
    while (n % f != 0) --f;
    if (f == 1) f = n;  // a prime above 8: one round of direct send
    k.push_back(f);
    n /= f;
  }
  return k;
}

class RadixKSchedule final : public CompositingSchedule {
 public:
  explicit RadixKSchedule(std::vector<uint32_t> k) : k_(std::move(k)) {}
  const char* name() const override { return "radix-k"; }

 protected:
  CompositeResult compose(Transport& t, const CompositeJob& job, const std::vector<int>& order) override {
    const Image& layer = *job.layer;
    const auto n = static_cast<uint32_t>(t.size());
    const std::vector<uint32_t> k = k_.empty() ? defaultFactors(n) : k_;
    if (std::accumulate(k.begin(), k.end(), 1u, std::multiplies<>()) != n) {
      throw Error(ErrorCode::InvalidArgument,
                  "radix-k: the k-vector's product must equal the rank count " + std::to_string(n));
    }
    const uint32_t pos = positionOfRank(order, t.rank());
    uint32_t first = 0, rows = layer.height();
    Image mine;                    // my composited rows after a round
    const Image* source = &layer;  // what this round sends from: the layer itself in round 0
    uint32_t stride = 1;
    for (size_t round = 0; round < k.size(); ++round) {
      const uint32_t g = k[round];
      const uint32_t digit = (pos / stride) % g, base = pos - digit * stride;
      const int tag = kRoundTag + int(round);
      for (uint32_t d = 0; d < g; ++d) {  // my piece of every other member's part
        if (d == digit) continue;
        const auto [a, b] = stripRows(rows, g, d);
        sendRows(t, order[base + d * stride], tag, *source, a, b - a, job.mode, job.sparse);
      }
      const auto [a, b] = stripRows(rows, g, digit);
      std::vector<Image> pieces(g);
      if (b > a) {
        for (uint32_t d = 0; d < g; ++d) {
          pieces[d] = d == digit ? rowsOf(*source, a, b - a, job.mode)
                                 : receiveRows(t, order[base + d * stride], tag, layer.width(), b - a, layer.format(),
                                               job.mode, job.sparse);
        }
        mine = mergeLayers(pieces, job);  // members in depth order: d = 0 is nearest
      } else {
        mine = {};
      }
      source = &mine;
      first += a;
      rows = b - a;
      stride *= g;
    }
    if (source == &layer) mine = rowsOf(layer, 0, rows, job.mode);  // one rank: no rounds ran
    CompositeResult result;
    result.firstRow = first;
    if (rows > 0) result.strip = std::move(mine);
    return result;
  }

 private:
  std::vector<uint32_t> k_;
};

}  // namespace

std::unique_ptr<CompositingSchedule> makeRadixKSchedule(std::vector<uint32_t> k) {
  return std::make_unique<RadixKSchedule>(std::move(k));
}

}  // namespace sb::detail
