#pragma once
// The retained-mode scene every rank holds: one triangle mesh in world space, its
// triangles ordered so that each draw group is one contiguous index range.
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "sortboth/geometry.hpp"

namespace sb {

/// One vertex as the renderer consumes it (28 bytes).
struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  uint32_t color;  ///< straight (not premultiplied) RGBA8, R in the low byte
};

/// Packs a straight RGBA colour in [0, 1] into Vertex::color.
uint32_t packColor(const glm::vec4& rgba);

/// A run of triangles drawn with one draw call: the unit partitioners hand out.
struct DrawGroup {
  uint32_t firstIndex = 0;  ///< into Scene::indices
  uint32_t indexCount = 0;  ///< 3 per triangle
  Aabb bounds;              ///< contains every vertex of the group
  bool translucent = false; ///< some vertex has alpha < 1: drawn after opaque, back to front
  uint32_t triangleCount() const { return indexCount / 3; }
};

/// A mesh with its draw groups.
struct Scene {
  std::string name;
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  std::vector<DrawGroup> groups;
  Aabb bounds;
  bool doubleSided = false;  ///< draw back faces too (open meshes)

  uint64_t triangleCount() const { return indices.size() / 3; }
  /// Checks indices, finite positions and that the groups tile the index array;
  /// throws sb::Error(Load) naming the scene and the problem.
  void validate() const;
};

/// Reorders the triangles of scene into groups of about groupSize triangles by recursive
/// median splits of triangle centroids along the longest axis (opaque and translucent
/// triangles never share a group), then fills Scene::groups and Scene::bounds.
void buildSpatialGroups(Scene& scene, uint32_t groupSize);

}  // namespace sb
