#pragma once
// Draw groups of a model made of small pieces (a molecule's atoms and bonds), decided
// from the pieces alone, before any triangle exists: every rank of a distributed
// placement computes the same groups and then tessellates only the ones it holds.
#include <cstdint>
#include <functional>
#include <vector>

#include "sortboth/scene.hpp"

namespace sb::detail {

/// One piece as the grouping sees it.
struct Piece {
  Aabb bounds;  ///< of its vertices, exactly
  uint32_t triangles = 0;
  uint32_t vertices = 0;  ///< what append adds, to reserve the held share exactly
  bool translucent = false;
};

/// Appends piece `id`'s triangles (and vertices) to the scene.
using AppendPiece = std::function<void(Scene& scene, uint32_t id)>;

/// Pieces in groups of about groupSize triangles by recursive median splits of their
/// centres (a piece is never cut), pieces inside a group in id order (the vertex cache),
/// cost cells by the same splits. Fills the scene's groups, cost cells, tree and bounds;
/// then the triangles of the groups `hold(scene)` returns, through append.
void buildPieceGroups(Scene& scene, const std::vector<Piece>& pieces, uint32_t groupSize, const AppendPiece& append,
                      const std::function<GroupRange(const Scene&)>& hold);

/// Where a held piece's vertices and indices go in the scene; kNotHeld for the others.
struct PiecePlacement {
  static constexpr uint32_t kNotHeld = 0xffffffffu;
  uint32_t firstVertex = kNotHeld;
  uint32_t firstIndex = kNotHeld;
  bool held() const { return firstIndex != kNotHeld; }
};

/// buildPieceGroups for a loader that fills pieces in its own order (a glTF file's
/// primitives): the scene's vertices and indices are sized to the held share, and each
/// held piece's place in them is returned, for the caller to write.
std::vector<PiecePlacement> placePieceGroups(Scene& scene, const std::vector<Piece>& pieces, uint32_t groupSize,
                                             const std::function<GroupRange(const Scene&)>& hold);

/// Fits every tree node's bounds and oriented box to its groups (a leaf) or its
/// children's boxes, children after parents in `tree` (as both group builders emit it).
void fitGroupTreeBoxes(std::vector<GroupNode>& tree, const std::vector<DrawGroup>& groups);

}  // namespace sb::detail
