// The GLSL compositing kernels against the C++ reference: RGBA8 over exact, RGBA16F over
// within 1 ulp of half, depth exact (colour and depth).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "image/half.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/error.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class GpuCompositor : public VulkanTest {};

std::vector<Image> randomLayers(uint32_t n, uint32_t w, uint32_t h, PixelFormat format, bool depth, uint64_t seed) {
  std::vector<Image> layers;
  uint64_t state = seed;
  auto next = [&] { return (state = state * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  for (uint32_t l = 0; l < n; ++l) {
    Image image(w, h, format);
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        const float a = next() % 3 == 0 ? 0.0f : float(next() % 256) / 255.0f;
        image.setPixelValue(x, y, {a * float(next() % 256) / 255.0f, a * float(next() % 256) / 255.0f, a * 0.5f, a});
        if (depth) image.depth()[uint64_t{y} * w + x] = a == 0.0f ? 1.0f : float(next() % 64) / 64.0f;  // ties happen
      }
    }
    layers.push_back(image);
  }
  return layers;
}

TEST_F(GpuCompositor, OverRgba8IsExact) {
  GpuLayerCompositor gpu(device());
  for (uint32_t n : {1u, 2u, 3u, 8u}) {
    const auto layers = randomLayers(n, 97, 31, PixelFormat::Rgba8, false, 7 + n);
    EXPECT_TRUE(
        compareImages(compositeReference(layers, CompositeMode::Over), gpu.composite(layers, CompositeMode::Over))
            .identical())
        << n;
  }
}

TEST_F(GpuCompositor, OverRgba16FWithinOneUlpOfHalf) {
  GpuLayerCompositor gpu(device());
  const auto layers = randomLayers(6, 64, 17, PixelFormat::Rgba16F, false, 99);
  const Image expected = compositeReference(layers, CompositeMode::Over),
              actual = gpu.composite(layers, CompositeMode::Over);
  for (uint64_t i = 0; i < expected.pixelCount() * 4; ++i) {
    uint16_t a, b;
    std::memcpy(&a, expected.bytes().data() + 2 * i, 2);
    std::memcpy(&b, actual.bytes().data() + 2 * i, 2);
    ASSERT_LE(std::abs(int(a) - int(b)), 1)
        << "value " << i << ": " << detail::halfToFloat(a) << " vs " << detail::halfToFloat(b);
  }
}

TEST_F(GpuCompositor, DepthIsExactIncludingTies) {
  GpuLayerCompositor gpu(device());
  const auto layers = randomLayers(5, 45, 23, PixelFormat::Rgba8, true, 3);
  const Image expected = compositeReference(layers, CompositeMode::Depth),
              actual = gpu.composite(layers, CompositeMode::Depth);
  const ImageDifference d = compareImages(expected, actual);
  EXPECT_TRUE(d.identical());
  EXPECT_EQ(d.depthDifferingPixels, 0u);
  EXPECT_GE(gpu.lastKernelMs(), 0.0);
  const std::vector<Image> mismatched{Image(4, 4), Image(4, 5)};
  EXPECT_THROW(gpu.composite(mismatched, CompositeMode::Over), Error);
}

}  // namespace
}  // namespace sb::test
