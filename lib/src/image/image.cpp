// sb::Image storage, format conversion, crop/paste and comparison.
#include "sortboth/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "image/half.hpp"
#include "sortboth/error.hpp"

namespace sb {

uint32_t bytesPerPixel(PixelFormat format) { return format == PixelFormat::Rgba8 ? 4u : 8u; }

const char* pixelFormatName(PixelFormat format) { return format == PixelFormat::Rgba8 ? "rgba8" : "rgba16f"; }

Image::Image(uint32_t width, uint32_t height, PixelFormat format) : width_(width), height_(height), format_(format) {
  if (width == 0 || height == 0) {
    throw Error(ErrorCode::InvalidArgument,
                "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  pixels_.assign(pixelCount() * bytesPerPixel(format), 0);
}

Image::Image(uint32_t width, uint32_t height, PixelFormat format, std::span<const uint8_t> pixels,
             std::span<const float> depth)
    : width_(width), height_(height), format_(format) {
  if (width == 0 || height == 0) {
    throw Error(ErrorCode::InvalidArgument,
                "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (pixels.size() != pixelCount() * bytesPerPixel(format) || (!depth.empty() && depth.size() != pixelCount())) {
    throw Error(ErrorCode::InvalidArgument, "image: " + std::to_string(pixels.size()) + " pixel bytes and " +
                                                std::to_string(depth.size()) + " depths for a " +
                                                std::to_string(width) + "x" + std::to_string(height) + " image");
  }
  pixels_.assign(pixels.begin(), pixels.end());  // copied, never cleared first
  depth_.assign(depth.begin(), depth.end());
}

Image Image::unfilled(uint32_t width, uint32_t height, PixelFormat format) {
  if (width == 0 || height == 0) {
    throw Error(ErrorCode::InvalidArgument,
                "image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  }
  Image image;
  image.width_ = width;
  image.height_ = height;
  image.format_ = format;
  image.pixels_.resize(image.pixelCount() * bytesPerPixel(format));  // left as the allocator found them
  return image;
}

glm::vec4 Image::pixelValue(uint32_t x, uint32_t y) const {
  const uint8_t* p = pixel(x, y);
  if (format_ == PixelFormat::Rgba8) return glm::vec4(p[0], p[1], p[2], p[3]) / 255.0f;
  uint16_t h[4];
  std::memcpy(h, p, sizeof h);
  return {detail::halfToFloat(h[0]), detail::halfToFloat(h[1]), detail::halfToFloat(h[2]), detail::halfToFloat(h[3])};
}

void Image::setPixelValue(uint32_t x, uint32_t y, const glm::vec4& rgba) {
  uint8_t* p = pixel(x, y);
  if (format_ == PixelFormat::Rgba8) {
    for (int c = 0; c < 4; ++c) p[c] = static_cast<uint8_t>(std::lround(std::clamp(rgba[c], 0.0f, 1.0f) * 255.0f));
    return;
  }
  uint16_t h[4];
  for (int c = 0; c < 4; ++c) h[c] = detail::floatToHalf(rgba[c]);
  std::memcpy(p, h, sizeof h);
}

std::vector<float>& Image::depth() {
  if (depth_.empty()) depth_.assign(pixelCount(), 1.0f);
  return depth_;
}

double Image::coverage() const {
  if (pixelCount() == 0) return 0.0;
  uint64_t covered = 0;
  for (uint32_t y = 0; y < height_; ++y)
    for (uint32_t x = 0; x < width_; ++x) covered += pixelValue(x, y).a > 0.0f ? 1 : 0;
  return static_cast<double>(covered) / static_cast<double>(pixelCount());
}

Image convertImage(const Image& image, PixelFormat format) {
  if (image.format() == format) return image;
  Image out(image.width(), image.height(), format);
  for (uint32_t y = 0; y < image.height(); ++y)
    for (uint32_t x = 0; x < image.width(); ++x) out.setPixelValue(x, y, image.pixelValue(x, y));
  if (image.hasDepth()) out.depth() = image.depth();
  return out;
}

Image cropImage(const Image& image, const Rect& r) {
  if (r.empty() || !r.fitsIn(image.width(), image.height())) {
    throw Error(ErrorCode::InvalidArgument, "crop rectangle lies outside the image");
  }
  Image out(r.width, r.height, image.format());
  for (uint32_t y = 0; y < r.height; ++y) {
    std::memcpy(out.pixel(0, y), image.pixel(r.x, r.y + y), out.rowBytes());
  }
  if (image.hasDepth()) {
    auto& d = out.depth();
    for (uint32_t y = 0; y < r.height; ++y)
      std::copy_n(image.depth().begin() + static_cast<std::ptrdiff_t>(uint64_t{r.y + y} * image.width() + r.x), r.width,
                  d.begin() + static_cast<std::ptrdiff_t>(uint64_t{y} * r.width));
  }
  return out;
}

void pasteTile(Image& frame, const Image& tile, uint32_t x, uint32_t y) {
  if (frame.format() != tile.format()) throw Error(ErrorCode::InvalidArgument, "pasteTile: formats differ");
  if (!Rect{x, y, tile.width(), tile.height()}.fitsIn(frame.width(), frame.height())) {
    throw Error(ErrorCode::InvalidArgument, "pasteTile: tile does not fit in the frame");
  }
  for (uint32_t row = 0; row < tile.height(); ++row) {
    std::memcpy(frame.pixel(x, y + row), tile.pixel(0, row), tile.rowBytes());
  }
  if (tile.hasDepth()) {
    auto& d = frame.depth();
    for (uint32_t row = 0; row < tile.height(); ++row)
      std::copy_n(tile.depth().begin() + static_cast<std::ptrdiff_t>(uint64_t{row} * tile.width()), tile.width(),
                  d.begin() + static_cast<std::ptrdiff_t>(uint64_t{y + row} * frame.width() + x));
  }
}

ImageDifference compareImages(const Image& a, const Image& b) {
  ImageDifference diff;
  if (a.width() != b.width() || a.height() != b.height() || a.format() != b.format()) {
    diff.sameShape = false;
    diff.differingPixels = std::max(a.pixelCount(), b.pixelCount());
    diff.maxDifference = 1.0f;
    return diff;
  }
  const uint32_t bpp = bytesPerPixel(a.format());
  for (uint32_t y = 0; y < a.height(); ++y) {
    for (uint32_t x = 0; x < a.width(); ++x) {
      if (std::memcmp(a.pixel(x, y), b.pixel(x, y), bpp) == 0) continue;
      ++diff.differingPixels;
      const glm::vec4 d = glm::abs(a.pixelValue(x, y) - b.pixelValue(x, y));
      diff.maxDifference = std::max({diff.maxDifference, d.r, d.g, d.b, d.a});
    }
  }
  if (a.hasDepth() && b.hasDepth()) {
    for (size_t i = 0; i < a.depth().size(); ++i) diff.depthDifferingPixels += a.depth()[i] != b.depth()[i] ? 1 : 0;
  }
  return diff;
}

Image differenceImage(const Image& a, const Image& b) {
  const uint32_t w = std::max(a.width(), b.width());
  const uint32_t h = std::max(a.height(), b.height());
  Image out(w, h, PixelFormat::Rgba8);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const bool inA = x < a.width() && y < a.height();
      const bool inB = x < b.width() && y < b.height();
      if (!inA || !inB) {
        out.setPixelValue(x, y, {1, 0, 1, 1});
        continue;
      }
      const glm::vec4 d = glm::abs(a.pixelValue(x, y) - b.pixelValue(x, y));
      const float m = std::max({d.r, d.g, d.b, d.a});
      out.setPixelValue(x, y,
                        m == 0.0f ? glm::vec4(0, 0, 0, 1) : glm::vec4(std::min(1.0f, 0.25f + m * 16.0f), 0, 0, 1));
    }
  }
  return out;
}

}  // namespace sb
