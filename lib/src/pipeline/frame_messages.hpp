#pragma once
// The messages of one distributed frame besides the tile and slab assignments
// (sortboth/pipeline.hpp) and the compositing pieces: their tags and their wire formats.
// Every decode checks sizes, ranges and finiteness and throws sb::Error(Transport).
#include <cstdint>
#include <span>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/frame_stats.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/pipeline.hpp"

namespace sb::detail {

/// Message tags; the compositing schedules use others (lib/src/composite/).
namespace tags {
inline constexpr int kMetadata = 3;         // rank 0 -> every render rank (world), once: its scene's fingerprint
inline constexpr int kFrameCommand = 5;     // rank 0 -> every render rank (world)
inline constexpr int kTileAssignment = 10;  // rank 0 -> heads (client and heads)
inline constexpr int kSlabAssignment = 15;  // head -> its nodes (cluster)
inline constexpr int kTile = 20;            // head -> rank 0 (client and heads)
inline constexpr int kOverlay = 30;         // head -> rank 0 (client and heads)
inline constexpr int kNodeReport = 40;      // node -> rank 0 (world)
inline constexpr int kSlabReport = 45;      // node -> its head (cluster): for the slab shares
}  // namespace tags

/// What rank 0 tells every render rank before each frame, or that the run is over.
struct FrameCommand {
  enum class Kind : uint32_t { Render = 1, Close = 2 };
  Kind kind = Kind::Render;
  uint32_t frame = 0;  ///< 1, 2, ... (strictly increasing)
  uint32_t width = 0, height = 0;
  bool overlay = false;
  bool sparse = true;          ///< layer pieces in the active-pixel encoding, this frame
  bool renderFeedback = true;  ///< heads learn slab shares from this frame
  Camera camera;

  std::vector<uint8_t> encode() const;
  /// Checks the kind, a frame size within [1, kMaxFrameSide] and a finite camera.
  static FrameCommand decode(std::span<const uint8_t> bytes);
};

/// What a node reports after its frame: to rank 0 (stats, cost map) and to its head (slab shares).
std::vector<uint8_t> encodeNodeReport(const NodeFrameStats& report);
/// Checks the size, finite non-negative times and the device.
NodeFrameStats decodeNodeReport(std::span<const uint8_t> bytes);

/// Whether every value of the camera is finite.
bool isFinite(const Camera& camera);
/// Throws sb::Error(Transport) unless the rectangle lies inside the frame and is not empty.
void checkTileInFrame(const Rect& tile, uint32_t width, uint32_t height, const char* what);
/// Throws sb::Error(Transport) unless every group ID is below groupCount.
void checkGroupIds(const std::vector<uint32_t>& groups, size_t groupCount, const char* what);

}  // namespace sb::detail
