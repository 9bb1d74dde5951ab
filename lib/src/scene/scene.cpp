// Scene checks and colour packing.
#include "sortboth/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "sortboth/error.hpp"

namespace sb {

uint32_t packColor(const glm::vec4& rgba) {
  uint32_t packed = 0;
  for (int c = 0; c < 4; ++c) {
    const auto byte = static_cast<uint32_t>(std::lround(std::clamp(rgba[c], 0.0f, 1.0f) * 255.0f));
    packed |= byte << (8 * c);
  }
  return packed;
}

void Scene::validate() const {
  auto fail = [&](const std::string& what) { throw LoadError(name, what); };
  if (indices.size() % 3 != 0) fail("index count " + std::to_string(indices.size()) + " is not a multiple of 3");
  for (size_t i = 0; i < vertices.size(); ++i) {
    const glm::vec3& p = vertices[i].position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      fail("vertex " + std::to_string(i) + " has a non-finite position");
    }
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= vertices.size()) {
      fail("index " + std::to_string(i) + " refers to vertex " + std::to_string(indices[i]) + " of " +
           std::to_string(vertices.size()));
    }
  }
  if (heldGroups && heldGroups->end() > groups.size()) fail("the held groups run past the last draw group");
  uint64_t next = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].indexCount % 3 != 0)
      fail("draw group " + std::to_string(g) + " has an index count that is not a multiple of 3");
    if (!holdsGroup(uint32_t(g))) continue;  // metadata only
    if (groups[g].firstIndex != next) fail("draw group " + std::to_string(g) + " does not continue the index ranges");
    next += groups[g].indexCount;
  }
  if (next != indices.size())
    fail("draw groups cover " + std::to_string(next) + " of " + std::to_string(indices.size()) + " indices");
  for (size_t g = 0; g < groups.size(); ++g) {
    if (uint64_t{groups[g].firstCell} + groups[g].cellCount > costCells.size()) {
      fail("draw group " + std::to_string(g) + " refers past the last cost cell");
    }
  }
}

namespace {

// FNV-1a over the bytes of plain values.
class Fingerprint {
 public:
  template <typename T>
  void add(const T& value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (unsigned char b : bytes) hash_ = (hash_ ^ b) * 1099511628211ull;
  }
  void add(const Aabb& box) {
    add(box.min);
    add(box.max);
  }
  void add(const OrientedBox& box) {
    add(box.center);
    add(box.axis);
    add(box.halfExtent);
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

}  // namespace

uint64_t metadataMemoryBytes(const Scene& scene) {
  return scene.groups.size() * sizeof(DrawGroup) + scene.groupTree.size() * sizeof(GroupNode) +
         scene.costCells.size() * sizeof(CostCell);
}

uint64_t metadataFingerprint(const Scene& scene) {
  Fingerprint f;
  f.add(scene.groups.size());
  f.add(scene.costCells.size());
  f.add(scene.groupTree.size());
  f.add(scene.bounds);
  for (const DrawGroup& g : scene.groups) {
    f.add(g.indexCount);
    f.add(g.translucent);
    f.add(g.firstCell);
    f.add(g.cellCount);
    f.add(g.bounds);
    f.add(g.box);
  }
  for (const CostCell& c : scene.costCells) {
    f.add(c.bounds);
    f.add(c.triangles);
  }
  for (const GroupNode& n : scene.groupTree) {
    f.add(n.firstGroup);
    f.add(n.groupCount);
    f.add(n.children);
    f.add(n.triangles);
    f.add(n.bounds);
    f.add(n.box);
  }
  return f.value();
}

uint64_t Scene::modelTriangleCount() const {
  if (groups.empty()) return triangleCount();  // a hand-built mesh without groups
  uint64_t sum = 0;
  for (const DrawGroup& g : groups) sum += g.triangleCount();
  return sum;
}

void keepOnlyGroups(Scene& scene, GroupRange keep) {
  if (keep.end() > scene.groups.size())
    throw Error(ErrorCode::InvalidArgument, "keepOnlyGroups: the range runs past the last group");
  if (scene.heldGroups)
    throw Error(ErrorCode::InvalidArgument, "keepOnlyGroups: the scene already holds only some groups");
  // Vertices are renumbered in the order the kept triangles first use them.
  constexpr uint32_t kUnused = 0xffffffffu;
  std::vector<uint32_t> renumbered(scene.vertices.size(), kUnused);
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  for (uint32_t g = 0; g < scene.groups.size(); ++g) {
    DrawGroup& group = scene.groups[g];
    const uint32_t first = group.firstIndex;
    group.firstIndex = keep.contains(g) ? uint32_t(indices.size()) : 0;
    if (!keep.contains(g)) continue;
    for (uint32_t i = first; i < first + group.indexCount; ++i) {
      uint32_t& v = renumbered[scene.indices[i]];
      if (v == kUnused) {
        v = uint32_t(vertices.size());
        vertices.push_back(scene.vertices[scene.indices[i]]);
      }
      indices.push_back(v);
    }
  }
  scene.vertices = std::move(vertices);
  scene.indices = std::move(indices);
  scene.vertices.shrink_to_fit();  // the share, not the growth
  scene.indices.shrink_to_fit();
  scene.heldGroups = keep;
}

uint64_t Scene::memoryBytes() const {
  return vertices.capacity() * sizeof(Vertex) + indices.capacity() * sizeof(uint32_t) +
         groups.capacity() * sizeof(DrawGroup) + groupTree.capacity() * sizeof(GroupNode) +
         costCells.capacity() * sizeof(CostCell);
}

}  // namespace sb
