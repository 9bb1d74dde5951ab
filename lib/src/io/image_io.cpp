// EXR/PNG through OpenImageIO, written atomically via detail::AtomicFile.
#include "sortboth/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "image/half.hpp"
#include "io/atomic_file.hpp"
#include "sortboth/error.hpp"

namespace sb {
namespace {

namespace fs = std::filesystem;

enum class FileKind { Exr, Png };

FileKind fileKind(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".exr") return FileKind::Exr;
  if (ext == ".png") return FileKind::Png;
  throw Error(ErrorCode::InvalidArgument,
              "unsupported image extension '" + ext + "' for " + path.string() + " (use .exr or .png)");
}

void requireFolder(const fs::path& path) {
  const fs::path folder = path.parent_path();
  if (!folder.empty() && !fs::is_directory(folder)) {
    throw Error(ErrorCode::Io, "cannot write " + path.string() + ": folder " + folder.string() + " does not exist");
  }
}

// Writes pixels (float or uint8, interleaved) with spec through a temporary file.
void writeAtomically(const fs::path& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type, const void* pixels) {
  requireFolder(path);
  detail::AtomicFile file(path);
  auto output = OIIO::ImageOutput::create(path.string());
  if (!output) throw Error(ErrorCode::Io, "cannot write " + path.string() + ": " + OIIO::geterror());
  if (!output->open(file.temporaryPath().string(), spec) || !output->write_image(type, pixels) || !output->close()) {
    throw Error(ErrorCode::Io, "cannot write " + path.string() + ": " + output->geterror());
  }
  output.reset();
  file.commit();
}

int channelIndex(const OIIO::ImageSpec& spec, const char* name) {
  for (int i = 0; i < spec.nchannels; ++i)
    if (spec.channelnames[static_cast<size_t>(i)] == name) return i;
  return -1;
}

}  // namespace

void writeImage(const fs::path& path, const Image& image, const ImageWriteOptions& options) {
  const FileKind kind = fileKind(path);
  if (image.pixelCount() == 0)
    throw Error(ErrorCode::InvalidArgument, "cannot write an empty image to " + path.string());
  const int w = static_cast<int>(image.width());
  const int h = static_cast<int>(image.height());
  if (kind == FileKind::Png) {
    const Image rgba8 = convertImage(image, PixelFormat::Rgba8);
    OIIO::ImageSpec spec(w, h, 4, OIIO::TypeDesc::UINT8);
    spec.alpha_channel = 3;  // OIIO turns our premultiplied data into PNG's straight alpha
    writeAtomically(path, spec, OIIO::TypeDesc::UINT8, rgba8.bytes().data());
    return;
  }
  const bool withDepth = options.includeDepth && image.hasDepth();
  const int channels = withDepth ? 5 : 4;
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::HALF);
  spec.channelnames = {"R", "G", "B", "A"};
  spec.alpha_channel = 3;
  if (withDepth) {
    spec.channelnames.push_back("Z");
    spec.z_channel = 4;
    spec.channelformats = {OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF,
                           OIIO::TypeDesc::FLOAT};
  }
  if (!withDepth) {
    // Straight to half: RGBA16F as it is, RGBA8 through a 256-entry table (no float pass).
    std::vector<uint16_t> halves(image.pixelCount() * 4);
    if (image.format() == PixelFormat::Rgba16F) {
      std::memcpy(halves.data(), image.bytes().data(), halves.size() * 2);
    } else {
      uint16_t table[256];
      for (int v = 0; v < 256; ++v) table[v] = detail::floatToHalf(static_cast<float>(v) / 255.0f);
      const uint8_t* bytes = image.bytes().data();
      for (size_t i = 0; i < halves.size(); ++i) halves[i] = table[bytes[i]];
    }
    writeAtomically(path, spec, OIIO::TypeDesc::HALF, halves.data());
    return;
  }
  std::vector<float> pixels(image.pixelCount() * static_cast<size_t>(channels));
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x) {
      const size_t i = uint64_t{y} * image.width() + x;
      const glm::vec4 v = image.pixelValue(x, y);
      for (int c = 0; c < 4; ++c) pixels[i * static_cast<size_t>(channels) + static_cast<size_t>(c)] = v[c];
      if (withDepth) pixels[i * 5 + 4] = image.depth()[i];
    }
  }
  writeAtomically(path, spec, OIIO::TypeDesc::FLOAT, pixels.data());
}

void writeDepthImage(const fs::path& path, const Image& image) {
  if (fileKind(path) != FileKind::Exr)
    throw Error(ErrorCode::InvalidArgument, "depth images must be .exr: " + path.string());
  if (!image.hasDepth()) throw Error(ErrorCode::InvalidArgument, "image has no depth to write to " + path.string());
  OIIO::ImageSpec spec(static_cast<int>(image.width()), static_cast<int>(image.height()), 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Z"};
  spec.z_channel = 0;
  writeAtomically(path, spec, OIIO::TypeDesc::FLOAT, image.depth().data());
}

Image readImage(const fs::path& path) {
  const FileKind kind = fileKind(path);
  auto input = OIIO::ImageInput::open(path.string());
  if (!input) throw Error(ErrorCode::Io, "cannot read " + path.string() + ": " + OIIO::geterror());
  const OIIO::ImageSpec spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw Error(ErrorCode::Io, "cannot read " + path.string() + ": empty image");
  }
  const auto w = static_cast<uint32_t>(spec.width);
  const auto h = static_cast<uint32_t>(spec.height);
  const auto n = static_cast<size_t>(spec.nchannels);
  std::vector<float> pixels(size_t{w} * h * n);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    throw Error(ErrorCode::Io, "cannot read " + path.string() + ": " + input->geterror());
  }
  // Grey files use channel 0 for R, G and B; a missing alpha means opaque.
  const int r = std::max(0, channelIndex(spec, "R"));
  const int g = channelIndex(spec, "G") >= 0 ? channelIndex(spec, "G") : r;
  const int b = channelIndex(spec, "B") >= 0 ? channelIndex(spec, "B") : r;
  const int a = spec.alpha_channel;
  const int z = channelIndex(spec, "Z");
  Image image(w, h, kind == FileKind::Png ? PixelFormat::Rgba8 : PixelFormat::Rgba16F);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const float* p = &pixels[(uint64_t{y} * w + x) * n];
      image.setPixelValue(x, y, {p[r], p[g], p[b], a >= 0 ? p[a] : 1.0f});
      if (z >= 0) image.depth()[uint64_t{y} * w + x] = p[z];
    }
  }
  return image;
}

}  // namespace sb
