// EXR and PNG round trips and atomic, all-or-nothing writes.
#include <gtest/gtest.h>

#include <filesystem>

#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"
#include "support/temp_folder.hpp"

namespace sb {
namespace {

namespace fs = std::filesystem;

class ImageIo : public test::TempFolderTest {};

Image gradient(uint32_t w, uint32_t h, PixelFormat f, bool translucent) {
  Image image(w, h, f);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      if ((x + y) % 5 == 0) continue;  // empty pixels stay (0,0,0,0)
      const float a = translucent ? 0.2f + 0.8f * static_cast<float>(x) / static_cast<float>(w) : 1.0f;
      image.setPixelValue(x, y,
                          glm::vec4(float(x) / float(w), float(y) / float(h), 0.3f, 1.0f) * glm::vec4(a, a, a, 1.0f) *
                              glm::vec4(1, 1, 1, a));
    }
  }
  return image;
}

TEST_F(ImageIo, ExrRoundTripIsExactForHalfWithDepth) {
  Image image = gradient(31, 17, PixelFormat::Rgba16F, true);
  for (size_t i = 0; i < image.depth().size(); ++i) image.depth()[i] = static_cast<float>(i) / 1000.0f + 1e-7f;
  const fs::path path = folder_ / "round.exr";
  writeImage(path, image);
  const Image back = readImage(path);
  const ImageDifference d = compareImages(image, back);
  EXPECT_TRUE(d.identical()) << d.differingPixels;
  ASSERT_TRUE(back.hasDepth());
  EXPECT_EQ(d.depthDifferingPixels, 0u);
  EXPECT_EQ(fileCount(), 1u);
}

TEST_F(ImageIo, ExrOfRgba8KeepsEveryValue) {
  const Image image = gradient(40, 9, PixelFormat::Rgba8, true);
  writeImage(folder_ / "eight.exr", image);
  EXPECT_TRUE(compareImages(convertImage(readImage(folder_ / "eight.exr"), PixelFormat::Rgba8), image).identical());
}

TEST_F(ImageIo, PngRoundTripIsExactWhenOpaqueAndWithinOneStepWhenTranslucent) {
  const Image opaque = gradient(33, 21, PixelFormat::Rgba8, false);
  writeImage(folder_ / "opaque.png", opaque);
  EXPECT_TRUE(compareImages(readImage(folder_ / "opaque.png"), opaque).identical());
  // PNG stores straight alpha, so premultiplied values are divided and multiplied again.
  const Image translucent = gradient(33, 21, PixelFormat::Rgba8, true);
  writeImage(folder_ / "translucent.png", translucent);
  const ImageDifference d = compareImages(readImage(folder_ / "translucent.png"), translucent);
  EXPECT_TRUE(d.sameShape);
  EXPECT_LE(d.maxDifference, 1.0f / 255.0f + 1e-6f);
}

TEST_F(ImageIo, DepthOnlyExr) {
  Image image(4, 3, PixelFormat::Rgba8);
  image.depth()[5] = 0.5f;
  writeDepthImage(folder_ / "z.exr", image);
  const Image back = readImage(folder_ / "z.exr");
  EXPECT_EQ(back.depth(), image.depth());
  EXPECT_THROW(writeDepthImage(folder_ / "nodepth.exr", Image(2, 2)), Error);
}

TEST_F(ImageIo, FailuresLeaveNoFileBehind) {
  const Image image(4, 4);
  try {
    writeImage(folder_ / "missing" / "a.exr", image);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Io);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
  EXPECT_THROW(writeImage(folder_ / "a.jpg", image), Error);
  EXPECT_THROW(readImage(folder_ / "absent.exr"), Error);
  EXPECT_EQ(fileCount(), 0u);
}

TEST_F(ImageIo, RewritingReplacesTheFileWhole) {
  const fs::path path = folder_ / "frame.exr";
  writeImage(path, gradient(8, 8, PixelFormat::Rgba16F, false));
  const Image second = gradient(16, 4, PixelFormat::Rgba16F, true);
  writeImage(path, second);
  EXPECT_TRUE(compareImages(readImage(path), second).identical());
  EXPECT_EQ(fileCount(), 1u);
}

}  // namespace
}  // namespace sb
