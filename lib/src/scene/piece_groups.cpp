// Groups of whole pieces by recursive median splits of piece centres: the triangle
// grouping of spatial_groups.cpp with a piece (an atom) as the unit, so that it runs on
// a few bytes per atom instead of on the tessellated mesh.
#include "scene/piece_groups.hpp"

#include <algorithm>
#include <numeric>
#include <span>

#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

class PieceGrouper {
 public:
  PieceGrouper(const std::vector<Piece>& pieces, uint32_t groupSize) : pieces_(pieces), groupSize_(groupSize) {
    order_.resize(pieces.size());
    std::iota(order_.begin(), order_.end(), 0u);
  }

  void build() {
    const auto count = static_cast<uint32_t>(order_.size());
    if (count == 0) return;
    if (groupSize_ == kOneGroupInFileOrder) {
      leaf(0, count, /*cells=*/false);
      tree_.push_back({.groupCount = 1, .triangles = triangles(0, count)});
      return;
    }
    const auto firstTranslucent = static_cast<uint32_t>(
        std::stable_partition(order_.begin(), order_.end(), [&](uint32_t p) { return !pieces_[p].translucent; }) -
        order_.begin());
    tree_.emplace_back();  // the root is node 0
    if (firstTranslucent == 0 || firstTranslucent == count) {
      split(0, count, 0);
      return;
    }
    GroupNode root;  // opaque and translucent pieces never share a group
    root.children[0] = split(0, firstTranslucent);
    root.children[1] = split(firstTranslucent, count);
    root.groupCount = static_cast<uint32_t>(ranges_.size());
    root.triangles = triangles(0, count);
    tree_[0] = root;
  }

  // Fills the scene's metadata: groups (firstIndex 0 until tessellated), cells, tree, bounds.
  void emit(Scene& scene) {
    scene.groups.clear();
    scene.bounds = Aabb{};
    std::vector<glm::vec3> corners;
    for (size_t r = 0; r < ranges_.size(); ++r) {
      const auto [begin, end] = ranges_[r];
      if (3 * triangles(begin, end) > UINT32_MAX)
        throw Error(ErrorCode::InvalidArgument, scene.name + ": a draw group of over 1.4G triangles");
      DrawGroup group{.indexCount = uint32_t(3 * triangles(begin, end)),
                      .translucent = pieces_[order_[begin]].translucent,
                      .firstCell = cellRanges_[r].first,
                      .cellCount = cellRanges_[r].second};
      corners.clear();
      for (uint32_t i = begin; i < end; ++i) {
        const Aabb& b = pieces_[order_[i]].bounds;
        group.bounds.extend(b);
        for (int c = 0; c < 8; ++c) corners.push_back(b.corner(c));
      }
      group.box = fitOrientedBox(corners);
      scene.bounds.extend(group.bounds);
      scene.groups.push_back(group);
    }
    fitGroupTreeBoxes(tree_, scene.groups);
    scene.groupTree = std::move(tree_);
    scene.costCells = std::move(cells_);
  }

  // Piece ids of group g, in draw order.
  std::span<const uint32_t> piecesOf(uint32_t g) const {
    const auto [begin, end] = ranges_[g];
    return {order_.data() + begin, end - begin};
  }

 private:
  uint64_t triangles(uint32_t begin, uint32_t end) const {
    uint64_t sum = 0;
    for (uint32_t i = begin; i < end; ++i) sum += pieces_[order_[i]].triangles;
    return sum;
  }

  // The subtree over order_[begin, end); slot >= 0 reuses an existing node (the root).
  int32_t split(uint32_t begin, uint32_t end, int32_t slot = -1) {
    const auto index = slot >= 0 ? slot : static_cast<int32_t>(tree_.size());
    if (slot < 0) tree_.emplace_back();
    GroupNode node{.firstGroup = static_cast<uint32_t>(ranges_.size()), .triangles = triangles(begin, end)};
    if (node.triangles <= groupSize_ || end - begin == 1) {
      leaf(begin, end, /*cells=*/true);
      node.groupCount = 1;
    } else {
      const uint32_t mid = medianSplit(begin, end);
      node.children[0] = split(begin, mid);
      node.children[1] = split(mid, end);
      node.groupCount = static_cast<uint32_t>(ranges_.size()) - node.firstGroup;
    }
    tree_[size_t(index)] = node;
    return index;
  }

  void leaf(uint32_t begin, uint32_t end, bool cells) {
    const auto firstCell = static_cast<uint32_t>(cells_.size());
    if (cells) cutCells(begin, end);
    cellRanges_.emplace_back(firstCell, static_cast<uint32_t>(cells_.size()) - firstCell);
    std::sort(order_.begin() + begin, order_.begin() + end);  // input order: neighbours share the vertex cache
    ranges_.emplace_back(begin, end);
  }

  // The smaller half of order_[begin, end) along the centres' longest axis first.
  uint32_t medianSplit(uint32_t begin, uint32_t end) {
    Aabb box;
    for (uint32_t i = begin; i < end; ++i) box.extend(pieces_[order_[i]].bounds.center());
    const glm::vec3 e = box.extent();
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](uint32_t a, uint32_t b) {
      const float ca = pieces_[a].bounds.center()[axis], cb = pieces_[b].bounds.center()[axis];
      return ca < cb || (ca == cb && a < b);  // ties by id: independent of the sort's internals
    });
    return mid;
  }

  void cutCells(uint32_t begin, uint32_t end) {
    if (end - begin > 1 && triangles(begin, end) > kCostCellTriangles) {
      const uint32_t mid = medianSplit(begin, end);
      cutCells(begin, mid);
      cutCells(mid, end);
      return;
    }
    CostCell cell{.triangles = uint32_t(triangles(begin, end))};
    for (uint32_t i = begin; i < end; ++i) cell.bounds.extend(pieces_[order_[i]].bounds);
    cells_.push_back(cell);
  }

  const std::vector<Piece>& pieces_;
  uint32_t groupSize_;
  std::vector<uint32_t> order_;
  std::vector<std::pair<uint32_t, uint32_t>> ranges_;      // leaf groups: [begin, end) into order_
  std::vector<std::pair<uint32_t, uint32_t>> cellRanges_;  // per leaf group: first cell, cell count
  std::vector<CostCell> cells_;
  std::vector<GroupNode> tree_;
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
