#pragma once
// Row ranges of layers as they travel between ranks, and how two of them combine.
#include <cstdint>
#include <vector>

#include "sortboth/composite.hpp"

namespace sb::detail {

/// This rank's position in the depth order (0 = nearest).
inline uint32_t positionOfRank(const std::vector<int>& rankAtPosition, int rank) {
  for (uint32_t p = 0; p < rankAtPosition.size(); ++p)
    if (rankAtPosition[p] == rank) return p;
  return 0;  // unreachable: run() checked that the order is a permutation
}

/// Rows [first, first + count) of image (depth included in depth mode); count may be 0.
Image rowsOf(const Image& image, uint32_t first, uint32_t count, CompositeMode mode);

/// Bytes on the wire for rows of `width` pixels: colour, plus 4 bytes of depth in depth mode.
uint64_t wireBytes(uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode);
std::vector<uint8_t> encode(const Image& rows, CompositeMode mode);
Image decode(const std::vector<uint8_t>& bytes, uint32_t width, uint32_t rows, PixelFormat format, CompositeMode mode);

/// front over back (over mode) or the nearer of the two (depth mode; ties keep front). `front` is taken by value: depth mode merges into it in
/// place, so callers that move their accumulator in copy nothing.
Image combine(Image front, const Image& back, CompositeMode mode);
/// The same with the job's merger (CompositeJob::merger, else the C++ kernels).
Image combine(Image front, const Image& back, const CompositeJob& job);
/// Layers in depth order (front first) merged by the job's merger.
Image mergeLayers(const std::vector<Image>& frontToBack, const CompositeJob& job);

/// Active-pixel encoding: [runs][(empty, active) pixel counts per run][active pixels only].
/// Empty = all colour bytes zero (and depth 1.0 in depth mode).
std::vector<uint8_t> encodeSparse(const Image& rows, CompositeMode mode);
Image decodeSparse(const std::vector<uint8_t>& bytes, uint32_t width, uint32_t rows, PixelFormat format,
                   CompositeMode mode);

/// Dense depth-mode rows travel as two messages: colour with the schedule's tag, depth
/// with tag + kDepthTagOffset (so both go straight from and into images).
inline constexpr int kDepthTagOffset = 20000;

/// Sends rows of image to `to` / receives rows from `from` (row counts agreed by both
/// sides); sparse uses the active-pixel encoding, so message sizes vary.
void sendRows(Transport& t, int to, int tag, const Image& image, uint32_t first, uint32_t count, CompositeMode mode,
              bool sparse = false);
Image receiveRows(Transport& t, int from, int tag, uint32_t width, uint32_t count, PixelFormat format,
                  CompositeMode mode, bool sparse = false);

/// Receives rows from `from` (as receiveRows) that lie behind `front` and composites them
/// into it. On the C++ kernels sparse RGBA8 messages are merged run by run straight from
/// the message, so empty pixels cost nothing; everything else is received whole and combined.
void receiveBehind(Transport& t, int from, int tag, Image& front, const CompositeJob& job);

/// Whether receiveBehind and mergeInFront merge sparse messages run by run for this job.
bool mergesRuns(const Image& rows, const CompositeJob& job);
/// Composites a sparse message (sendRows with sparse) of rows that lie in front of `back`
/// into it, run by run, with the result of combine(decodeSparse(message), back). Needs mergesRuns.
void mergeInFront(const std::vector<uint8_t>& message, Image& back, CompositeMode mode);

}  // namespace sb::detail
