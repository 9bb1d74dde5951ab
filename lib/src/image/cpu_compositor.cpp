// CPU reference compositing: over (premultiplied, back to front) and depth (nearest
// wins). GPU kernels are tested against exactly these results.
#include <algorithm>
#include <cstring>
#include <span>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "image/depth_merge.hpp"
#include "image/half.hpp"
#include "image/over_kernel.hpp"
#include "sortboth/error.hpp"
#include "sortboth/image.hpp"

namespace sb {
namespace {

void requireSameShape(const Image& a, const Image& b, const char* what) {
  if (a.width() != b.width() || a.height() != b.height() || a.format() != b.format()) {
    throw Error(ErrorCode::InvalidArgument, std::string(what) + ": layers differ in size or format");
  }
}

void overRgba16F(const uint8_t* front, const uint8_t* back, uint8_t* out, uint64_t pixels) {
  for (uint64_t i = 0; i < pixels; ++i, front += 8, back += 8, out += 8) {
    uint16_t f[4], b[4], o[4];
    std::memcpy(f, front, 8);
    std::memcpy(b, back, 8);
    const float transmit = 1.0f - detail::halfToFloat(f[3]);
    for (int c = 0; c < 4; ++c) {
      o[c] = detail::floatToHalf(detail::halfToFloat(f[c]) + transmit * detail::halfToFloat(b[c]));
    }
    std::memcpy(out, o, 8);
  }
}

}  // namespace

namespace {

// out = front over back for `bytes` bytes of RGBA8 (out may be front or back): min(255, f +
// round((255 - f.a) * b / 255)), exact integer arithmetic in 16-bit lanes (x = t * b + 128
// <= 65153; (x + (x >> 8)) >> 8 = round(t * b / 255); the clamped sum is a saturating byte add).
void overGeneric(const uint8_t* front, const uint8_t* back, uint8_t* out, size_t bytes) {
  for (size_t k = 0; k < bytes; k += 4) {
    const uint16_t t = static_cast<uint16_t>(255u - front[k + 3]);
    for (size_t c = k; c < k + 4; ++c) {
      const uint16_t x = static_cast<uint16_t>(t * back[c] + 128u);
      const uint16_t sum = static_cast<uint16_t>(front[c] + ((x + (x >> 8)) >> 8));
      out[c] = static_cast<uint8_t>(sum > 255u ? 255u : sum);
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same with AVX2 intrinsics, 8 pixels per step (the build targets baseline x86-64, so
// this is chosen at run time).
// round(t * a / 255) in 16-bit lanes.
__attribute__((target("avx2"))) inline __m256i roundedProductAvx2(__m256i t, __m256i a, __m256i half) {
  const __m256i x = _mm256_add_epi16(_mm256_mullo_epi16(t, a), half);
  return _mm256_srli_epi16(_mm256_add_epi16(x, _mm256_srli_epi16(x, 8)), 8);
}

__attribute__((target("avx2"))) void overAvx2(const uint8_t* front, const uint8_t* back, uint8_t* out, size_t bytes) {
  const __m256i alpha = _mm256_setr_epi8(3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15,  //
                                         3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15);
  const __m256i zero = _mm256_setzero_si256(), ones = _mm256_set1_epi8(-1), half = _mm256_set1_epi16(128);
  size_t k = 0;
  for (; k + 32 <= bytes; k += 32) {
    const __m256i f = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(front + k));
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(back + k));
    const __m256i t = _mm256_xor_si256(_mm256_shuffle_epi8(f, alpha), ones);  // 255 - alpha, per channel
    // Rendered layers are mostly opaque or empty pixels: t = 0 gives f exactly, t = 255
    // gives f + a exactly (round(255 a / 255) = a), both without the 16-bit products.
    const int opaque = _mm256_movemask_epi8(_mm256_cmpeq_epi8(t, zero));
    if (opaque == -1) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), f);
      continue;
    }
    if (_mm256_movemask_epi8(_mm256_cmpeq_epi8(t, ones)) == -1) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), _mm256_adds_epu8(f, a));
      continue;
    }
    const __m256i low = roundedProductAvx2(_mm256_unpacklo_epi8(t, zero), _mm256_unpacklo_epi8(a, zero), half);
    const __m256i high = roundedProductAvx2(_mm256_unpackhi_epi8(t, zero), _mm256_unpackhi_epi8(a, zero), half);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k), _mm256_adds_epu8(f, _mm256_packus_epi16(low, high)));
  }
  overGeneric(front + k, back + k, out + k, bytes - k);
}
#endif

