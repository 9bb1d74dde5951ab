#include "composite/pieces.hpp"

#include <cstring>

#include "sortboth/error.hpp"

namespace sb::detail {

Image rowsOf(const Image& image, uint32_t first, uint32_t count, CompositeMode mode) {
  if (count == 0) return {};
  Image piece = cropImage(image, {0, first, image.width(), count});
  if (mode == CompositeMode::Over) piece.clearDepth();
  return piece;
}

uint64_t wireBytes(uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode) {
  return uint64_t{width} * rows * (bytesPerPixel(format) + (mode == CompositeMode::Depth ? 4 : 0));
}

std::vector<uint8_t> encode(const Image& piece, CompositeMode mode) {
  std::vector<uint8_t> bytes(piece.bytes().begin(), piece.bytes().end());
  if (mode == CompositeMode::Depth) {
    const auto* d = reinterpret_cast<const uint8_t*>(piece.depth().data());
    bytes.insert(bytes.end(), d, d + piece.pixelCount() * sizeof(float));
  }
  return bytes;
}

Image decode(const std::vector<uint8_t>& bytes, uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode) {
  Image piece(width, rows, format);
  const size_t colour = piece.bytes().size();
  std::memcpy(piece.bytes().data(), bytes.data(), colour);
  if (mode == CompositeMode::Depth) std::memcpy(piece.depth().data(), bytes.data() + colour, piece.pixelCount() * sizeof(float));
  return piece;
}

Image combine(const Image& front, const Image& back, CompositeMode mode) {
  if (mode == CompositeMode::Over) return compositeOver(front, back);
  const std::vector<Image> pair{front, back};
  return compositeByDepth(pair);
}

void sendRows(Transport& t, int to, int tag, const Image& image, uint32_t first, uint32_t count, CompositeMode mode) {
  if (count == 0) return;
  const std::vector<uint8_t> bytes = encode(rowsOf(image, first, count, mode), mode);
  t.send(to, tag, bytes);
}

Image receiveRows(Transport& t, int from, int tag, uint32_t width, uint32_t count, PixelFormat format, CompositeMode mode) {
  if (count == 0) return {};
  std::vector<uint8_t> bytes(wireBytes(width, count, format, mode));
  t.recv(from, tag, bytes);
  return decode(bytes, width, count, format, mode);
}

}  // namespace sb::detail
