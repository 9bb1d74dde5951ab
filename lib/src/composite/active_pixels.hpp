#pragma once
// Which pixels of a run of rows are empty, found 8 at a time, and the active-pixel
// encoding built from that (the wire format of encodeSparse in pieces.hpp).
#include <cstdint>
#include <functional>
#include <vector>

namespace sb::detail {

/// Bit i of word i / 64 is set when pixel i is empty: every colour byte zero and, when
/// depth is given, depth exactly 1.0 (the far plane). bytesPerPixel is 4 or 8.
std::vector<uint64_t> emptyPixelMask(const uint8_t* colour, const float* depth, uint64_t pixels,
                                     uint32_t bytesPerPixel);

/// [run count][(empty, active) pixel counts per run][active colour, then depth, per run].
std::vector<uint8_t> encodeActivePixels(const uint8_t* colour, const float* depth, uint64_t pixels,
                                        uint32_t bytesPerPixel);

/// One run of active pixels as forEachActiveRun hands it over: the first pixel, the
/// count, its colour bytes and (depth mode) its depth bytes, both inside the message.
struct ActiveRun {
  uint64_t pixel;
  uint64_t count;
  const uint8_t* colour;
  const uint8_t* depth;  ///< not float-aligned; nullptr without depth
};

/// Walks an encodeActivePixels message of at most `pixels` pixels, checking every bound;
/// throws sb::Error(InvalidArgument) on a corrupt message.
void forEachActiveRun(const std::vector<uint8_t>& bytes, uint64_t pixels, uint32_t bytesPerPixel, bool withDepth,
                      const std::function<void(const ActiveRun&)>& visit);

}  // namespace sb::detail
