#include "composite/layer_rows.hpp"
#include "image/depth_merge.hpp"
#include "image/over_kernel.hpp"
#include "composite/active_pixels.hpp"

#include <cstring>
#include <span>

#include "sortboth/error.hpp"

namespace sb::detail {

Image rowsOf(const Image& image, uint32_t first, uint32_t count, CompositeMode mode) {
  if (count == 0) return {};
  if (uint64_t{first} + count > image.height())
    throw Error(ErrorCode::InvalidArgument, "composite: rows outside the layer");
  const auto rows = image.bytes().subspan(uint64_t{first} * image.rowBytes(), uint64_t{count} * image.rowBytes());
  // Colour only in over mode, which never reads depth; copied straight, never cleared first.
  const bool withDepth = mode == CompositeMode::Depth && image.hasDepth();
  const std::span<const float> depth =
      withDepth ? std::span<const float>(image.depth())
                      .subspan(uint64_t{first} * image.width(), uint64_t{count} * image.width())
                : std::span<const float>{};
  return Image(image.width(), count, image.format(), rows, depth);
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
  if (mode == CompositeMode::Depth)
    std::memcpy(piece.depth().data(), bytes.data() + colour, piece.pixelCount() * sizeof(float));
  return piece;
}

Image combine(Image front, const Image& back, CompositeMode mode) {
  if (mode == CompositeMode::Over) return compositeOver(front, back);
  // compositeByDepth's rule for two layers, without copying both into a vector first.
  if (front.width() != back.width() || front.height() != back.height() || front.format() != back.format()) {
    throw Error(ErrorCode::InvalidArgument, "composite: pieces differ in size or format");
  }
  detail::mergeNearer(front.bytes().data(), front.depth().data(), back.bytes().data(), back.depth().data(),
                      front.pixelCount(),
                      bytesPerPixel(front.format()));  // ties keep the front piece
  return front;
}

Image combine(Image front, const Image& back, const CompositeJob& job) {
  if (job.merger) return job.merger->merge({std::move(front), back}, job.mode);
  return combine(std::move(front), back, job.mode);
}

Image mergeLayers(const std::vector<Image>& frontToBack, const CompositeJob& job) {
  return job.merger ? job.merger->merge(frontToBack, job.mode) : compositeReference(frontToBack, job.mode);
}

std::vector<uint8_t> encodeSparse(const Image& piece, CompositeMode mode) {
  if (mode == CompositeMode::Depth && !piece.hasDepth()) {  // no depth written: all at the far plane
    Image withDepth = piece;
    withDepth.depth();
    return encodeSparse(withDepth, mode);
  }
  return encodeActivePixels(piece.bytes().data(), mode == CompositeMode::Depth ? piece.depth().data() : nullptr,
                            piece.pixelCount(), bytesPerPixel(piece.format()));
}

Image decodeSparse(const std::vector<uint8_t>& bytes, uint32_t width, uint32_t rows, PixelFormat format,
                   CompositeMode mode) {
  Image piece(width, rows, format);
  const bool depth = mode == CompositeMode::Depth;
  if (depth) piece.depth();  // cleared to 1.0 = empty
  const uint32_t bpp = bytesPerPixel(format);
  forEachActiveRun(bytes, piece.pixelCount(), bpp, depth, [&](const ActiveRun& run) {
    std::memcpy(piece.bytes().data() + run.pixel * bpp, run.colour, run.count * bpp);
    if (depth) std::memcpy(piece.depth().data() + run.pixel, run.depth, run.count * 4);
  });
  return piece;
}

void sendRows(Transport& t, int to, int tag, const Image& image, uint32_t first, uint32_t count, CompositeMode mode,
              bool sparse) {
  if (count == 0) return;
  if (sparse) {  // encoded straight from the image's rows
    const uint64_t offset = uint64_t{first} * image.width();
    const float* depth = mode == CompositeMode::Depth && image.hasDepth() ? image.depth().data() + offset : nullptr;
    if (mode == CompositeMode::Depth && !depth) {
      t.sendOwned(to, tag,
                  encodeSparse(rowsOf(image, first, count, mode), mode));  // no depth yet: all at the far plane
      return;
    }
    t.sendOwned(to, tag,
                encodeActivePixels(image.bytes().data() + offset * bytesPerPixel(image.format()), depth,
                                   uint64_t{count} * image.width(), bytesPerPixel(image.format())));
    return;
  }
  // Dense rows are contiguous in the image: colour goes straight from it; depth mode
  // appends the rows' depth in one assembly copy (the wire format of encode()).
  const std::span<const uint8_t> colour =
      image.bytes().subspan(uint64_t{first} * image.rowBytes(), uint64_t{count} * image.rowBytes());
  t.send(to, tag, colour);
  if (mode == CompositeMode::Depth) {  // the rows' depth as a second message, also straight from the image
    const auto* depth = reinterpret_cast<const uint8_t*>(image.depth().data() + uint64_t{first} * image.width());
    t.send(to, tag + kDepthTagOffset, {depth, uint64_t{count} * image.width() * sizeof(float)});
  }
}

Image receiveRows(Transport& t, int from, int tag, uint32_t width, uint32_t count, PixelFormat format,
                  CompositeMode mode, bool sparse) {
  if (count == 0) return {};
  if (sparse) return decodeSparse(t.recvMessage(from, tag), width, count, format, mode);
  Image piece(width, count, format);  // received straight into
  t.recv(from, tag, piece.bytes());
  if (mode == CompositeMode::Depth) {
    std::vector<float>& depth = piece.depth();
    t.recv(from, tag + kDepthTagOffset, {reinterpret_cast<uint8_t*>(depth.data()), depth.size() * sizeof(float)});
  }
  return piece;
}

bool mergesRuns(const Image& piece, const CompositeJob& job) {
  return job.sparse && piece.format() == PixelFormat::Rgba8 && !job.merger;
}

void receiveBehind(Transport& t, int from, int tag, Image& front, const CompositeJob& job) {
  const CompositeMode mode = job.mode;
  if (!mergesRuns(front, job)) {
    front = combine(std::move(front),
                    receiveRows(t, from, tag, front.width(), front.height(), front.format(), mode, job.sparse), job);
    return;
  }
  const bool depth = mode == CompositeMode::Depth;
  std::vector<float> runDepth;  // depth: the run's depths (the message is not float-aligned)
  uint8_t* colour = front.bytes().data();
  float* z = depth ? front.depth().data() : nullptr;
  // Empty pixels behind front change nothing, in either mode: only active runs are visited.
  forEachActiveRun(t.recvMessage(from, tag), front.pixelCount(), 4, depth, [&](const ActiveRun& run) {
    if (run.count == 0) return;  // an empty run: nothing to merge (and memcpy of no bytes needs no null source)
    if (depth) {
      runDepth.resize(run.count);
      std::memcpy(runDepth.data(), run.depth, run.count * 4);
      mergeNearer(colour + run.pixel * 4, z + run.pixel, run.colour, runDepth.data(), run.count, 4);  // ties keep front
    } else {
      overRgba8Under(colour + run.pixel * 4, run.colour, run.count * 4);
    }
  });
}

void mergeInFront(const std::vector<uint8_t>& message, Image& back, CompositeMode mode) {
  uint8_t* colour = back.bytes().data();
  if (mode == CompositeMode::Over) {  // an empty front pixel leaves back as it is
    forEachActiveRun(message, back.pixelCount(), 4, false, [&](const ActiveRun& run) {
      if (run.count > 0) overRgba8Into(run.colour, colour + run.pixel * 4, run.count * 4);
    });
    return;
  }
  // Depth: an empty front pixel (depth 1.0) still wins a tie, so between runs a back pixel
  // that is not nearer than 1.0 becomes empty, as in combine.
  float* z = back.depth().data();
  auto clearNotNearer = [&](uint64_t from, uint64_t to) {
    if (nearerOrEmpty(colour + from * 4, z + from, to - from)) return;  // the renderer never draws at 1.0
    for (uint64_t i = from; i < to; ++i) {
      uint32_t word;
      std::memcpy(&word, colour + i * 4, 4);
      if (!(z[i] < 1.0f || (z[i] == 1.0f && word == 0))) {
        std::memset(colour + i * 4, 0, 4);
        z[i] = 1.0f;
      }
    }
  };
  uint64_t done = 0;
  forEachActiveRun(message, back.pixelCount(), 4, true, [&](const ActiveRun& run) {
    clearNotNearer(done, run.pixel);
    done = run.pixel + run.count;
    if (run.count > 0) mergeInFrontRgba8(colour + run.pixel * 4, z + run.pixel, run.colour, run.depth, run.count);
  });
  clearNotNearer(done, back.pixelCount());
}

}  // namespace sb::detail
