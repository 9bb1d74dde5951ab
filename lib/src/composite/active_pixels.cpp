#include "composite/active_pixels.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "sortboth/error.hpp"
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace sb::detail {
namespace {

bool emptyAt(const uint8_t* colour, const float* depth, uint64_t i, uint32_t bpp) {
  uint64_t word = 0;
  if (bpp == 4) {
    uint32_t w;
    std::memcpy(&w, colour + i * 4, 4);
    word = w;
  } else {
    std::memcpy(&word, colour + i * 8, 8);
  }
  return word == 0 && (!depth || depth[i] == 1.0f);
}

#if defined(__x86_64__)
// RGBA8: 8 pixels per step, one 8-bit mask each; returns the pixels done (a multiple of 64).
__attribute__((target("avx2"))) uint64_t emptyMaskRgba8Avx2(const uint8_t* colour, const float* depth, uint64_t pixels,
                                                            uint64_t* words) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256 far = _mm256_set1_ps(1.0f);
  uint64_t i = 0;
  for (; i + 64 <= pixels; i += 64) {
    uint64_t bits = 0;
    for (uint32_t k = 0; k < 64; k += 8) {
      const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(colour + 4 * (i + k)));
      __m256 empty = _mm256_castsi256_ps(_mm256_cmpeq_epi32(c, zero));
      if (depth) empty = _mm256_and_ps(empty, _mm256_cmp_ps(_mm256_loadu_ps(depth + i + k), far, _CMP_EQ_OQ));
      bits |= uint64_t(uint32_t(_mm256_movemask_ps(empty))) << k;
    }
    words[i / 64] = bits;
  }
  return i;
}
#endif

}  // namespace

std::vector<uint64_t> emptyPixelMask(const uint8_t* colour, const float* depth, uint64_t pixels,
                                     uint32_t bytesPerPixel) {
  std::vector<uint64_t> words((pixels + 63) / 64, 0);
  uint64_t done = 0;
#if defined(__x86_64__)
  if (bytesPerPixel == 4 && __builtin_cpu_supports("avx2"))
    done = emptyMaskRgba8Avx2(colour, depth, pixels, words.data());
#endif
  for (uint64_t i = done; i < pixels; ++i)
    if (emptyAt(colour, depth, i, bytesPerPixel)) words[i / 64] |= uint64_t{1} << (i % 64);
  return words;
}

std::vector<uint8_t> encodeActivePixels(const uint8_t* colour, const float* depth, uint64_t pixels,
                                        uint32_t bytesPerPixel) {
  const std::vector<uint64_t> empty = emptyPixelMask(colour, depth, pixels, bytesPerPixel);
  // Length of the run of pixels from i on that are empty (wantEmpty) or active, a word at
  // a time. Bits past the last pixel read as active, hence the clamp.
  auto runFrom = [&](uint64_t i, bool wantEmpty) {
    uint64_t end = i;
    while (end < pixels) {
      const uint64_t bit = end % 64, available = 64 - bit;
      const uint64_t word = (wantEmpty ? empty[end / 64] : ~empty[end / 64]) >> bit;
      const uint64_t same = std::min<uint64_t>(static_cast<uint64_t>(std::countr_one(word)), available);
      end += same;
      if (same < available) break;
    }
    return std::min(end, pixels) - i;
  };
  std::vector<uint32_t> runs;  // alternating empty, active counts
  std::vector<uint64_t> starts;
  uint64_t activePixels = 0;
  for (uint64_t i = 0; i < pixels;) {
    const uint64_t e = runFrom(i, true);
    i += e;
    const uint64_t a = i < pixels ? runFrom(i, false) : 0;
    runs.push_back(static_cast<uint32_t>(e));
    runs.push_back(static_cast<uint32_t>(a));
    starts.push_back(i);
    i += a;
    activePixels += a;
  }
  const auto count = static_cast<uint32_t>(runs.size() / 2);
  const uint64_t header = 4 + runs.size() * 4;
  std::vector<uint8_t> bytes(header + activePixels * (bytesPerPixel + (depth ? 4 : 0)));
  std::memcpy(bytes.data(), &count, 4);
  std::memcpy(bytes.data() + 4, runs.data(), runs.size() * 4);
  uint8_t* out = bytes.data() + header;
  for (uint32_t r = 0; r < count; ++r) {
    const uint64_t a = runs[2 * r + 1], start = starts[r];
    std::memcpy(out, colour + start * bytesPerPixel, a * bytesPerPixel);
    out += a * bytesPerPixel;
    if (depth) {
      std::memcpy(out, depth + start, a * 4);
      out += a * 4;
    }
  }
  return bytes;
}

void forEachActiveRun(const std::vector<uint8_t>& bytes, uint64_t pixels, uint32_t bytesPerPixel, bool withDepth,
                      const std::function<void(const ActiveRun&)>& visit) {
  auto corrupt = [] { throw Error(ErrorCode::Transport, "composite: corrupt active-pixel message"); };
  if (bytes.size() < 4) corrupt();
  uint32_t count = 0;
  std::memcpy(&count, bytes.data(), 4);
  if (uint64_t{count} * 8 + 4 > bytes.size()) corrupt();
  const uint8_t* data = bytes.data() + 4 + uint64_t{count} * 8;
  const uint8_t* end = bytes.data() + bytes.size();
  uint64_t pixel = 0;
  for (uint32_t r = 0; r < count; ++r) {
    uint32_t e, a;
    std::memcpy(&e, bytes.data() + 4 + 8 * r, 4);
    std::memcpy(&a, bytes.data() + 8 + 8 * r, 4);
    pixel += e;
    const uint64_t colourBytes = uint64_t{a} * bytesPerPixel, depthBytes = withDepth ? uint64_t{a} * 4 : 0;
    if (pixel + a > pixels || uint64_t(end - data) < colourBytes + depthBytes) corrupt();
    visit({pixel, a, data, withDepth ? data + colourBytes : nullptr});
    data += colourBytes + depthBytes;
    pixel += a;
  }
}

}  // namespace sb::detail
