#pragma once
// One triangle primitive of a glTF mesh, read in place from the file's buffers, and that
// primitive placed in the world (a node, a GPU instance, a skin in its rest pose): its
// world-space vertices and drawn triangles, a range of triangles at a time, so that a
// loader never holds more of the mesh than it keeps.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/gltf_buffers.hpp"
#include "io/gltf_draco.hpp"
#include "sortboth/scene.hpp"

namespace sb::detail {

/// A primitive's attributes and corners, checked: counts agree, every index is in range.
struct PrimitiveSource {
  AccessorReader positions, normals, colors, joints, weights, corners;
  bool hasNormals = false, hasColors = false, hasJoints = false, hasWeights = false;
  bool implicitCorners = false;  ///< no indices: corner i is vertex i
  int mode = TINYGLTF_MODE_TRIANGLES;

  size_t vertexCount() const { return positions.count(); }
  size_t triangleCount() const;
  /// Triangle t's vertices as the mode lists them (strips keep their winding).
  std::array<uint32_t, 3> triangle(size_t t) const;
};

/// Reads primitive p (what names it in messages) from its accessors or, when draco is
/// set, from its decoded Draco stream. Throws sb::LoadError naming file.
PrimitiveSource readPrimitive(const GltfBuffers& buffers, const tinygltf::Primitive& p, const DracoPrimitive* draco,
                              const std::string& file, const std::string& what);

/// A primitive under one world transform with its material. Construction checks every
/// vertex (finite position, skin joints) and decides whether the file's normals are usable.
class PlacedPrimitive {
 public:
  /// joints: the skin's joint matrices, or empty; the source must outlive this.
  PlacedPrimitive(const PrimitiveSource& source, const Material& material, const glm::dmat4& world,
                  std::vector<glm::dmat4> joints, std::string file, std::string what);

  size_t triangleCount() const { return source_.triangleCount(); }
  size_t vertexCount() const { return source_.vertexCount(); }
  /// Triangle t as drawn (a mirroring transform flips the winding), or nothing when it
  /// draws nothing (a corner listed twice, every corner masked out).
  std::optional<std::array<uint32_t, 3>> drawnTriangle(size_t t) const;
  /// Without usable normals in the file, vertex normals come from the faces around each
  /// vertex, over every drawn triangle: call this once before vertex(..., true).
  void computeFaceNormals();
  bool needsFaceNormals() const { return !normalsUsable_ && faceNormals_.empty(); }
  /// Vertex v in world space; without normals the normal is left zero.
  Vertex vertex(uint32_t v, bool withNormal) const;
  /// Appends triangles [first, end) (the drawn ones) to out, each vertex once, in the
  /// order of first use. seen: per source vertex, scratch of at least vertexCount entries
  /// all equal to kUnseen; it is left so.
  static constexpr uint32_t kUnseen = 0xffffffffu;
  void appendTriangles(size_t first, size_t end, bool withNormals, Scene& out, std::vector<uint32_t>& seen) const;

 private:
  [[noreturn]] void fail(const std::string& problem) const;
  glm::dmat4 skinMatrix(uint32_t v) const;
  glm::vec3 position(uint32_t v) const;
  std::optional<glm::vec3> fileNormal(uint32_t v) const;
  uint32_t color(uint32_t v) const;

  const PrimitiveSource& source_;
  Material material_;
  glm::dmat4 world_;
  glm::dmat3 normalMatrix_;
  std::vector<glm::dmat4> joints_;
  std::string file_, what_;
  bool mirrored_ = false, normalsUsable_ = false;
  std::vector<glm::vec3> faceNormals_;  // per source vertex, when the file's are unusable
};

}  // namespace sb::detail
