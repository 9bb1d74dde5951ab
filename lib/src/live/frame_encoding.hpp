#pragma once
// A frame as the page shows it: the premultiplied colour over black, which is the
// colour channels themselves, as JPEG (libturbojpeg) while the camera moves, or as
// lossless PNG (stb_image_write) once it is still.
#include <string>

#include "sortboth/image.hpp"

namespace sb::detail {

/// Owns one libturbojpeg compressor.
class JpegEncoder {
 public:
  JpegEncoder();
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  /// An RGBA8 image as a baseline JPEG (4:2:0) at quality 1..100; throws sb::Error(Io).
  std::string encode(const Image& image, int quality);

 private:
  void* handle_;
};

/// An RGBA8 image as an 8-bit RGB PNG; throws sb::Error(Io).
std::string encodePng(const Image& image);

}  // namespace sb::detail
