#include "composite/strip_split.hpp"

#include <algorithm>
#include <cstring>
#include <span>

namespace sb::detail {
namespace {

constexpr int kBandCountsTag = 250;

uint32_t bandCount(uint32_t rows) { return std::min(rows, kBalanceBands); }
uint32_t bandStart(uint32_t rows, uint32_t bands, uint32_t b) { return static_cast<uint32_t>(uint64_t{rows} * b / bands); }

}  // namespace

std::vector<uint32_t> balancedBoundaries(const std::vector<uint64_t>& bandWeights, uint32_t rows, uint32_t n) {
  std::vector<uint32_t> boundaries(n + 1, rows);
  boundaries[0] = 0;
  const auto bands = static_cast<uint32_t>(bandWeights.size());
  uint64_t total = 0;
  for (uint64_t w : bandWeights) total += w;
  if (total == 0 || bands == 0) {
    for (uint32_t s = 0; s <= n; ++s) boundaries[s] = stripRows(rows, n, s).first;
    boundaries[n] = rows;
    return boundaries;
  }
  // Strip s ends at the band boundary nearest to s / n of the weight (ties: the earlier).
  uint64_t before = 0;  // weight of bands [0, b)
  uint32_t b = 0;
  for (uint32_t s = 1; s < n; ++s) {
    const unsigned __int128 target = static_cast<unsigned __int128>(total) * s;  // compared as before * n
    while (b < bands && static_cast<unsigned __int128>(before + bandWeights[b]) * n <= target) before += bandWeights[b++];
    // Cut before band b, or after it if that lands nearer the target.
    uint32_t cut = b;
    if (b < bands) {
      const auto below = target - static_cast<unsigned __int128>(before) * n;
      const auto above = static_cast<unsigned __int128>(before + bandWeights[b]) * n - target;
      if (above < below) cut = b + 1;
    }
    boundaries[s] = std::max(boundaries[s - 1], bandStart(rows, bands, cut));
  }
  return boundaries;
}

std::vector<uint64_t> activePixelsPerBand(const Image& layer) {
  const uint32_t rows = layer.height(), bands = bandCount(rows);
  std::vector<uint64_t> counts(bands, 0);
  const uint32_t bpp = bytesPerPixel(layer.format());
  const uint8_t* data = layer.bytes().data();
  for (uint32_t b = 0; b < bands; ++b) {
    uint64_t active = 0;
    const uint64_t first = uint64_t{bandStart(rows, bands, b)} * layer.width();
    const uint64_t end = uint64_t{bandStart(rows, bands, b + 1)} * layer.width();
    for (uint64_t p = first; p < end; ++p) {
      if (bpp == 4) {
        uint32_t v;
        std::memcpy(&v, data + p * 4, 4);
        active += v != 0;
      } else {
        uint64_t v;
        std::memcpy(&v, data + p * 8, 8);
        active += v != 0;
      }
    }
    counts[b] = active;
  }
  return counts;
}

std::vector<uint32_t> stripBoundaries(Transport& t, const CompositeJob& job) {
  const uint32_t rows = job.layer->height();
  const auto n = static_cast<uint32_t>(t.size());
  if (!job.balanceRows || n == 1) {
    std::vector<uint32_t> boundaries(n + 1);
    for (uint32_t s = 0; s <= n; ++s) boundaries[s] = s < n ? stripRows(rows, n, s).first : rows;
    return boundaries;
  }
  // Counts travel as 32 bits: a band holds at most 2^32 pixels at any size we accept.
  std::vector<uint64_t> sums = activePixelsPerBand(*job.layer);
  std::vector<uint32_t> mine(sums.begin(), sums.end());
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
