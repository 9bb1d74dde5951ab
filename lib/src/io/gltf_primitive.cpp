// A glTF primitive read in place and placed in the world: attribute types follow glTF 2.0
// plus KHR_mesh_quantization, skins are posed by linear blending in their rest pose.
#include "io/gltf_primitive.hpp"

#include <algorithm>
#include <cmath>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

bool isList(int mode) { return mode == TINYGLTF_MODE_TRIANGLES || mode == -1; }

}  // namespace

size_t PrimitiveSource::triangleCount() const {
  const size_t n = implicitCorners ? vertexCount() : corners.count();
  if (isList(mode)) return n / 3;
  return n >= 3 ? n - 2 : 0;  // strips and fans
}

std::array<uint32_t, 3> PrimitiveSource::triangle(size_t t) const {
  auto corner = [&](size_t i) { return implicitCorners ? uint32_t(i) : corners.integer(i); };
  if (isList(mode)) return {corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)};
  if (mode == TINYGLTF_MODE_TRIANGLE_FAN) return {corner(0), corner(t + 1), corner(t + 2)};
  if (t % 2 == 0) return {corner(t), corner(t + 1), corner(t + 2)};
  return {corner(t + 1), corner(t), corner(t + 2)};  // odd strip triangles: keep the winding
}

PrimitiveSource readPrimitive(const GltfBuffers& buffers, const tinygltf::Primitive& p, const DracoPrimitive* draco,
                              const std::string& file, const std::string& what) {
  auto fail = [&](const std::string& problem) { throw LoadError(file, problem); };
  if (p.mode > TINYGLTF_MODE_TRIANGLE_FAN || p.mode < -1)
    fail("primitive mode " + std::to_string(p.mode) + " is not valid glTF");
  PrimitiveSource s;
  s.mode = p.mode;
  if (draco) {
    auto reader = [&](const char* name, std::initializer_list<int> allowed) {
      const int n = draco->components.at(name);
      if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
        fail(what + ": Draco " + name + " has " + std::to_string(n) + " components");
      return AccessorReader::overFloats(draco->attributes.at(name), n);
    };
    const auto has = [&](const char* name) { return draco->attributes.count(name) > 0; };
    s.positions = reader("POSITION", {3});
    if ((s.hasNormals = has("NORMAL"))) s.normals = reader("NORMAL", {3});
    if ((s.hasColors = has("COLOR_0"))) s.colors = reader("COLOR_0", {3, 4});
    if ((s.hasWeights = has("WEIGHTS_0"))) s.weights = reader("WEIGHTS_0", {4});
    if ((s.hasJoints = has("JOINTS_0"))) s.joints = reader("JOINTS_0", {4});
    if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) fail(what + ": a Draco primitive must be a triangle list");
    s.corners = AccessorReader::overIntegers(draco->indices);
  } else {
    const auto attribute = [&](const char* name) {
      const auto a = p.attributes.find(name);
      return a == p.attributes.end() ? -1 : a->second;
    };
    const int position = attribute("POSITION");
    if (position < 0) fail(what + " has no POSITION attribute");
    s.positions = buffers.floatReader(position, "POSITION", {kFloat, kByte, kUByte, kShort, kUShort}, {3});
    // Integer colours and weights are normalized whatever the flag says (exporters forget it).
    if (const int a = attribute("NORMAL"); (s.hasNormals = a >= 0))
      s.normals = buffers.floatReader(a, "NORMAL", {kFloat, kByte, kShort}, {3});
    if (const int a = attribute("COLOR_0"); (s.hasColors = a >= 0))
      s.colors = buffers.floatReader(a, "COLOR_0", {kFloat, kUByte, kUShort}, {3, 4}, true);
    if (const int a = attribute("WEIGHTS_0"); (s.hasWeights = a >= 0))
      s.weights = buffers.floatReader(a, "WEIGHTS_0", {kFloat, kUByte, kUShort}, {4}, true);
    if (const int a = attribute("JOINTS_0"); (s.hasJoints = a >= 0)) {
      s.joints = buffers.integerReader(a, "JOINTS_0", {kUByte, kUShort});
      if (s.joints.components() != 4) fail("JOINTS_0 must be VEC4");
    }
    if (p.indices >= 0) {
      s.corners = buffers.integerReader(p.indices, "indices", {kUByte, kUShort, kUInt});
      if (s.corners.components() != 1) fail("indices must be SCALAR");
    } else {
      s.implicitCorners = true;
    }
  }
  const size_t count = s.vertexCount();
  auto sameCount = [&](bool has, const AccessorReader& r, const char* name) {
    if (has && r.count() != count)
      fail(std::string(name) + " has " + std::to_string(r.count()) + " elements, POSITION " + std::to_string(count));
  };
  sameCount(s.hasNormals, s.normals, "NORMAL");
  sameCount(s.hasColors, s.colors, "COLOR_0");
  sameCount(s.hasWeights, s.weights, "WEIGHTS_0");
  sameCount(s.hasJoints, s.joints, "JOINTS_0");
  if (!s.implicitCorners) {
    for (size_t i = 0; i < s.corners.count(); ++i)
      if (const uint32_t v = s.corners.integer(i); v >= count)
        fail("index " + std::to_string(v) + " at position " + std::to_string(i) + " is out of range (" +
             std::to_string(count) + " vertices)");
  }
  const size_t corners = s.implicitCorners ? count : s.corners.count();
  if (isList(s.mode) && corners % 3 != 0)
    fail("a triangle list has " + std::to_string(corners) + " indices, not a multiple of 3");
  return s;
}

