// Draw groups by recursive median splits of triangle centroids (the dissertation's
// "sorted" grouping, §4.2.3): nearby triangles share a group, so group boxes stay small.
#include <algorithm>
#include <numeric>

#include "sortboth/error.hpp"
#include "sortboth/scene.hpp"

namespace sb {
namespace {

struct Splitter {
  const std::vector<glm::vec3>& centroids;
  uint32_t groupSize;
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // [begin, end) into the order

  void split(std::vector<uint32_t>& order, uint32_t begin, uint32_t end) {
    if (end - begin <= groupSize) {
      if (end > begin) {
        // Back to input order inside a group: triangles that share vertices stay
        // adjacent, which keeps the rasterizer's post-transform vertex cache effective
        // (spatially shuffled triangles made lavapipe shade every vertex ~6 times).
        std::sort(order.begin() + begin, order.begin() + end);
        ranges.emplace_back(begin, end);
      }
      return;
    }
    Aabb box;
    for (uint32_t i = begin; i < end; ++i) box.extend(centroids[order[i]]);
    const glm::vec3 e = box.extent();
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const uint32_t mid = begin + (end - begin) / 2;
    // Ties broken by triangle id so the result never depends on the sort's internals.
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](uint32_t a, uint32_t b) {
      const float ca = centroids[a][axis], cb = centroids[b][axis];
      return ca < cb || (ca == cb && a < b);
    });
    split(order, begin, mid);
    split(order, mid, end);
  }
};

}  // namespace

void buildSpatialGroups(Scene& scene, uint32_t groupSize) {
  if (groupSize == 0) throw Error(ErrorCode::InvalidArgument, "group size must be at least 1");
  if (scene.indices.size() % 3 != 0) throw Error(ErrorCode::Load, "scene '" + scene.name + "': index count is not a multiple of 3");
  const auto triangles = static_cast<uint32_t>(scene.indices.size() / 3);
  std::vector<glm::vec3> centroids(triangles);
  std::vector<uint8_t> translucent(triangles);
  for (uint32_t t = 0; t < triangles; ++t) {
    glm::vec3 sum{0.0f};
    bool seeThrough = false;
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = scene.vertices.at(scene.indices[3 * t + k]);
      sum += v.position;
      seeThrough = seeThrough || (v.color >> 24) < 255u;
    }
    centroids[t] = sum / 3.0f;
    translucent[t] = seeThrough ? 1 : 0;
  }
  std::vector<uint32_t> order(triangles);
  std::iota(order.begin(), order.end(), 0u);
  const auto firstTranslucent = static_cast<uint32_t>(
      std::stable_partition(order.begin(), order.end(), [&](uint32_t t) { return translucent[t] == 0; }) - order.begin());

  Splitter splitter{centroids, groupSize, {}};
  splitter.split(order, 0, firstTranslucent);
  splitter.split(order, firstTranslucent, triangles);

  std::vector<uint32_t> indices;
  indices.reserve(scene.indices.size());
  scene.groups.clear();
  scene.bounds = Aabb{};
  for (auto [begin, end] : splitter.ranges) {
    DrawGroup group;
    group.firstIndex = static_cast<uint32_t>(indices.size());
    group.indexCount = (end - begin) * 3;
    group.translucent = translucent[order[begin]] != 0;
    for (uint32_t i = begin; i < end; ++i) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t vi = scene.indices[3 * order[i] + k];
        indices.push_back(vi);
        group.bounds.extend(scene.vertices[vi].position);
      }
    }
    scene.bounds.extend(group.bounds);
    scene.groups.push_back(group);
  }
  scene.indices = std::move(indices);
}

}  // namespace sb
