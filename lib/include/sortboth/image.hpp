#pragma once
// sb::Image is the host-side picture every stage exchanges: premultiplied RGBA in RGBA8
// or RGBA16F (half floats), row 0 at the top, with an optional 32-bit window depth per
// pixel. The CPU operations here are the reference that GPU kernels are tested against.
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "sortboth/geometry.hpp"

namespace sb {

/// Pixel storage of an Image's colour.
enum class PixelFormat {
  Rgba8,    ///< 4 x uint8, unorm
  Rgba16F,  ///< 4 x IEEE half float, stored as uint16 bit patterns
};

/// Bytes one pixel of format takes (4 or 8).
uint32_t bytesPerPixel(PixelFormat format);
/// "rgba8" or "rgba16f".
const char* pixelFormatName(PixelFormat format);

namespace detail {
/// An allocator whose resize leaves new bytes as they are (std::vector would zero them).
template <typename T>
struct UnfilledAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UnfilledAllocator<U>;
  };
  UnfilledAllocator() = default;
  template <typename U>
  UnfilledAllocator(const UnfilledAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
}  // namespace detail

/// A premultiplied RGBA picture with optional depth; empty pixels are (0,0,0,0).
class Image {
 public:
  Image() = default;
  /// A width x height image cleared to transparent black; throws on a zero size.
  Image(uint32_t width, uint32_t height, PixelFormat format = PixelFormat::Rgba8);
  /// A width x height image holding a copy of `pixels` (rows top to bottom, no padding)
  /// and, unless empty, of `depth` (one float per pixel); throws on a zero size or spans
  /// of the wrong length.
  Image(uint32_t width, uint32_t height, PixelFormat format, std::span<const uint8_t> pixels,
        std::span<const float> depth = {});
  /// A width x height image whose pixels are not cleared, for code that writes every one
  /// of them next (a gather, a decode); throws on a zero size.
  static Image unfilled(uint32_t width, uint32_t height, PixelFormat format = PixelFormat::Rgba8);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  PixelFormat format() const { return format_; }
  uint64_t pixelCount() const { return uint64_t{width_} * height_; }
  uint32_t rowBytes() const { return width_ * bytesPerPixel(format_); }

  /// Raw colour bytes, rows top to bottom, no padding.
  std::span<uint8_t> bytes() { return pixels_; }
  std::span<const uint8_t> bytes() const { return pixels_; }
  /// The bytes of pixel (x, y).
  uint8_t* pixel(uint32_t x, uint32_t y) {
    return pixels_.data() + (uint64_t{y} * width_ + x) * bytesPerPixel(format_);
  }
  const uint8_t* pixel(uint32_t x, uint32_t y) const {
    return pixels_.data() + (uint64_t{y} * width_ + x) * bytesPerPixel(format_);
  }
  /// Pixel (x, y) as floats in [0, 1] (premultiplied).
  glm::vec4 pixelValue(uint32_t x, uint32_t y) const;
  /// Stores a premultiplied float colour at (x, y), rounding to the image's format.
  void setPixelValue(uint32_t x, uint32_t y, const glm::vec4& rgba);

  /// True when a depth plane is attached.
  bool hasDepth() const { return !depth_.empty(); }
  /// Window depth per pixel (1.0 = far/empty), attached on first use.
  std::vector<float>& depth();
  const std::vector<float>& depth() const { return depth_; }
  /// Drops the depth plane.
  void clearDepth() { depth_.clear(); }

  /// Fraction of pixels whose alpha is above zero.
  double coverage() const;

 private:
  uint32_t width_ = 0;
  uint32_t height_ = 0;
  PixelFormat format_ = PixelFormat::Rgba8;
  std::vector<uint8_t, detail::UnfilledAllocator<uint8_t>> pixels_;
  std::vector<float> depth_;
};

/// Converts between RGBA8 and RGBA16F (round to nearest); depth is kept.
Image convertImage(const Image& image, PixelFormat format);

/// The rectangle r of image as a new image (depth included).
Image cropImage(const Image& image, const Rect& r);

/// Copies tile into frame with its top-left corner at (x, y); formats must match.
void pasteTile(Image& frame, const Image& tile, uint32_t x, uint32_t y);

/// front over back for premultiplied colour; both the same size and format.
/// RGBA8: out = f + round((255 - f.a) * b / 255) per channel, exact integer arithmetic.
/// RGBA16F: out = f + (1 - f.a) * b in float, rounded once to half.
Image compositeOver(const Image& front, const Image& back);

/// Composites layers given front (index 0) to back, back to front with over.
Image compositeBackToFront(std::span<const Image> layersFrontToBack);

/// Nearest depth wins per pixel; on equal depth the lower layer index wins. Every
/// layer needs depth; the result carries the winning depth.
Image compositeByDepth(std::span<const Image> layers);

/// How two images differ.
struct ImageDifference {
  bool sameShape = true;              ///< same width, height and format
  uint64_t differingPixels = 0;       ///< pixels with any colour channel different
  float maxDifference = 0;            ///< largest channel difference, in [0, 1] units
  uint64_t depthDifferingPixels = 0;  ///< pixels whose depth differs (when both have depth)
  /// True when shapes match and no colour differs.
  bool identical() const { return sameShape && differingPixels == 0; }
};

/// Compares colour (and depth when both images have it).
ImageDifference compareImages(const Image& a, const Image& b);

/// A false-colour picture of |a - b| (x 16, clamped) for looking at test failures.
Image differenceImage(const Image& a, const Image& b);

}  // namespace sb
