#pragma once
// The retained-mode scene a rank holds: one triangle mesh flattened to world space
// (node transforms applied, instances expanded), its triangles ordered so that each
// draw group is one contiguous index range, and a tree of coarser groups above them.
// With distributed data a rank holds the triangles of some groups only and the
// metadata (boxes, counts, tree) of all (docs/data-distribution.md).
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sortboth/geometry.hpp"

namespace sb {

/// One vertex as the renderer consumes it (28 bytes).
struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  uint32_t color;  ///< straight (not premultiplied) RGBA8, R in the low byte; material colour baked in
};

/// Packs a straight RGBA colour in [0, 1] into Vertex::color.
uint32_t packColor(const glm::vec4& rgba);

/// How a material's alpha is used (glTF alphaMode).
enum class AlphaMode { Opaque, Mask, Blend };

/// A material as loaded; its colour is already multiplied into the vertices.
struct Material {
  std::string name;
  glm::vec4 baseColor{1.0f};
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;
  bool doubleSided = false;
};

/// A viewpoint that came with the model (glTF cameras).
struct SceneCamera {
  std::string name;
  glm::mat4 view{1.0f};  ///< world -> eye
  float yfovRadians = 0.8f;
  float aspectRatio = 0.0f;  ///< 0 = use the frame's
  float znear = 0.01f;
  float zfar = 0.0f;  ///< 0 = infinite in glTF; callers fit far to the scene
};

/// A run of triangles drawn with one draw call: the unit partitioners hand out.
struct DrawGroup {
  uint32_t firstIndex = 0;   ///< into Scene::indices
  uint32_t indexCount = 0;   ///< 3 per triangle
  Aabb bounds;               ///< world AABB of the group's vertices
  OrientedBox box;           ///< oriented box (principal axes) containing every vertex
  bool translucent = false;  ///< some vertex has alpha < 1: drawn after opaque, back to front
  uint32_t firstCell = 0;    ///< into Scene::costCells
  uint32_t cellCount = 0;    ///< 0: the group has no cells (a hand-built scene)
  uint32_t triangleCount() const { return indexCount / 3; }
};

/// A compact piece of one draw group, for cost estimation only (it is never drawn on
/// its own): the renderer culls runs of triangles inside a group to the tile and slab, so
/// what a node draws follows the cells that reach its region, not whole group boxes.
struct CostCell {
  Aabb bounds;  ///< world AABB of the cell's triangles
  uint32_t triangles = 0;
};

/// A node of the group tree: the leaf groups [firstGroup, firstGroup + groupCount) and
/// their box. A partitioner can hand out a coarse node and refine it into its children
/// where a cut crosses it (dissertation §4.2.3).
struct GroupNode {
  uint32_t firstGroup = 0;
  uint32_t groupCount = 0;
  int32_t children[2] = {-1, -1};  ///< indices into Scene::groupTree; -1 for a leaf
  uint64_t triangles = 0;          ///< weight
  Aabb bounds;
  OrientedBox box;
  bool isLeaf() const { return children[0] < 0; }
};

/// A run of draw groups [first, first + count).
struct GroupRange {
  uint32_t first = 0;
  uint32_t count = 0;
  uint64_t end() const { return uint64_t{first} + count; }
  bool contains(uint32_t group) const { return group >= first && group - first < count; }
  bool operator==(const GroupRange&) const = default;
};

/// A mesh with its draw groups.
struct Scene {
  std::string name;
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  std::vector<DrawGroup> groups;     ///< leaves, in draw (index) order
  std::vector<GroupNode> groupTree;  ///< node 0 is the root; leaves map 1:1 to groups
  std::vector<CostCell> costCells;   ///< every group's cells, in group order (DrawGroup::firstCell)
  std::vector<Material> materials;
  std::vector<SceneCamera> cameras;
  std::vector<std::string> warnings;  ///< what loading could not honour (one line each, e.g. a shading-only extension)
  Aabb bounds;
  bool doubleSided = false;  ///< draw back faces too (open meshes, glTF doubleSided)
  uint64_t atomCount = 0;    ///< molecules: atoms drawn
  /// The groups whose triangles `indices` holds (in order, from index 0); the others are
  /// metadata only, with firstIndex 0. Unset: every group (a replicated scene).
  std::optional<GroupRange> heldGroups;

  /// Triangles held (all of them unless heldGroups says otherwise).
  uint64_t triangleCount() const { return indices.size() / 3; }
  /// Triangles of the whole model, held or not.
  uint64_t modelTriangleCount() const;
  bool holdsGroup(uint32_t group) const { return !heldGroups || heldGroups->contains(group); }
  /// Bytes the scene occupies in memory (vertices, indices, groups, tree).
  uint64_t memoryBytes() const;
  /// Checks indices, finite positions and that the groups tile the index array;
  /// throws sb::LoadError naming the scene and the problem.
  void validate() const;
};

/// Reorders the triangles of scene into groups of about groupSize triangles by recursive
/// median splits of triangle centroids along the longest axis (opaque and translucent
/// triangles never share a group), each group's triangles ordered for the vertex cache, then fills
/// groups (with AABB and oriented box), the group tree, the scene bounds and, by the same
/// splits continued inside each group, its cost cells of at most kCostCellTriangles.
void buildSpatialGroups(Scene& scene, uint32_t groupSize);

/// Triangles per cost cell: a few atoms of a molecule. Smaller cells predict a node's
/// drawn triangles more closely and cost the client more projections
/// (docs/partitioning.md, "Cost cells").
constexpr uint32_t kCostCellTriangles = 256;

/// The default group size, chosen by measurement (docs/partitioning.md, "Draw groups").
constexpr uint32_t kDefaultGroupSize = 4096;

/// A group size that makes one group of every triangle in the input's order, without
/// cells or vertex-cache order: the "file order, one draw" baseline of benchmarks.
constexpr uint32_t kOneGroupInFileOrder = 0xffffffffu;

/// Bytes of the metadata every rank holds: groups, group tree and cost cells.
uint64_t metadataMemoryBytes(const Scene& scene);

/// A hash of what every rank of a distributed renderer must agree on: the groups (counts,
/// boxes, cells; not where their triangles sit), the cost cells, the tree and the bounds.
/// Equal scenes loaded with different data placements hash alike.
uint64_t metadataFingerprint(const Scene& scene);

/// Drops the triangles and vertices of every group outside `keep`, for a host app that
/// built a whole scene itself and runs it distributed (the loaders build only the held
/// groups); sets heldGroups.
void keepOnlyGroups(Scene& scene, GroupRange keep);

/// Per-vertex normals from the triangles around each vertex (area weighted).
void computeVertexNormals(std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices, uint32_t firstVertex,
                          uint32_t firstIndex);

/// The oriented box of points: principal axes of their covariance, extents fitted.
OrientedBox fitOrientedBox(const std::vector<glm::vec3>& points);

}  // namespace sb
