#pragma once
// The work assignments of one frame and their wire format: the client's tile for each
// cluster head, and each head's split of its tile into per-node slab assignments.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/geometry.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/slabs.hpp"

namespace sb {

/// What the client sends a cluster head: its tile and the groups touching it.
struct TileAssignment {
  Rect tile;
  std::vector<uint32_t> groups;
  std::vector<uint8_t> encode() const;
  /// Throws sb::Error(Transport) on a malformed message.
  static TileAssignment decode(std::span<const uint8_t> bytes);
};

/// What a head sends each node of its cluster (and keeps for itself).
struct SlabAssignment {
  Rect tile;
  DepthSlab slab;  ///< the head's floats, bit for bit: neighbours share boundaries
  std::vector<uint32_t> groups;
  std::vector<uint8_t> encode() const;
  /// Throws sb::Error(Transport) on a malformed message.
  static SlabAssignment decode(std::span<const uint8_t> bytes);
};

/// Phase 2 at a head: the tile's groups split among the cluster's nodes by capability,
/// as depth slabs (ILCA) or, for the depth modes, contiguous runs of groups (object split).
std::vector<SlabAssignment> splitTile(const Scene& scene, const Camera& camera, uint32_t frameWidth,
                                      uint32_t frameHeight, const TileAssignment& tile,
                                      const std::vector<float>& nodeCapability, PipelineMode mode);

/// Phase 2 at a head with distributed data: each node gets the tile's groups it owns.
std::vector<SlabAssignment> splitTileByOwner(const TileAssignment& tile, const std::vector<GroupRange>& owners);

/// Why the mode cannot run with this placement, or "" when it can: distributed data
/// needs a depth mode (sort-both-depth, sort-last-depth).
std::string placementRefusal(PipelineMode mode, DataPlacement placement);

}  // namespace sb