PlacedPrimitive::PlacedPrimitive(const PrimitiveSource& source, const Material& material, const glm::dmat4& world,
                                 std::vector<glm::dmat4> joints, std::string file, std::string what)
    : source_(source),
      material_(material),
      world_(world),
      joints_(std::move(joints)),
      file_(std::move(file)),
      what_(std::move(what)) {
  const glm::dmat3 linear(world_);
  normalMatrix_ = glm::transpose(glm::inverse(linear));
  const size_t count = source_.vertexCount();
  if (!joints_.empty() && (!source_.hasJoints || !source_.hasWeights)) {
    fail(what_ + " is skinned but lacks JOINTS_0 or WEIGHTS_0 for every vertex");
  }
  // A skinned mesh's winding follows one vertex's blend.
  const glm::dmat3 blend = !joints_.empty() && count > 0 ? glm::dmat3(skinMatrix(0)) : glm::dmat3(1.0);
  mirrored_ = glm::determinant(linear * blend) < 0.0;
  normalsUsable_ = source_.hasNormals;
  for (uint32_t v = 0; v < count; ++v) {
    const glm::vec3 p = position(v);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail("vertex " + std::to_string(v) + " has a non-finite position");
    if (normalsUsable_ && !fileNormal(v)) normalsUsable_ = false;  // broken normals: recomputed from the faces
  }
}

void PlacedPrimitive::fail(const std::string& problem) const { throw LoadError(file_, problem); }

glm::dmat4 PlacedPrimitive::skinMatrix(uint32_t v) const {
  glm::dmat4 m(0.0);
  double sum = 0;
  for (int k = 0; k < 4; ++k) {
    const double w = source_.weights.component(v, k);
    if (w == 0.0) continue;
    const uint32_t joint = source_.joints.integer(v, k);
    if (joint >= joints_.size())
      fail(what_ + ": vertex " + std::to_string(v) + " names joint " + std::to_string(joint) + " of " +
           std::to_string(joints_.size()));
    m += w * joints_[joint];
    sum += w;
  }
  return sum > 0.0 ? m : glm::dmat4(1.0);  // no weights: the bind pose
}

