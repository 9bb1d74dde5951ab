// Display tiles: [magic][codec][size of the active-pixel message][compressed message]
// for LZ4 and zstd; the raw pixels for None.
#include "pipeline/display_tiles.hpp"

#include <lz4.h>
#include <zstd.h>

#include <cstring>
#include <string>

#include "composite/active_pixels.hpp"
#include "sortboth/error.hpp"

namespace sb {

DisplayCompression parseDisplayCompression(const std::string& text) {
  if (text == "none") return DisplayCompression::None;
  if (text == "lz4") return DisplayCompression::Lz4;
  if (text == "zstd") return DisplayCompression::Zstd;
  throw Error(ErrorCode::InvalidArgument, "display compression must be none, lz4 or zstd, not '" + text + "'");
}

const char* displayCompressionName(DisplayCompression compression) {
  switch (compression) {
    case DisplayCompression::None:
      return "none";
    case DisplayCompression::Lz4:
      return "lz4";
    case DisplayCompression::Zstd:
      return "zstd";
  }
  return "?";
}

namespace detail {
namespace {

constexpr uint32_t kMagic = 0x4C495444;  // "DTIL"
constexpr size_t kHeaderBytes = 16;
constexpr int kZstdLevel =
    1;  // docs/performance.md: level 1 is the fast end; higher levels cost the heads more than they save

[[noreturn]] void corrupt(const std::string& why) {
  throw Error(ErrorCode::Transport, "malformed display tile (" + why + ")");
}

// The largest active-pixel message of a tile: every run one empty and one active pixel.
uint64_t largestRunsMessage(uint64_t pixels) { return 4 + 8 * (pixels + 1) + 4 * pixels; }

}  // namespace

std::vector<uint8_t> encodeDisplayTile(const Image& tile, DisplayCompression compression) {
  static_assert(sizeof(int) == 4);
  if (tile.format() != PixelFormat::Rgba8) throw Error(ErrorCode::Internal, "display tiles are RGBA8");
  const std::span<const uint8_t> pixels = tile.bytes();
  if (compression == DisplayCompression::None) return {pixels.begin(), pixels.end()};
  const std::vector<uint8_t> runs = encodeActivePixels(pixels.data(), nullptr, tile.pixelCount(), 4);
  std::vector<uint8_t> out;
  size_t packed = 0;
  if (compression == DisplayCompression::Lz4 && runs.size() > size_t(LZ4_MAX_INPUT_SIZE))
    compression = DisplayCompression::Zstd;  // LZ4 takes at most 2 GB; the message says which codec
  if (compression == DisplayCompression::Lz4) {
    out.resize(kHeaderBytes + size_t(LZ4_compressBound(int(runs.size()))));
    packed = size_t(LZ4_compress_default(reinterpret_cast<const char*>(runs.data()),
                                         reinterpret_cast<char*>(out.data() + kHeaderBytes), int(runs.size()),
                                         int(out.size() - kHeaderBytes)));
    if (packed == 0) throw Error(ErrorCode::Internal, "LZ4 compression failed");
  } else {
    out.resize(kHeaderBytes + ZSTD_compressBound(runs.size()));
    packed = ZSTD_compress(out.data() + kHeaderBytes, out.size() - kHeaderBytes, runs.data(), runs.size(), kZstdLevel);
    if (ZSTD_isError(packed))
      throw Error(ErrorCode::Internal, std::string("zstd compression failed: ") + ZSTD_getErrorName(packed));
  }
  out.resize(kHeaderBytes + packed);
  const uint32_t codec = uint32_t(compression);
  const uint64_t size = runs.size();
  std::memcpy(out.data(), &kMagic, 4);
  std::memcpy(out.data() + 4, &codec, 4);
  std::memcpy(out.data() + 8, &size, 8);
  return out;
}

void decodeDisplayTile(std::span<const uint8_t> message, DisplayCompression compression, Image& tile) {
  const std::span<uint8_t> pixels = tile.bytes();
  if (compression == DisplayCompression::None) {
    if (message.size() != pixels.size())
      corrupt(std::to_string(message.size()) + " bytes for " + std::to_string(pixels.size()));
    std::memcpy(pixels.data(), message.data(), pixels.size());
    return;
  }
  if (message.size() < kHeaderBytes) corrupt("no header");
  uint32_t magic = 0, codec = 0;
  uint64_t size = 0;
  std::memcpy(&magic, message.data(), 4);
  std::memcpy(&codec, message.data() + 4, 4);
  std::memcpy(&size, message.data() + 8, 8);
  if (magic != kMagic) corrupt("bad magic");
  if (codec != uint32_t(DisplayCompression::Lz4) && codec != uint32_t(DisplayCompression::Zstd))
    corrupt("codec " + std::to_string(codec));
  compression = DisplayCompression(codec);
  if (size > largestRunsMessage(tile.pixelCount())) corrupt("a run message larger than the tile allows");
  std::vector<uint8_t> runs(size);
  const std::span<const uint8_t> packed = message.subspan(kHeaderBytes);
  if (compression == DisplayCompression::Lz4) {
    if (packed.size() > size_t(LZ4_MAX_INPUT_SIZE) || size > size_t(LZ4_MAX_INPUT_SIZE) * 255)
      corrupt("too large for LZ4");
    const int n = LZ4_decompress_safe(reinterpret_cast<const char*>(packed.data()),
                                      reinterpret_cast<char*>(runs.data()), int(packed.size()), int(runs.size()));
    if (n < 0 || uint64_t(n) != size) corrupt("LZ4 data");
  } else {
    const size_t n = ZSTD_decompress(runs.data(), runs.size(), packed.data(), packed.size());
    if (ZSTD_isError(n) || n != size) corrupt("zstd data");
  }
  forEachActiveRun(runs, tile.pixelCount(), 4, false, [&](const ActiveRun& run) {
    std::memcpy(pixels.data() + run.pixel * 4, run.colour, run.count * 4);
  });
}

}  // namespace detail
}  // namespace sb
