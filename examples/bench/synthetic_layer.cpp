#include "bench/synthetic_layer.hpp"

namespace sb::bench {

Image syntheticLayer(uint32_t w, uint32_t h, uint32_t index, double coverage, uint8_t alpha) {
  const auto premultiplied = [alpha](uint64_t c) { return uint8_t(((c & 0xff) * alpha + 127) / 255); };
  Image image(w, h);
  std::vector<float>& depth = image.depth();
  uint64_t state = 0x9e3779b97f4a7c15ULL * (index + 7);
  const uint32_t bandStart = static_cast<uint32_t>(h * 0.5 * (1.0 - coverage)),
                 bandEnd = bandStart + static_cast<uint32_t>(h * coverage);
  for (uint32_t y = bandStart; y < bandEnd && y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      uint8_t* p = image.pixel(x, y);
      p[0] = premultiplied(state >> 40);
      p[1] = premultiplied(state >> 48);
      p[2] = premultiplied(state >> 56);
      p[3] = alpha;
      depth[uint64_t{y} * w + x] = float((state >> 20) & 0xffff) / 65536.0f;
    }
  }
  return image;
}

}  // namespace sb::bench
