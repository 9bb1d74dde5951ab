// The CPU reference operations on sb::Image.
#include <gtest/gtest.h>

#include <cmath>

#include "sortboth/error.hpp"
#include "sortboth/image.hpp"

namespace sb {
namespace {

Image filled(uint32_t w, uint32_t h, PixelFormat f, glm::vec4 v) {
  Image image(w, h, f);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) image.setPixelValue(x, y, v);
  return image;
}

TEST(Image, ZeroSizeIsRejected) {
  EXPECT_THROW(Image(0, 4), Error);
  EXPECT_THROW(Image(4, 0, PixelFormat::Rgba16F), Error);
}

TEST(Image, NewImagesAreTransparentBlack) {
  const Image image(3, 2, PixelFormat::Rgba16F);
  EXPECT_EQ(image.pixelValue(2, 1), glm::vec4(0.0f));
  EXPECT_EQ(image.coverage(), 0.0);
}

TEST(Over, OpaqueFrontHidesBackAndEmptyFrontShowsBack) {
  for (PixelFormat f : {PixelFormat::Rgba8, PixelFormat::Rgba16F}) {
    const Image back = filled(5, 3, f, {0.2f, 0.4f, 0.6f, 1.0f});
    const Image opaque = filled(5, 3, f, {1.0f, 0.0f, 0.5f, 1.0f});
    const Image empty(5, 3, f);
    EXPECT_TRUE(compareImages(compositeOver(opaque, back), opaque).identical());
    EXPECT_TRUE(compareImages(compositeOver(empty, back), back).identical());
  }
}

TEST(Over, Rgba8MatchesRoundedFormulaForEveryAlpha) {
  Image front(256, 1), back(256, 1);
  for (uint32_t a = 0; a < 256; ++a) {
    const uint8_t c = static_cast<uint8_t>(a / 2);  // premultiplied: colour <= alpha
    uint8_t* f = front.pixel(a, 0);
    f[0] = c;
    f[1] = 0;
    f[2] = static_cast<uint8_t>(a);
    f[3] = static_cast<uint8_t>(a);
    uint8_t* b = back.pixel(a, 0);
    b[0] = 200;
    b[1] = 17;
    b[2] = 255;
    b[3] = 255;
  }
  const Image out = compositeOver(front, back);
  for (uint32_t a = 0; a < 256; ++a) {
    for (int c = 0; c < 4; ++c) {
      const double exact = front.pixel(a, 0)[c] + (255.0 - a) * back.pixel(a, 0)[c] / 255.0;
      EXPECT_EQ(out.pixel(a, 0)[c], static_cast<int>(std::min(255.0, std::floor(exact + 0.5))))
          << "alpha " << a << " channel " << c;
    }
  }
}

TEST(Over, Rgba16FIsTheFloatFormulaRoundedOnce) {
  const Image front = filled(2, 2, PixelFormat::Rgba16F, {0.1f, 0.2f, 0.3f, 0.4f});
  const Image back = filled(2, 2, PixelFormat::Rgba16F, {0.5f, 0.25f, 0.125f, 1.0f});
  const glm::vec4 f = front.pixelValue(0, 0), b = back.pixelValue(0, 0);
  const glm::vec4 expected = f + (1.0f - f.a) * b;
  const glm::vec4 got = compositeOver(front, back).pixelValue(1, 1);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], expected[c], std::ldexp(expected[c], -11)) << c;
}

TEST(Over, BackToFrontOrderMatters) {
  const Image red = filled(1, 1, PixelFormat::Rgba8, {0.5f, 0, 0, 0.5f});
  const Image blue = filled(1, 1, PixelFormat::Rgba8, {0, 0, 1, 1});
  const std::vector<Image> redInFront{red, blue};
  const std::vector<Image> blueInFront{blue, red};
  const Image a = compositeBackToFront(redInFront);
  const Image b = compositeBackToFront(blueInFront);
  EXPECT_FALSE(compareImages(a, b).identical());
  EXPECT_TRUE(compareImages(b, blue).identical());
  EXPECT_EQ(a.pixel(0, 0)[0], 128);
  EXPECT_EQ(a.pixel(0, 0)[2], 127);
}

TEST(Over, MismatchedLayersAreRejected) {
  EXPECT_THROW(compositeOver(Image(2, 2), Image(2, 3)), Error);
  EXPECT_THROW(compositeOver(Image(2, 2), Image(2, 2, PixelFormat::Rgba16F)), Error);
  EXPECT_THROW(compositeBackToFront({}), Error);
}

