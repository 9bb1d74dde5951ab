// glTF primitive instances as pieces: spans of file-order triangles cut into chunks.
#include "io/gltf_pieces.hpp"

#include <algorithm>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

// Triangles read at a time: bounds the scratch mesh of one span (a few MB), while
// connected parts that cross a span's end are cut there.
constexpr size_t kSpanTriangles = size_t{1} << 16;
// A chunk is a cost cell's worth: the piece grouping cuts no finer than a piece.
constexpr uint32_t kChunkTriangles = kCostCellTriangles;

// Each vertex of the chunk once, in the order of first use; calls put(k, v) for its
// k-th vertex v and index(i, k) for its i-th index. mark: per span vertex, all unset.
template <class PutVertex, class PutIndex>
uint32_t forChunkVertices(const Scene& span, const DrawGroup& chunk, std::vector<uint32_t>& mark, PutVertex put,
                          PutIndex index) {
  uint32_t next = 0;
  for (uint32_t i = 0; i < chunk.indexCount; ++i) {
    const uint32_t v = span.indices[chunk.firstIndex + i];
    if (mark[v] == PlacedPrimitive::kUnseen) put(mark[v] = next++, v);
    index(i, mark[v]);
  }
  for (uint32_t i = 0; i < chunk.indexCount; ++i) mark[span.indices[chunk.firstIndex + i]] = PlacedPrimitive::kUnseen;
  return next;
}

}  // namespace

void GltfPieces::chunk(const PlacedPrimitive& instance, size_t first, size_t end, bool withNormals) {
  span_.vertices.clear();
  span_.indices.clear();
  span_.groups.clear();
  instance.appendTriangles(first, end, withNormals, span_, seen_);
  if (span_.indices.empty()) return;
  if (groupSize_ != kOneGroupInFileOrder) return buildSpatialGroups(span_, kChunkTriangles);
  DrawGroup whole{.indexCount = uint32_t(span_.indices.size())};
  for (const Vertex& v : span_.vertices) whole.bounds.extend(v.position);
  for (int k = 0; k < 3; ++k)
    whole.translucent = whole.translucent || (span_.vertices[span_.indices[size_t(k)]].color >> 24) < 255u;
  span_.groups.push_back(whole);
}

void GltfPieces::add(const PlacedPrimitive& instance) {
  instanceFirstSpan_.push_back(spanFirstPiece_.size());
  const size_t triangles = instance.triangleCount();
  std::vector<uint32_t> mark;
  for (size_t first = 0; first < triangles; first += kSpanTriangles) {
    spanFirstPiece_.push_back(uint32_t(pieces_.size()));
    if (seen_.size() < instance.vertexCount()) seen_.resize(instance.vertexCount(), PlacedPrimitive::kUnseen);
    chunk(instance, first, std::min(triangles, first + kSpanTriangles), /*withNormals=*/false);
    mark.assign(span_.vertices.size(), PlacedPrimitive::kUnseen);
    for (const DrawGroup& c : span_.groups) {
      if (pieces_.size() == UINT32_MAX) throw Error(ErrorCode::InvalidArgument, "a glTF scene of more than 4G pieces");
      const uint32_t vertices = forChunkVertices(
          span_, c, mark, [](uint32_t, uint32_t) {}, [](uint32_t, uint32_t) {});
      pieces_.push_back(
          {.bounds = c.bounds, .triangles = c.indexCount / 3, .vertices = vertices, .translucent = c.translucent});
    }
  }
}

uint64_t GltfPieces::spanEnd(uint64_t instance) const {
  return instance + 1 < instanceFirstSpan_.size() ? instanceFirstSpan_[instance + 1] : spanFirstPiece_.size();
}

bool GltfPieces::spanWanted(uint64_t span) const {
  const uint32_t end = span + 1 < spanFirstPiece_.size() ? spanFirstPiece_[span + 1] : uint32_t(pieces_.size());
  for (uint32_t p = spanFirstPiece_[span]; p < end; ++p)
    if (placements_[p].held()) return true;
  return false;
}

bool GltfPieces::wanted(uint64_t instance) const {
  for (uint64_t s = instanceFirstSpan_.at(instance); s < spanEnd(instance); ++s)
    if (spanWanted(s)) return true;
  return false;
}

void GltfPieces::fill(uint64_t instance, PlacedPrimitive& placed, Scene& scene) {
  if (placed.needsFaceNormals()) placed.computeFaceNormals();
  if (seen_.size() < placed.vertexCount()) seen_.resize(placed.vertexCount(), PlacedPrimitive::kUnseen);
  std::vector<uint32_t> mark;
  const uint64_t firstSpan = instanceFirstSpan_.at(instance);
  for (uint64_t s = firstSpan; s < spanEnd(instance); ++s) {
    if (!spanWanted(s)) continue;
    const size_t first = size_t(s - firstSpan) * kSpanTriangles;
    chunk(placed, first, std::min(placed.triangleCount(), first + kSpanTriangles), /*withNormals=*/true);
    const uint32_t firstPiece = spanFirstPiece_[s];
    const uint32_t end = s + 1 < spanFirstPiece_.size() ? spanFirstPiece_[s + 1] : uint32_t(pieces_.size());
    if (span_.groups.size() != end - firstPiece)
      throw Error(ErrorCode::Internal, "a glTF span cut into other chunks the second time");
    mark.assign(span_.vertices.size(), PlacedPrimitive::kUnseen);
    for (uint32_t c = 0; c < span_.groups.size(); ++c) {
      const PiecePlacement at = placements_[firstPiece + c];
      if (!at.held()) continue;
      // The place was sized by the first reading: check before writing into it.
      const Piece& piece = pieces_[firstPiece + c];
      const DrawGroup& chunk = span_.groups[c];
      const auto ignore = [](uint32_t, uint32_t) {};
      if (chunk.indexCount != 3 * piece.triangles ||
          forChunkVertices(span_, chunk, mark, ignore, ignore) != piece.vertices)
        throw Error(ErrorCode::Internal, "a glTF chunk has other triangles or vertices the second time");
      forChunkVertices(
          span_, chunk, mark, [&](uint32_t k, uint32_t v) { scene.vertices[at.firstVertex + k] = span_.vertices[v]; },
          [&](uint32_t i, uint32_t k) { scene.indices[at.firstIndex + i] = at.firstVertex + k; });
    }
  }
}

}  // namespace sb::detail
