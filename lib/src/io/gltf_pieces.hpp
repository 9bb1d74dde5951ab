#pragma once
// A glTF scene's triangles as pieces for the piece grouping (scene/piece_groups.hpp), so
// that a rank groups the whole model from a few bytes per piece and then builds only the
// vertices of the groups it holds. Each primitive instance (a primitive under one node or
// GPU instance) is read in spans of file-order triangles, and each span is cut into
// chunks by the triangle grouping of spatial_groups.cpp: a chunk is a piece. The loader
// reads the file twice: add() on every instance, then fill() on the instances it holds.
#include <cstdint>
#include <vector>

#include "io/gltf_primitive.hpp"
#include "scene/piece_groups.hpp"

namespace sb::detail {

class GltfPieces {
 public:
  /// groupSize kOneGroupInFileOrder keeps each span whole, in file order.
  explicit GltfPieces(uint32_t groupSize) : groupSize_(groupSize) {}

  /// First reading: the pieces of the next instance (instances come numbered 0, 1, ...).
  void add(const PlacedPrimitive& instance);
  const std::vector<Piece>& pieces() const { return pieces_; }
  uint64_t instanceCount() const { return instanceFirstSpan_.size(); }

  /// Where each piece goes (placePieceGroups); afterwards wanted and fill apply.
  void place(std::vector<PiecePlacement> placements) { placements_ = std::move(placements); }
  /// Whether any piece of instance i is held.
  bool wanted(uint64_t instance) const;
  /// Second reading: writes instance i's held pieces into the scene at their places.
  void fill(uint64_t instance, PlacedPrimitive& placed, Scene& scene);

 private:
  uint64_t spanEnd(uint64_t instance) const;
  bool spanWanted(uint64_t span) const;
  /// Triangles [first, end) of the instance, cut into chunks (span_'s groups).
  void chunk(const PlacedPrimitive& instance, size_t first, size_t end, bool withNormals);

  uint32_t groupSize_;
  std::vector<Piece> pieces_;
  std::vector<uint32_t> spanFirstPiece_;     // per span, in order
  std::vector<uint64_t> instanceFirstSpan_;  // per instance, in order
  std::vector<PiecePlacement> placements_;
  Scene span_;                  // scratch: one span's vertices, indices and chunks
  std::vector<uint32_t> seen_;  // scratch: per source vertex, PlacedPrimitive::kUnseen
};

}  // namespace sb::detail
