#pragma once
// Row ranges of layers as they travel between ranks, and how two of them combine.
#include <cstdint>
#include <vector>

#include "sortboth/composite.hpp"

namespace sb::detail {

/// Rows [first, first + count) of image (depth included in depth mode); count may be 0.
Image rowsOf(const Image& image, uint32_t first, uint32_t count, CompositeMode mode);

/// Bytes on the wire for rows of `width` pixels: colour, plus 4 bytes of depth in depth mode.
uint64_t wireBytes(uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode);
std::vector<uint8_t> encode(const Image& piece, CompositeMode mode);
Image decode(const std::vector<uint8_t>& bytes, uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode);

/// front over back (over mode) or the nearer of the two (depth mode; ties keep front).
Image combine(const Image& front, const Image& back, CompositeMode mode);

/// Sends rows of image to `to` / receives rows from `from` (sizes agreed by both sides).
void sendRows(Transport& t, int to, int tag, const Image& image, uint32_t first, uint32_t count, CompositeMode mode);
Image receiveRows(Transport& t, int from, int tag, uint32_t width, uint32_t count, PixelFormat format, CompositeMode mode);

}  // namespace sb::detail
