// Draw groups by recursive median splits of triangle centroids (the dissertation's
// "sorted" grouping, §4.2.3): nearby triangles share a group, so group boxes stay small,
// and the recursion itself is the group tree a partitioner refines.
#include <algorithm>
#include <numeric>

#include "scene/piece_groups.hpp"
#include "sortboth/error.hpp"
#include "sortboth/scene.hpp"

namespace sb {
namespace {

class GroupBuilder {
 public:
  GroupBuilder(Scene& scene, uint32_t groupSize) : scene_(scene), groupSize_(groupSize) {
    const auto triangles = static_cast<uint32_t>(scene.indices.size() / 3);
    centroids_.resize(triangles);
    translucent_.resize(triangles);
    for (uint32_t t = 0; t < triangles; ++t) {
      glm::vec3 sum{0.0f};
      bool seeThrough = false;
      for (int k = 0; k < 3; ++k) {
        const Vertex& v = scene.vertices[scene.indices[3 * t + k]];
        sum += v.position;
        seeThrough = seeThrough || (v.color >> 24) < 255u;
      }
      centroids_[t] = sum / 3.0f;
      translucent_[t] = seeThrough ? 1 : 0;
    }
    order_.resize(triangles);
    std::iota(order_.begin(), order_.end(), 0u);
    findSmallComponents();
  }

  void build() {
    const auto triangles = static_cast<uint32_t>(order_.size());
    if (groupSize_ == kOneGroupInFileOrder && triangles > 0) {  // the benchmark baseline: no splits, no cells
      GroupNode root{.groupCount = 1, .triangles = triangles};
      nodes_.push_back(root);
      ranges_.emplace_back(0, triangles);
      cellRanges_.emplace_back(0, 0);
      return emit();
    }
    const auto firstTranslucent = static_cast<uint32_t>(
        std::stable_partition(order_.begin(), order_.end(), [&](uint32_t t) { return translucent_[t] == 0; }) -
        order_.begin());
    if (triangles == 0) return emit();
    nodes_.emplace_back();  // the root is node 0
    if (firstTranslucent == 0 || firstTranslucent == triangles) {
      split(0, triangles, 0);
    } else {
      // Opaque and translucent triangles never share a group: the root joins two subtrees.
      GroupNode root;
      root.children[0] = split(0, firstTranslucent);
      root.children[1] = split(firstTranslucent, triangles);
      root.groupCount = static_cast<uint32_t>(ranges_.size());
      root.triangles = triangles;
      nodes_[0] = root;
    }
    emit();
  }

 private:
  // Builds the subtree over order_[begin, end) and returns its node index.
  // slot >= 0 reuses an existing node (the root) instead of appending one.
  int32_t split(uint32_t begin, uint32_t end, int32_t slot = -1) {
    const auto index = slot >= 0 ? slot : static_cast<int32_t>(nodes_.size());
    if (slot < 0) nodes_.emplace_back();
    GroupNode node;
    node.triangles = end - begin;
    node.firstGroup = static_cast<uint32_t>(ranges_.size());
    if (end - begin <= groupSize_) {
      const auto firstCell = static_cast<uint32_t>(cells_.size());
      cutCells(begin, end);
      cellRanges_.emplace_back(firstCell, static_cast<uint32_t>(cells_.size()) - firstCell);
      // Back to input order inside a group: triangles that share vertices stay adjacent,
      // which keeps the rasterizer's post-transform vertex cache effective (spatially
      // shuffled triangles make lavapipe shade every vertex several times).
      std::sort(order_.begin() + begin, order_.begin() + end);
      ranges_.emplace_back(begin, end);
      node.groupCount = 1;
    } else {
      const uint32_t mid = medianSplit(begin, end);
      node.children[0] = split(begin, mid);
      node.children[1] = split(mid, end);
      node.groupCount = static_cast<uint32_t>(ranges_.size()) - node.firstGroup;
    }
    nodes_[static_cast<size_t>(index)] = node;
    return index;
  }

  // Small connected components (a molecule's atoms: triangles joined by shared vertices) are
  // kept whole by the splits: each triangle takes its component's centroid, and a split moves
  // to the component's edge. A component cut in two shades its shared vertices twice, once per
  // group (RenderStats::vertexShaderInvocations shows it against the file's own order).
  static constexpr uint32_t kNoComponent = 0xffffffffu;
  static constexpr uint32_t kLargestWholeComponent = 1024;  // triangles; larger meshes are split anywhere

