// Groups of whole pieces (atoms, bond halves, glTF chunks) before tessellation: the
// median-split grouping (median_split_tree.hpp) with a piece as the item, so that it runs
// on a few bytes per piece instead of on the tessellated mesh.
#include "scene/piece_groups.hpp"

#include <algorithm>
#include <numeric>
#include <span>

#include "scene/median_split_tree.hpp"
#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

// Pieces as the grouping's items: their boxes' centres, their announced triangles, cells
// bounded by their boxes; a split never moves (a piece is whole by construction).
class PieceItems {
 public:
  explicit PieceItems(const std::vector<Piece>& pieces) : pieces_(pieces) {}
  size_t size() const { return pieces_.size(); }
  glm::vec3 centre(uint32_t p) const { return pieces_[p].bounds.center(); }
  uint64_t triangles(uint32_t p) const { return pieces_[p].triangles; }
  bool translucent(uint32_t p) const { return pieces_[p].translucent; }
  void extendCell(uint32_t p, Aabb& bounds) const { bounds.extend(pieces_[p].bounds); }
  uint32_t splitAt(std::vector<uint32_t>&, uint32_t, uint32_t mid, uint32_t) const { return mid; }

 private:
  const std::vector<Piece>& pieces_;
};

class PieceGrouper {
 public:
  PieceGrouper(const std::vector<Piece>& pieces, uint32_t groupSize)
      : pieces_(pieces), tree_(PieceItems(pieces), groupSize) {}

  void build() { tree_.build(); }

  // Fills the scene's metadata: groups (firstIndex 0 until tessellated), cells, tree, bounds.
  void emit(Scene& scene) {
    scene.groups.clear();
    scene.bounds = Aabb{};
    std::vector<glm::vec3> corners;
    for (size_t r = 0; r < tree_.ranges.size(); ++r) {
      const auto [begin, end] = tree_.ranges[r];
      if (3 * tree_.triangles(begin, end) > UINT32_MAX)
        throw Error(ErrorCode::InvalidArgument, scene.name + ": a draw group of over 1.4G triangles");
      DrawGroup group{.indexCount = uint32_t(3 * tree_.triangles(begin, end)),
                      .translucent = pieces_[tree_.order[begin]].translucent,
                      .firstCell = tree_.cellRanges[r].first,
                      .cellCount = tree_.cellRanges[r].second};
      corners.clear();
      for (uint32_t i = begin; i < end; ++i) {
        const Aabb& b = pieces_[tree_.order[i]].bounds;
        group.bounds.extend(b);
        for (int c = 0; c < 8; ++c) corners.push_back(b.corner(c));
      }
      group.box = fitOrientedBox(corners);
      scene.bounds.extend(group.bounds);
      scene.groups.push_back(group);
    }
    fitGroupTreeBoxes(tree_.tree, scene.groups);
    scene.groupTree = std::move(tree_.tree);
    scene.costCells = std::move(tree_.cells);
  }

  // Piece ids of group g, in draw order.
  std::span<const uint32_t> piecesOf(uint32_t g) const {
    const auto [begin, end] = tree_.ranges[g];
    return {tree_.order.data() + begin, end - begin};
  }

 private:
  const std::vector<Piece>& pieces_;
  MedianSplitTree<PieceItems> tree_;
};

}  // namespace

void fitGroupTreeBoxes(std::vector<GroupNode>& tree, const std::vector<DrawGroup>& groups) {
  // A parent's box is fitted to its children's corners, so it holds their boxes and
  // every vertex below.
  std::vector<glm::vec3> points;
  for (size_t n = tree.size(); n-- > 0;) {
    GroupNode& node = tree[n];
    node.bounds = Aabb{};
    for (uint32_t g = node.firstGroup; g < node.firstGroup + node.groupCount; ++g) node.bounds.extend(groups[g].bounds);
    if (node.isLeaf()) {
      node.box = groups[node.firstGroup].box;
      continue;
    }
    points.clear();
    for (const int32_t child : node.children)
      for (int c = 0; c < 8; ++c) points.push_back(tree[size_t(child)].box.corner(c));
    node.box = fitOrientedBox(points);
  }
}

