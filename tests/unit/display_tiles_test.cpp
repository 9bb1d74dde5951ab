// Tiles on their way to the display: every codec gives the tile back bit for bit, and a
// corrupt or hostile message is an sb::Error(Transport), never a crash.
#include "pipeline/display_tiles.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

// Mostly empty, with runs of active pixels of every length, some translucent.
Image sparseTile(uint32_t w, uint32_t h, double coverage, uint32_t seed) {
  Image tile(w, h);
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (uint64_t i = 0; i < tile.pixelCount(); ++i) {
    if (u(random) >= coverage) continue;
    uint8_t* p = tile.bytes().data() + 4 * i;
    p[3] = uint8_t(1 + random() % 255);
    for (int c = 0; c < 3; ++c) p[c] = uint8_t(random() % (p[3] + 1));  // premultiplied: colour <= alpha
  }
  return tile;
}

constexpr DisplayCompression kAll[] = {DisplayCompression::None, DisplayCompression::Lz4, DisplayCompression::Zstd};

TEST(DisplayTiles, EveryCodecGivesTheTileBackBitForBit) {
  for (const auto& [w, h, coverage] : {std::tuple{97u, 61u, 0.3}, std::tuple{1u, 1u, 1.0}, std::tuple{64u, 48u, 0.0},
                                       std::tuple{200u, 3u, 1.0}, std::tuple{333u, 77u, 0.02}}) {
    const Image tile = sparseTile(w, h, coverage, w * 31 + h);
    for (const DisplayCompression codec : kAll) {
      const std::vector<uint8_t> message = encodeDisplayTile(tile, codec);
      Image back(w, h);
      decodeDisplayTile(message, codec, back);
      EXPECT_TRUE(std::equal(tile.bytes().begin(), tile.bytes().end(), back.bytes().begin()))
          << displayCompressionName(codec) << " " << w << "x" << h << " coverage " << coverage;
    }
  }
}

TEST(DisplayTiles, SparseTilesShrink) {
  const Image tile = sparseTile(640, 480, 0.2, 5);
  const size_t raw = tile.bytes().size();
  EXPECT_EQ(encodeDisplayTile(tile, DisplayCompression::None).size(), raw);
  EXPECT_LT(encodeDisplayTile(tile, DisplayCompression::Lz4).size(), raw / 3);
  EXPECT_LT(encodeDisplayTile(tile, DisplayCompression::Zstd).size(), raw / 3);
  EXPECT_LT(encodeDisplayTile(Image(640, 480), DisplayCompression::Lz4).size(), 100u);  // an empty tile is a few bytes
}

TEST(DisplayTiles, CorruptMessagesAreTransportErrors) {
  const Image tile = sparseTile(50, 40, 0.4, 9);
  const auto refused = [&](std::vector<uint8_t> message, DisplayCompression codec) {
    Image back(50, 40);
    try {
      decodeDisplayTile(message, codec, back);
    } catch (const Error& e) {
      return e.code() == ErrorCode::Transport;
    }
    return false;
  };
  for (const DisplayCompression codec : {DisplayCompression::Lz4, DisplayCompression::Zstd}) {
    const std::vector<uint8_t> good = encodeDisplayTile(tile, codec);
    EXPECT_TRUE(refused({}, codec));
    EXPECT_TRUE(refused({good.begin(), good.begin() + 10}, codec));  // no header
    EXPECT_TRUE(refused({good.begin(), good.end() - 5}, codec));     // truncated data
    std::vector<uint8_t> bad = good;
    bad[0] ^= 1;  // magic
    EXPECT_TRUE(refused(bad, codec));
    bad = good;  // codec
    bad[4] = 9;
    EXPECT_TRUE(refused(bad, codec));
    bad = good;
    const uint64_t huge = uint64_t{1} << 40;  // a declared size no tile of this size can have
    std::memcpy(bad.data() + 8, &huge, 8);
    EXPECT_TRUE(refused(bad, codec));
    bad = good;
    for (size_t i = 16; i < bad.size(); i += 3) bad[i] ^= 0x5a;  // garbled data
    EXPECT_TRUE(refused(bad, codec));
  }
  EXPECT_TRUE(refused(std::vector<uint8_t>(50 * 40 * 4 - 1), DisplayCompression::None));
  // A message made for a larger tile describes pixels outside this one.
  EXPECT_TRUE(refused(encodeDisplayTile(sparseTile(80, 60, 1.0, 3), DisplayCompression::Lz4), DisplayCompression::Lz4));
}

TEST(DisplayTiles, NamesParse) {
  for (const DisplayCompression codec : kAll) EXPECT_EQ(parseDisplayCompression(displayCompressionName(codec)), codec);
  EXPECT_THROW(parseDisplayCompression("gzip"), Error);
}

}  // namespace
}  // namespace sb::detail