TEST(DepthComposite, NearestWinsAndTiesKeepTheLowerLayer) {
  Image a = filled(3, 1, PixelFormat::Rgba8, {1, 0, 0, 1});
  Image b = filled(3, 1, PixelFormat::Rgba8, {0, 1, 0, 1});
  a.depth() = {0.5f, 0.2f, 0.7f};
  b.depth() = {0.4f, 0.3f, 0.7f};
  const std::vector<Image> layers{a, b};
  const Image out = compositeByDepth(layers);
  EXPECT_EQ(out.pixelValue(0, 0), glm::vec4(0, 1, 0, 1));
  EXPECT_EQ(out.pixelValue(1, 0), glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(out.pixelValue(2, 0), glm::vec4(1, 0, 0, 1));  // tie: layer 0
  EXPECT_EQ(out.depth(), (std::vector<float>{0.4f, 0.2f, 0.7f}));
  const std::vector<Image> noDepth{Image(3, 1), Image(3, 1)};
  EXPECT_THROW(compositeByDepth(noDepth), Error);
}

TEST(Tiles, CropThenPasteRebuildsTheImage) {
  Image image(7, 5, PixelFormat::Rgba16F);
  for (uint32_t y = 0; y < 5; ++y)
    for (uint32_t x = 0; x < 7; ++x) image.setPixelValue(x, y, {float(x) / 7.0f, float(y) / 5.0f, 0.5f, 1.0f});
  image.depth()[12] = 0.25f;
  Image rebuilt(7, 5, PixelFormat::Rgba16F);
  for (const Rect r : {Rect{0, 0, 3, 2}, Rect{3, 0, 4, 2}, Rect{0, 2, 7, 3}})
    pasteTile(rebuilt, cropImage(image, r), r.x, r.y);
  const ImageDifference d = compareImages(image, rebuilt);
  EXPECT_TRUE(d.identical());
  EXPECT_EQ(d.depthDifferingPixels, 0u);
  EXPECT_THROW(cropImage(image, {5, 0, 3, 1}), Error);
  EXPECT_THROW(pasteTile(rebuilt, Image(2, 2, PixelFormat::Rgba16F), 6, 0), Error);
}

TEST(Compare, CountsDifferingPixelsAndMaxDifference) {
  Image a(4, 4), b(4, 4);
  b.pixel(1, 1)[0] = 10;
  b.pixel(2, 3)[3] = 255;
  const ImageDifference d = compareImages(a, b);
  EXPECT_EQ(d.differingPixels, 2u);
  EXPECT_FLOAT_EQ(d.maxDifference, 1.0f);
  EXPECT_FALSE(compareImages(a, Image(4, 5)).sameShape);
}

TEST(Convert, Rgba8ToHalfAndBackIsLossless) {
  Image a(256, 1);
  for (uint32_t i = 0; i < 256; ++i)
    for (int c = 0; c < 4; ++c) a.pixel(i, 0)[c] = static_cast<uint8_t>(i);
  EXPECT_TRUE(compareImages(convertImage(convertImage(a, PixelFormat::Rgba16F), PixelFormat::Rgba8), a).identical());
}

}  // namespace
}  // namespace sb

namespace sb {
namespace {

TEST(Over, OnePassKernelEqualsPairwiseOverBitForBit) {
  // compositeBackToFront's single-pass RGBA8 kernel against compositeOver applied pairwise.
  for (uint32_t n : {2u, 3u, 8u}) {
    std::vector<Image> layers;
    uint64_t state = 99 + n;
    for (uint32_t l = 0; l < n; ++l) {
      Image image(37, 29);  // not a multiple of the chunk
      for (uint32_t y = 0; y < 29; ++y)
        for (uint32_t x = 0; x < 37; ++x) {
          state = state * 6364136223846793005ULL + 1442695040888963407ULL;
          uint8_t* p = image.pixel(x, y);
          p[3] = uint8_t(state >> 56);
          for (int c = 0; c < 3; ++c) p[c] = uint8_t((state >> (8 * c + 20)) % (uint32_t(p[3]) + 1));
        }
      layers.push_back(image);
    }
    Image pairwise = layers.back();
    for (size_t i = layers.size() - 1; i-- > 0;) pairwise = compositeOver(layers[i], pairwise);
    EXPECT_TRUE(compareImages(compositeBackToFront(layers), pairwise).identical()) << n;
  }
  // Every alpha against many channel and back values, including non-premultiplied ones
  // (channel > alpha) where the sum saturates: the vector kernel's lanes and its tail.
  Image front(256, 257), back(256, 257);
  for (uint32_t y = 0; y < 257; ++y)
    for (uint32_t x = 0; x < 256; ++x) {
      uint8_t* f = front.pixel(x, y);
      uint8_t* b = back.pixel(x, y);
      f[0] = uint8_t(x);
      f[1] = uint8_t(y);
      f[2] = uint8_t(x + y);
      f[3] = uint8_t(y);
      b[0] = uint8_t(x * 7 + y * 13);
      b[1] = uint8_t(255 - x);
      b[2] = 255;
      b[3] = uint8_t(x ^ y);
    }
  // Against the formula itself: out = min(255, f + round((255 - f.a) * b / 255)).
  Image expected(256, 257);
  for (uint64_t i = 0; i < expected.bytes().size(); ++i) {
    const uint32_t f = front.bytes()[i], t = 255u - front.bytes()[i / 4 * 4 + 3], b = back.bytes()[i];
    expected.bytes()[i] = uint8_t(std::min<long>(255, long(f) + std::lround(double(t * b) / 255.0)));
  }
  EXPECT_TRUE(compareImages(compositeOver(front, back), expected).identical());
  EXPECT_TRUE(compareImages(compositeBackToFront(std::vector<Image>{front, back}), expected).identical());
}

}  // namespace
}  // namespace sb
