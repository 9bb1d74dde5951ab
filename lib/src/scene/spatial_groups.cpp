// Draw groups of a tessellated mesh: the median-split grouping (median_split_tree.hpp)
// with triangles as the items, small connected components kept whole.
#include <algorithm>
#include <numeric>

#include "scene/median_split_tree.hpp"
#include "scene/piece_groups.hpp"
#include "sortboth/error.hpp"
#include "sortboth/scene.hpp"

namespace sb {
namespace {

// Triangles as the grouping's items: centroids (a small connected component's centroid
// for each of its triangles), one triangle each, cells bounded by their vertices.
class TriangleItems {
 public:
  explicit TriangleItems(const Scene& scene) : scene_(scene) {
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
    findSmallComponents();
  }

  size_t size() const { return centroids_.size(); }
  const glm::vec3& centre(uint32_t t) const { return centroids_[t]; }
  uint64_t triangles(uint32_t) const { return 1; }
  bool translucent(uint32_t t) const { return translucent_[t] != 0; }
  void extendCell(uint32_t t, Aabb& bounds) const {
    for (int k = 0; k < 3; ++k) bounds.extend(scene_.vertices[scene_.indices[3 * t + k]].position);
  }

  // Moves mid to an edge of the small component it falls in, when one side keeps something.
  uint32_t splitAt(std::vector<uint32_t>& order, uint32_t begin, uint32_t mid, uint32_t end) const {
    const uint32_t p = component_[order[mid]];
    if (p == kNoComponent) return mid;
    const auto first = order.begin();
    const auto left = std::stable_partition(first + begin, first + mid, [&](uint32_t t) { return component_[t] != p; });
    if (left != first + begin) return static_cast<uint32_t>(left - first);  // the component starts the right half
    const auto right = std::stable_partition(first + mid, first + end, [&](uint32_t t) { return component_[t] == p; });
    if (right != first + end) return static_cast<uint32_t>(right - first);  // the component ends the left half
    return mid;                                                             // the component is all there is: split it
  }

 private:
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

  const Scene& scene_;
  std::vector<uint32_t> component_;  // per triangle: its small connected component, or kNoComponent
  std::vector<glm::vec3> centroids_;
  std::vector<uint8_t> translucent_;
};

// Writes the reordered indices, the groups and every node's boxes into the scene.
void emit(Scene& scene, detail::MedianSplitTree<TriangleItems>& tree) {
  const TriangleItems& items = tree.items();
  std::vector<uint32_t> indices;
  indices.reserve(scene.indices.size());
  scene.groups.clear();
  scene.bounds = Aabb{};
  std::vector<glm::vec3> points;
  for (size_t r = 0; r < tree.ranges.size(); ++r) {
    const auto [begin, end] = tree.ranges[r];
    DrawGroup group;
    group.firstCell = tree.cellRanges[r].first;
    group.cellCount = tree.cellRanges[r].second;
    group.firstIndex = static_cast<uint32_t>(indices.size());
    group.indexCount = (end - begin) * 3;
    group.translucent = items.translucent(tree.order[begin]);
    points.clear();
    for (uint32_t i = begin; i < end; ++i) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t vi = scene.indices[3 * tree.order[i] + k];
        indices.push_back(vi);
        group.bounds.extend(scene.vertices[vi].position);
        points.push_back(scene.vertices[vi].position);
      }
    }
    group.box = fitOrientedBox(points);
    scene.bounds.extend(group.bounds);
    scene.groups.push_back(group);
  }
  scene.indices = std::move(indices);
  detail::fitGroupTreeBoxes(tree.tree, scene.groups);
  scene.groupTree = std::move(tree.tree);
  scene.costCells = std::move(tree.cells);
}

}  // namespace

void buildSpatialGroups(Scene& scene, uint32_t groupSize) {
  if (groupSize == 0) throw Error(ErrorCode::InvalidArgument, "group size must be at least 1");
  if (scene.indices.size() % 3 != 0) throw LoadError(scene.name, "index count is not a multiple of 3");
  for (uint32_t i : scene.indices) {
    if (i >= scene.vertices.size()) throw LoadError(scene.name, "an index refers past the last vertex");
  }
  detail::MedianSplitTree<TriangleItems> tree(TriangleItems(scene), groupSize);
  tree.build();
  emit(scene, tree);
}

}  // namespace sb
