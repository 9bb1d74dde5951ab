#pragma once
// The grouping both loaders share (the dissertation's "sorted" grouping, §4.2.3): items
// ordered by recursive median splits of their centres along the longest axis, leaves of
// at most groupSize triangles as draw groups, the same splits inside a group down to
// cost cells, opaque and translucent items never in one group, and the recursion as the
// group tree. An item is a triangle (spatial_groups.cpp) or a whole piece such as an
// atom (piece_groups.cpp); Items says what one is:
//   size(), centre(i), triangles(i), translucent(i), extendCell(i, Aabb&) and
//   splitAt(order, begin, mid, end), which may move a median split (to keep items whole).
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include "sortboth/scene.hpp"

namespace sb::detail {

template <typename Items>
class MedianSplitTree {
 public:
  MedianSplitTree(Items items, uint32_t groupSize) : items_(std::move(items)), groupSize_(groupSize) {
    order.resize(items_.size());
    std::iota(order.begin(), order.end(), 0u);
  }

  void build() {
    const auto count = static_cast<uint32_t>(order.size());
    if (count == 0) return;
    if (groupSize_ == kOneGroupInFileOrder) {  // the benchmark baseline: no splits, no cells
      leaf(0, count, /*cells=*/false);
      tree.push_back({.groupCount = 1, .triangles = triangles(0, count)});
      return;
    }
    const auto firstTranslucent = static_cast<uint32_t>(
        std::stable_partition(order.begin(), order.end(), [&](uint32_t i) { return !items_.translucent(i); }) -
        order.begin());
    tree.emplace_back();  // the root is node 0
    if (firstTranslucent == 0 || firstTranslucent == count) {
      split(0, count, 0);
      return;
    }
    GroupNode root;  // opaque and translucent items never share a group
    root.children[0] = split(0, firstTranslucent);
    root.children[1] = split(firstTranslucent, count);
    root.groupCount = static_cast<uint32_t>(ranges.size());
    root.triangles = triangles(0, count);
    tree[0] = root;
  }

  const Items& items() const { return items_; }

  /// Triangles of order[begin, end).
  uint64_t triangles(uint32_t begin, uint32_t end) const {
    uint64_t sum = 0;
    for (uint32_t i = begin; i < end; ++i) sum += items_.triangles(order[i]);
    return sum;
  }

  std::vector<uint32_t> order;                            ///< item ids, group by group
  std::vector<std::pair<uint32_t, uint32_t>> ranges;      ///< leaf groups: [begin, end) into order
  std::vector<std::pair<uint32_t, uint32_t>> cellRanges;  ///< per leaf group: first cell, cell count
  std::vector<CostCell> cells;
  std::vector<GroupNode> tree;

 private:
  // The subtree over order[begin, end); slot >= 0 reuses an existing node (the root).
  int32_t split(uint32_t begin, uint32_t end, int32_t slot = -1) {
    const auto index = slot >= 0 ? slot : static_cast<int32_t>(tree.size());
    if (slot < 0) tree.emplace_back();
    GroupNode node{.firstGroup = static_cast<uint32_t>(ranges.size()), .triangles = triangles(begin, end)};
    if (node.triangles <= groupSize_ || end - begin == 1) {
      leaf(begin, end, /*cells=*/true);
      node.groupCount = 1;
    } else {
      const uint32_t mid = medianSplit(begin, end);
      node.children[0] = split(begin, mid);
      node.children[1] = split(mid, end);
      node.groupCount = static_cast<uint32_t>(ranges.size()) - node.firstGroup;
    }
    tree[size_t(index)] = node;
    return index;
  }

  void leaf(uint32_t begin, uint32_t end, bool withCells) {
    const auto firstCell = static_cast<uint32_t>(cells.size());
    if (withCells) cutCells(begin, end);
    cellRanges.emplace_back(firstCell, static_cast<uint32_t>(cells.size()) - firstCell);
    // Back to input order inside a group: items that share vertices stay adjacent, which
    // keeps the rasterizer's post-transform vertex cache effective.
    std::sort(order.begin() + begin, order.begin() + end);
    ranges.emplace_back(begin, end);
  }

  // Puts the smaller half of order[begin, end) along the centres' longest axis first and
  // returns where the second half starts (after Items::splitAt).
  uint32_t medianSplit(uint32_t begin, uint32_t end) {
    Aabb box;
    for (uint32_t i = begin; i < end; ++i) box.extend(items_.centre(order[i]));
    const glm::vec3 e = box.extent();
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](uint32_t a, uint32_t b) {
      const float ca = items_.centre(a)[axis], cb = items_.centre(b)[axis];
      return ca < cb || (ca == cb && a < b);  // ties by id: independent of the sort's internals
    });
    return items_.splitAt(order, begin, mid, end);
  }

  // The same splits inside one group, down to cost cells of at most kCostCellTriangles.
  void cutCells(uint32_t begin, uint32_t end) {
    if (end - begin > 1 && triangles(begin, end) > kCostCellTriangles) {
      const uint32_t mid = medianSplit(begin, end);
      cutCells(begin, mid);
      cutCells(mid, end);
      return;
    }
    CostCell cell{.triangles = uint32_t(triangles(begin, end))};
    for (uint32_t i = begin; i < end; ++i) items_.extendCell(order[i], cell.bounds);
    cells.push_back(cell);
  }

  Items items_;
  uint32_t groupSize_;
};

}  // namespace sb::detail
