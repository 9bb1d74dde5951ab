#pragma once
// A finished tile on its way from a head to the display: raw RGBA8, or its active-pixel
// runs (composite/active_pixels.hpp) compressed with LZ4 or zstd. Decoding checks every
// size and bound: a corrupt or hostile message is an sb::Error(Transport).
#include <cstdint>
#include <span>
#include <vector>

#include "sortboth/image.hpp"
#include "sortboth/pipeline.hpp"

namespace sb::detail {

/// An RGBA8 tile (colour only) as a display message.
std::vector<uint8_t> encodeDisplayTile(const Image& tile, DisplayCompression compression);

/// Fills `tile` (RGBA8, already sized, every pixel transparent black) from a message;
/// `compression` None expects raw pixels, the others either compressed codec.
void decodeDisplayTile(std::span<const uint8_t> message, DisplayCompression compression, Image& tile);

}  // namespace sb::detail
