// CPU reference compositing: over (premultiplied, back to front) and depth (nearest
// wins). GPU kernels are tested against exactly these results.
#include <algorithm>
#include <cstring>

#include "image/half.hpp"
#include "sortboth/error.hpp"
#include "sortboth/image.hpp"

namespace sb {
namespace {

void requireSameShape(const Image& a, const Image& b, const char* what) {
  if (a.width() != b.width() || a.height() != b.height() || a.format() != b.format()) {
    throw Error(ErrorCode::InvalidArgument, std::string(what) + ": layers differ in size or format");
  }
}

// round(x / 255) for x in [0, 65025], exact, with integer operations only.
inline uint32_t divideBy255(uint32_t x) { return (x + 128 + ((x + 128) >> 8)) >> 8; }

void overRgba8(const uint8_t* front, const uint8_t* back, uint8_t* out, uint64_t pixels) {
  for (uint64_t i = 0; i < pixels; ++i, front += 4, back += 4, out += 4) {
    const uint32_t transmit = 255u - front[3];
    for (int c = 0; c < 4; ++c) {
      out[c] = static_cast<uint8_t>(std::min<uint32_t>(255u, front[c] + divideBy255(transmit * back[c])));
    }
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

Image compositeOver(const Image& front, const Image& back) {
  requireSameShape(front, back, "compositeOver");
  Image out(front.width(), front.height(), front.format());
  if (front.format() == PixelFormat::Rgba8) {
    overRgba8(front.bytes().data(), back.bytes().data(), out.bytes().data(), front.pixelCount());
  } else {
    overRgba16F(front.bytes().data(), back.bytes().data(), out.bytes().data(), front.pixelCount());
  }
  return out;
}

// The same arithmetic as overRgba8 applied back to front, but one pass over memory: a
// chunk of pixels stays in cache while every layer is composited into it, so each layer
// is read once (the memory floor) and the result is bit-identical to pairwise compositing.
// Cloned for AVX2 where the CPU has it (the build targets baseline x86-64).
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("avx2", "default")))
#endif
static Image compositeRgba8Layers(std::span<const Image> layers) {
  constexpr size_t kChunk = 512;  // pixels
  const Image& back = layers.back();
  Image out(back.width(), back.height(), PixelFormat::Rgba8);
  const uint64_t pixels = back.pixelCount();
  alignas(64) uint8_t acc[kChunk * 4];
  alignas(64) uint8_t transmit[kChunk * 4];
  for (uint64_t start = 0; start < pixels; start += kChunk) {
    const size_t count = static_cast<size_t>(std::min<uint64_t>(kChunk, pixels - start));
    const size_t bytes = count * 4;
    std::memcpy(acc, back.bytes().data() + start * 4, bytes);
    for (size_t l = layers.size() - 1; l-- > 0;) {
      const uint8_t* front = layers[l].bytes().data() + start * 4;
      for (size_t p = 0; p < count; ++p) {
        const uint8_t t = static_cast<uint8_t>(255u - front[4 * p + 3]);
        transmit[4 * p] = transmit[4 * p + 1] = transmit[4 * p + 2] = transmit[4 * p + 3] = t;
      }
      for (size_t k = 0; k < bytes; ++k) {  // vectorised by the compiler: 16-bit lanes
        const uint16_t x = static_cast<uint16_t>(transmit[k] * acc[k] + 128u);
        const uint16_t sum = static_cast<uint16_t>(front[k] + ((x + (x >> 8)) >> 8));
        acc[k] = static_cast<uint8_t>(sum > 255u ? 255u : sum);
      }
    }
    std::memcpy(out.bytes().data() + start * 4, acc, bytes);
  }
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
  const uint32_t bpp = bytesPerPixel(out.format());
  auto& depth = out.depth();
  for (size_t l = 1; l < layers.size(); ++l) {
    const auto& d = layers[l].depth();
    const uint8_t* src = layers[l].bytes().data();
    uint8_t* dst = out.bytes().data();
    for (uint64_t i = 0; i < out.pixelCount(); ++i) {
      if (d[i] < depth[i]) {  // strictly nearer: ties keep the lower layer index
        depth[i] = d[i];
        std::memcpy(dst + i * bpp, src + i * bpp, bpp);
      }
    }
  }
  return out;
}

}  // namespace sb