glm::vec3 PlacedPrimitive::position(uint32_t v) const {
  glm::vec3 p(source_.positions.component(v, 0), source_.positions.component(v, 1), source_.positions.component(v, 2));
  if (!joints_.empty()) p = glm::vec3(skinMatrix(v) * glm::dvec4(p, 1.0));
  return glm::vec3(world_ * glm::dvec4(p, 1.0));
}

std::optional<glm::vec3> PlacedPrimitive::fileNormal(uint32_t v) const {
  glm::vec3 n(source_.normals.component(v, 0), source_.normals.component(v, 1), source_.normals.component(v, 2));
  if (!joints_.empty()) n = glm::vec3(glm::transpose(glm::inverse(glm::dmat3(skinMatrix(v)))) * glm::dvec3(n));
  const glm::dvec3 w = normalMatrix_ * glm::dvec3(n);
  const double length = glm::length(w);
  if (!std::isfinite(length) || !(length > 0.0)) return std::nullopt;
  return glm::vec3(w / length);
}

uint32_t PlacedPrimitive::color(uint32_t v) const {
  glm::vec4 c(1.0f);
  if (source_.hasColors)
    for (int k = 0; k < source_.colors.components(); ++k) c[k] = source_.colors.component(v, k);
  c *= material_.baseColor;
  if (material_.alphaMode == AlphaMode::Opaque) c.a = 1.0f;
  if (material_.alphaMode == AlphaMode::Mask) c.a = c.a >= material_.alphaCutoff ? 1.0f : 0.0f;
  return packColor(c);
}

std::optional<std::array<uint32_t, 3>> PlacedPrimitive::drawnTriangle(size_t t) const {
  std::array<uint32_t, 3> c = source_.triangle(t);
  if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) return std::nullopt;  // it draws nothing
  if (mirrored_) std::swap(c[1], c[2]);
  if (material_.alphaMode == AlphaMode::Mask) {
    auto masked = [&](uint32_t v) { return (color(v) >> 24) == 0; };
    if (masked(c[0]) && masked(c[1]) && masked(c[2])) return std::nullopt;  // cut out: per-vertex mask
  }
  return c;
}

void PlacedPrimitive::computeFaceNormals() {
  faceNormals_.assign(source_.vertexCount(), glm::vec3(0.0f));
  for (size_t t = 0; t < triangleCount(); ++t) {
    const auto c = drawnTriangle(t);
    if (!c) continue;
    const glm::vec3 a = position((*c)[0]), b = position((*c)[1]), d = position((*c)[2]);
    const glm::vec3 n = glm::cross(b - a, d - a);  // twice the area: larger faces weigh more
    for (uint32_t v : *c) faceNormals_[v] += n;
  }
}

Vertex PlacedPrimitive::vertex(uint32_t v, bool withNormal) const {
  Vertex out{position(v), glm::vec3(0.0f), color(v)};
  if (!withNormal) return out;
  if (normalsUsable_) {
    out.normal = *fileNormal(v);
  } else {
    const glm::vec3 n = faceNormals_.at(v);
    const float length = glm::length(n);
    out.normal = length > 0.0f && std::isfinite(length) ? n / length : glm::vec3(0, 0, 1);
  }
  return out;
}

void PlacedPrimitive::appendTriangles(size_t first, size_t end, bool withNormals, Scene& out,
                                      std::vector<uint32_t>& seen) const {
  const size_t firstVertex = out.vertices.size();
  std::vector<uint32_t> sources;  // of the vertices added, to leave seen as it was
  for (size_t t = first; t < end; ++t) {
    const auto c = drawnTriangle(t);
    if (!c) continue;
    for (uint32_t v : *c) {
      if (seen[v] == kUnseen) {
        seen[v] = uint32_t(out.vertices.size() - firstVertex);
        sources.push_back(v);
        out.vertices.push_back(vertex(v, withNormals));
      }
      out.indices.push_back(uint32_t(firstVertex) + seen[v]);
    }
  }
  for (uint32_t v : sources) seen[v] = kUnseen;
}

}  // namespace sb::detail
