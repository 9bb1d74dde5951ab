// JpegEncoder and encodePng. Both read the RGBA8 rows in place and skip alpha.
#include "live/frame_encoding.hpp"

#include <stb_image_write.h>
#include <turbojpeg.h>

#include <vector>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

void checkRgba8(const Image& image, const char* format) {
  if (image.format() != PixelFormat::Rgba8 || image.pixelCount() == 0)
    throw Error(ErrorCode::InvalidArgument, std::string(format) + " frames are encoded from non-empty RGBA8 images");
}

}  // namespace

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {
  if (!handle_) throw Error(ErrorCode::Io, std::string("libturbojpeg: ") + tjGetErrorStr2(nullptr));
}

JpegEncoder::~JpegEncoder() { tjDestroy(static_cast<tjhandle>(handle_)); }

std::string JpegEncoder::encode(const Image& image, int quality) {
  checkRgba8(image, "JPEG");
  unsigned char* jpeg = nullptr;
  unsigned long size = 0;
  const int failed =
      tjCompress2(static_cast<tjhandle>(handle_), image.bytes().data(), int(image.width()), int(image.rowBytes()),
                  int(image.height()), TJPF_RGBX, &jpeg, &size, TJSAMP_420, quality, TJFLAG_FASTDCT);
  std::string out;
  if (!failed) out.assign(reinterpret_cast<const char*>(jpeg), size);
  tjFree(jpeg);
  if (failed)
    throw Error(ErrorCode::Io, std::string("libturbojpeg: ") + tjGetErrorStr2(static_cast<tjhandle>(handle_)));
  return out;
}

std::string encodePng(const Image& image) {
  checkRgba8(image, "PNG");
  std::vector<uint8_t> rgb(image.pixelCount() * 3);
  const std::span<const uint8_t> rgba = image.bytes();
  for (uint64_t i = 0; i < image.pixelCount(); ++i) {
    rgb[3 * i] = rgba[4 * i];
    rgb[3 * i + 1] = rgba[4 * i + 1];
    rgb[3 * i + 2] = rgba[4 * i + 2];
  }
  std::string out;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<char*>(data), size);
  };
  if (!stbi_write_png_to_func(append, &out, int(image.width()), int(image.height()), 3, rgb.data(),
                              int(image.width() * 3)))
    throw Error(ErrorCode::Io, "PNG encoding failed");
  return out;
}

}  // namespace sb::detail
