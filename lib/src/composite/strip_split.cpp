#include "composite/strip_split.hpp"

#include <algorithm>
#include <bit>
#include <span>

#include "composite/active_pixels.hpp"

namespace sb::detail {
namespace {

constexpr int kBandCountsTag = 250;

uint32_t bandCount(uint32_t rows) { return std::min(rows, kBalanceBands); }
uint32_t bandStart(uint32_t rows, uint32_t bands, uint32_t b) {
  return static_cast<uint32_t>(uint64_t{rows} * b / bands);
}

std::vector<uint32_t> equalRowBoundaries(uint32_t rows, uint32_t n) {
  std::vector<uint32_t> boundaries(n + 1);
  for (uint32_t s = 0; s < n; ++s) boundaries[s] = stripRows(rows, n, s).first;
  boundaries[n] = rows;
  return boundaries;
}

}  // namespace

std::vector<uint32_t> balancedBoundaries(const std::vector<uint64_t>& bandWeights, uint32_t rows, uint32_t n) {
  const auto bands = static_cast<uint32_t>(bandWeights.size());
  uint64_t total = 0;
  for (uint64_t w : bandWeights) total += w;
  if (total == 0 || bands == 0) return equalRowBoundaries(rows, n);
  std::vector<uint32_t> boundaries(n + 1, rows);
  boundaries[0] = 0;
  // Strip s ends at the band boundary nearest to s / n of the weight (ties: the earlier).
  // Compared as weight * n against total * s: at most n * n * pixels, far inside 64 bits.
  uint64_t before = 0;  // weight of bands [0, b)
  uint32_t b = 0;
  for (uint32_t s = 1; s < n; ++s) {
    const uint64_t target = total * s;
    while (b < bands && (before + bandWeights[b]) * n <= target) before += bandWeights[b++];
    uint32_t cut = b;  // before band b, or after it if that lands nearer the target
    if (b < bands && (before + bandWeights[b]) * n - target < target - before * n) cut = b + 1;
    boundaries[s] = std::max(boundaries[s - 1], bandStart(rows, bands, cut));
  }
  return boundaries;
}

std::vector<uint64_t> activePixelsPerBand(const Image& layer) {
  const uint32_t rows = layer.height(), bands = bandCount(rows);
  std::vector<uint64_t> counts(bands, 0);
  const uint32_t bpp = bytesPerPixel(layer.format());
  for (uint32_t b = 0; b < bands; ++b) {
    const uint64_t first = uint64_t{bandStart(rows, bands, b)} * layer.width();
    const uint64_t pixels = uint64_t{bandStart(rows, bands, b + 1)} * layer.width() - first;
    uint64_t empty = 0;
    for (uint64_t word : emptyPixelMask(layer.bytes().data() + first * bpp, nullptr, pixels, bpp))
      empty += std::popcount(word);
    counts[b] = pixels - empty;
  }
  return counts;
}

std::vector<uint32_t> stripBoundaries(Transport& t, const CompositeJob& job) {
  const uint32_t rows = job.layer->height();
  const auto n = static_cast<uint32_t>(t.size());
  // Dense pieces cost their rows, whatever they show: equal rows are already balanced.
  if (!job.balanceRows || !job.sparse || n == 1) return equalRowBoundaries(rows, n);
  // Counts travel as 32 bits: a band holds at most 2^32 pixels at any size we accept.
  std::vector<uint64_t> sums = activePixelsPerBand(*job.layer);
  const std::vector<uint32_t> mine(sums.begin(), sums.end());
  const std::span<const uint8_t> message{reinterpret_cast<const uint8_t*>(mine.data()), mine.size() * sizeof(uint32_t)};
  for (int r = 0; r < t.size(); ++r) {
    if (r != t.rank()) t.send(r, kBandCountsTag, message);
  }
  std::vector<uint32_t> theirs(mine.size());
  for (int r = 0; r < t.size(); ++r) {
    if (r == t.rank()) continue;
    t.recv(r, kBandCountsTag, {reinterpret_cast<uint8_t*>(theirs.data()), theirs.size() * sizeof(uint32_t)});
    for (size_t b = 0; b < sums.size(); ++b) sums[b] += theirs[b];
  }
  return balancedBoundaries(sums, rows, n);
}

}  // namespace sb::detail