using Over = void (*)(const uint8_t*, const uint8_t*, uint8_t*, size_t);

Over chooseOver() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2")) return overAvx2;
#endif
  return overGeneric;
}

Over overChosen() {
  static const Over chosen = chooseOver();  // the CPU does not change
  return chosen;
}

// Over applied back to front in one pass over memory: a chunk of pixels stays in
// cache while every layer is composited into it, so each layer is read once (the memory
// floor) and the result is bit-identical to pairwise compositing.
Image compositeRgba8Layers(std::span<const Image> layers) {
  const Over over = overChosen();
  constexpr size_t kChunk = 1024;  // pixels: every layer's chunk and the accumulator fit in L1/L2
  const Image& back = layers.back();
  Image out(back.width(), back.height(), PixelFormat::Rgba8);
  const uint64_t pixels = back.pixelCount();
  alignas(64) uint8_t acc[kChunk * 4];
  for (uint64_t start = 0; start < pixels; start += kChunk) {
    const size_t bytes = static_cast<size_t>(std::min<uint64_t>(kChunk, pixels - start)) * 4;
    std::memcpy(acc, back.bytes().data() + start * 4, bytes);
    for (size_t l = layers.size() - 1; l-- > 0;) over(layers[l].bytes().data() + start * 4, acc, acc, bytes);
    std::memcpy(out.bytes().data() + start * 4, acc, bytes);
  }
  return out;
}

}  // namespace

Image compositeOver(const Image& front, const Image& back) {
  requireSameShape(front, back, "compositeOver");
  if (front.format() == PixelFormat::Rgba8) {  // the one-pass kernel's arithmetic, every pixel written
    Image out = Image::unfilled(back.width(), back.height(), PixelFormat::Rgba8);
    overChosen()(front.bytes().data(), back.bytes().data(), out.bytes().data(), out.bytes().size());
    return out;
  }
  Image out(front.width(), front.height(), front.format());
  overRgba16F(front.bytes().data(), back.bytes().data(), out.bytes().data(), front.pixelCount());
  return out;
}

Image compositeBackToFront(std::span<const Image> layersFrontToBack) {
  if (layersFrontToBack.empty()) throw Error(ErrorCode::InvalidArgument, "compositeBackToFront: no layers");
  bool allRgba8 = layersFrontToBack.size() > 1;
  for (const Image& layer : layersFrontToBack) {
    requireSameShape(layersFrontToBack[0], layer, "compositeBackToFront");
    allRgba8 = allRgba8 && layer.format() == PixelFormat::Rgba8;
  }
  if (allRgba8) return compositeRgba8Layers(layersFrontToBack);
  Image accumulated = layersFrontToBack.back();
  accumulated.clearDepth();
  for (size_t i = layersFrontToBack.size() - 1; i-- > 0;) {
    accumulated = compositeOver(layersFrontToBack[i], accumulated);
  }
  return accumulated;
}

Image compositeByDepth(std::span<const Image> layers) {
  if (layers.empty()) throw Error(ErrorCode::InvalidArgument, "compositeByDepth: no layers");
  for (const Image& layer : layers) {
    requireSameShape(layers[0], layer, "compositeByDepth");
    if (!layer.hasDepth()) throw Error(ErrorCode::InvalidArgument, "compositeByDepth: a layer has no depth");
  }
  Image out = layers[0];
  for (size_t l = 1; l < layers.size(); ++l) {  // strictly nearer wins: ties keep the lower layer index
    detail::mergeNearer(out.bytes().data(), out.depth().data(), layers[l].bytes().data(), layers[l].depth().data(),
                        out.pixelCount(), bytesPerPixel(out.format()));
  }
  return out;
}

namespace detail {

void overRgba8Into(const uint8_t* front, uint8_t* acc, size_t bytes) { overChosen()(front, acc, acc, bytes); }
void overRgba8Under(uint8_t* front, const uint8_t* back, size_t bytes) { overChosen()(front, back, front, bytes); }

}  // namespace detail
}  // namespace sb