namespace {

// Groups the pieces, fills the scene's metadata and checks that the held share fits;
// returns the grouper (for the pieces of each group) and the held groups.
std::pair<PieceGrouper, GroupRange> groupAndHold(Scene& scene, const std::vector<Piece>& pieces, uint32_t groupSize,
                                                 const std::function<GroupRange(const Scene&)>& hold,
                                                 uint64_t& vertices, uint64_t& indices) {
  if (groupSize == 0) throw Error(ErrorCode::InvalidArgument, "group size must be at least 1");
  PieceGrouper grouper(pieces, groupSize);
  grouper.build();
  grouper.emit(scene);
  const GroupRange held = hold ? hold(scene) : GroupRange{0, uint32_t(scene.groups.size())};
  if (held.end() > scene.groups.size())
    throw Error(ErrorCode::InvalidArgument, "the groups to hold run past the last group");
  vertices = 0;
  indices = 0;
  for (uint32_t g = held.first; g < held.end(); ++g) {
    for (uint32_t p : grouper.piecesOf(g)) {
      vertices += pieces[p].vertices;
      indices += 3 * uint64_t{pieces[p].triangles};
    }
  }
  if (vertices > UINT32_MAX / 2 || indices > UINT32_MAX) {
    throw Error(ErrorCode::InvalidArgument,
                scene.name +
                    ": too many triangles for one rank (lower the detail, or spread the model "
                    "over more render ranks with distributed data)");
  }
  checkSceneFits(vertices, indices, scene.name);
  return {std::move(grouper), held};
}

}  // namespace

void buildPieceGroups(Scene& scene, const std::vector<Piece>& pieces, uint32_t groupSize, const AppendPiece& append,
                      const std::function<GroupRange(const Scene&)>& hold) {
  uint64_t vertices = 0, indices = 0;
  const auto [grouper, held] = groupAndHold(scene, pieces, groupSize, hold, vertices, indices);
  scene.vertices.clear();
  scene.indices.clear();
  scene.vertices.reserve(vertices);
  scene.indices.reserve(indices);
  for (uint32_t g = 0; g < scene.groups.size(); ++g) {
    DrawGroup& group = scene.groups[g];
    if (!held.contains(g)) continue;
    group.firstIndex = static_cast<uint32_t>(scene.indices.size());
    for (uint32_t p : grouper.piecesOf(g)) append(scene, p);
    if (scene.indices.size() - group.firstIndex != group.indexCount) {
      throw Error(ErrorCode::Internal, "a piece made other triangles than it announced");
    }
  }
  if (held.count != scene.groups.size()) scene.heldGroups = held;
}

std::vector<PiecePlacement> placePieceGroups(Scene& scene, const std::vector<Piece>& pieces, uint32_t groupSize,
                                             const std::function<GroupRange(const Scene&)>& hold) {
  uint64_t vertices = 0, indices = 0;
  const auto [grouper, held] = groupAndHold(scene, pieces, groupSize, hold, vertices, indices);
  scene.vertices.assign(vertices, Vertex{});
  scene.indices.assign(indices, 0u);
  std::vector<PiecePlacement> placements(pieces.size());
  uint32_t vertex = 0, index = 0;
  for (uint32_t g = held.first; g < held.end(); ++g) {
    scene.groups[g].firstIndex = index;
    for (uint32_t p : grouper.piecesOf(g)) {
      placements[p] = {vertex, index};
      vertex += pieces[p].vertices;
      index += 3 * pieces[p].triangles;
    }
  }
  if (held.count != scene.groups.size()) scene.heldGroups = held;
  return placements;
}

}  // namespace sb::detail