  void findSmallComponents() {
    std::vector<uint32_t> parent(scene_.vertices.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto root = [&](uint32_t v) {
      while (parent[v] != v) v = parent[v] = parent[parent[v]];
      return v;
    };
    const auto triangles = static_cast<uint32_t>(centroids_.size());
    for (uint32_t t = 0; t < triangles; ++t) {
      const uint32_t a = root(scene_.indices[3 * t]);
      for (int k = 1; k < 3; ++k) {
        const uint32_t b = root(scene_.indices[3 * t + k]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    component_.resize(triangles);
    std::vector<uint32_t> count(parent.size(), 0);
    std::vector<glm::vec3> sum(parent.size(), glm::vec3(0.0f));
    for (uint32_t t = 0; t < triangles; ++t) {
      component_[t] = root(scene_.indices[3 * t]);
      ++count[component_[t]];
      sum[component_[t]] += centroids_[t];
    }
    for (uint32_t t = 0; t < triangles; ++t) {
      const uint32_t p = component_[t];
      if (count[p] > kLargestWholeComponent) {
        component_[t] = kNoComponent;
      } else {
        centroids_[t] = sum[p] / float(count[p]);
      }
    }
  }

  // Moves mid to an edge of the small component it falls in, when one side keeps something.
  uint32_t componentEdge(uint32_t begin, uint32_t mid, uint32_t end) {
    const uint32_t p = component_[order_[mid]];
    if (p == kNoComponent) return mid;
    const auto first = order_.begin();
    const auto left = std::stable_partition(first + begin, first + mid, [&](uint32_t t) { return component_[t] != p; });
    if (left != first + begin) return static_cast<uint32_t>(left - first);  // the component starts the right half
    const auto right = std::stable_partition(first + mid, first + end, [&](uint32_t t) { return component_[t] == p; });
    if (right != first + end) return static_cast<uint32_t>(right - first);  // the component ends the left half
    return mid;                                                             // the component is all there is: split it
  }

  // Puts the smaller half of order_[begin, end) along the centroids' longest axis first
  // and returns where the second half starts.
  uint32_t medianSplit(uint32_t begin, uint32_t end) {
    Aabb box;
    for (uint32_t i = begin; i < end; ++i) box.extend(centroids_[order_[i]]);
    const glm::vec3 e = box.extent();
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const uint32_t mid = begin + (end - begin) / 2;
    // Ties broken by triangle id so the result never depends on the sort's internals.
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](uint32_t a, uint32_t b) {
      const float ca = centroids_[a][axis], cb = centroids_[b][axis];
      return ca < cb || (ca == cb && a < b);
    });
    return componentEdge(begin, mid, end);
  }

  // The same splits inside one group, down to cost cells of at most kCostCellTriangles.
  void cutCells(uint32_t begin, uint32_t end) {
    if (end - begin > kCostCellTriangles) {
      const uint32_t mid = medianSplit(begin, end);
      cutCells(begin, mid);
      cutCells(mid, end);
      return;
    }
    CostCell cell;
    cell.triangles = end - begin;
    for (uint32_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) cell.bounds.extend(scene_.vertices[scene_.indices[3 * order_[i] + k]].position);
    cells_.push_back(cell);
  }

  // Writes the reordered indices, the groups and every node's boxes into the scene.
  void emit() {
    std::vector<uint32_t> indices;
    indices.reserve(scene_.indices.size());
    scene_.groups.clear();
    scene_.bounds = Aabb{};
    std::vector<glm::vec3> points;
    for (size_t r = 0; r < ranges_.size(); ++r) {
      const auto [begin, end] = ranges_[r];
      DrawGroup group;
      group.firstCell = cellRanges_[r].first;
      group.cellCount = cellRanges_[r].second;
      group.firstIndex = static_cast<uint32_t>(indices.size());
      group.indexCount = (end - begin) * 3;
      group.translucent = translucent_[order_[begin]] != 0;
      points.clear();
      for (uint32_t i = begin; i < end; ++i) {
        for (int k = 0; k < 3; ++k) {
          const uint32_t vi = scene_.indices[3 * order_[i] + k];
          indices.push_back(vi);
          group.bounds.extend(scene_.vertices[vi].position);
          points.push_back(scene_.vertices[vi].position);
        }
      }
      group.box = fitOrientedBox(points);
      scene_.bounds.extend(group.bounds);
      scene_.groups.push_back(group);
    }
    scene_.indices = std::move(indices);
    detail::fitGroupTreeBoxes(nodes_, scene_.groups);
    scene_.groupTree = std::move(nodes_);
    scene_.costCells = std::move(cells_);
  }

  Scene& scene_;
  uint32_t groupSize_;
  std::vector<uint32_t> component_;  // per triangle: its small connected component, or kNoComponent
  std::vector<glm::vec3> centroids_;
  std::vector<uint8_t> translucent_;
  std::vector<uint32_t> order_;
  std::vector<std::pair<uint32_t, uint32_t>> ranges_;      // leaf groups: [begin, end) into order_
  std::vector<std::pair<uint32_t, uint32_t>> cellRanges_;  // per leaf group: first cell, cell count
  std::vector<CostCell> cells_;
  std::vector<GroupNode> nodes_;
};

}  // namespace

void buildSpatialGroups(Scene& scene, uint32_t groupSize) {
  if (groupSize == 0) throw Error(ErrorCode::InvalidArgument, "group size must be at least 1");
  if (scene.indices.size() % 3 != 0) throw LoadError(scene.name, "index count is not a multiple of 3");
  for (uint32_t i : scene.indices) {
    if (i >= scene.vertices.size()) throw LoadError(scene.name, "an index refers past the last vertex");
  }
  GroupBuilder builder(scene, groupSize);
  builder.build();
}

}  // namespace sb
