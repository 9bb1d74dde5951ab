// glTF 2.0 through tinygltf, flattened to one world-space mesh. tinygltf accepts several
// broken files without complaint (indices out of range, wrong types, node cycles,
// infinities), so every accessor, index, value and node reference is checked here.
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "io/gltf_schema_check.hpp"
#include "io/stopwatch.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

constexpr int kMaxNodeDepth = 256;

// Textures are not drawn: accept the bytes without decoding them.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

size_t componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int componentsOf(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

class GltfFlattener {
 public:
  GltfFlattener(const std::filesystem::path& path, const tinygltf::Model& model, Scene& scene)
      : file_(path.string()), model_(model), scene_(scene), onStack_(model.nodes.size(), 0) {}

  void flatten() {
    // Required extensions were checked on the JSON already (checkGltfSchema).
    for (const tinygltf::Material& m : model_.materials) scene_.materials.push_back(material(m));
    for (int root : rootNodes()) visit(root, glm::dmat4(1.0), 0);
    if (scene_.indices.empty()) fail("the scene has no triangles to draw");
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { throw LoadError(file_, problem); }

  std::vector<int> rootNodes() const {
    if (!model_.scenes.empty()) {
      const int chosen = model_.defaultScene >= 0 && model_.defaultScene < static_cast<int>(model_.scenes.size()) ? model_.defaultScene : 0;
      return model_.scenes[static_cast<size_t>(chosen)].nodes;
    }
    // No scene list: every node that is nobody's child is a root.
    std::vector<char> isChild(model_.nodes.size(), 0);
    for (const tinygltf::Node& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && c < static_cast<int>(isChild.size())) isChild[static_cast<size_t>(c)] = 1;
    std::vector<int> roots;
    for (size_t i = 0; i < model_.nodes.size(); ++i)
      if (!isChild[i]) roots.push_back(static_cast<int>(i));
    if (roots.empty() && !model_.nodes.empty()) fail("no root node: every node is the child of another (a cycle)");
    return roots;
  }

  Material material(const tinygltf::Material& m) const {
    Material out;
    out.name = m.name;
    const auto& factor = m.pbrMetallicRoughness.baseColorFactor;
    if (factor.size() == 4) out.baseColor = glm::vec4(factor[0], factor[1], factor[2], factor[3]);
    if (m.alphaMode == "MASK")
      out.alphaMode = AlphaMode::Mask;
    else if (m.alphaMode == "BLEND")
      out.alphaMode = AlphaMode::Blend;
    out.alphaCutoff = static_cast<float>(m.alphaCutoff);
    out.doubleSided = m.doubleSided;
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(out.baseColor[c])) fail("material '" + m.name + "' has a non-finite base colour");
    return out;
  }

  glm::dmat4 localTransform(const tinygltf::Node& node, int index) const {
    auto finite = [&](const std::vector<double>& v) {
      for (double x : v)
        if (!std::isfinite(x)) fail("node " + std::to_string(index) + " has a non-finite transform");
    };
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16)
        fail("node " + std::to_string(index) + " has a matrix of " + std::to_string(node.matrix.size()) + " values");
      finite(node.matrix);
      return glm::make_mat4(node.matrix.data());  // glTF and glm are both column-major
    }
    finite(node.translation), finite(node.rotation), finite(node.scale);
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3) m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) m *= glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    if (node.scale.size() == 3) m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
  }

  void visit(int index, const glm::dmat4& parent, int depth) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      fail("a scene refers to node " + std::to_string(index) + ", which does not exist");
    if (onStack_[static_cast<size_t>(index)])
      fail("node " + std::to_string(index) + " is its own ancestor (a cycle in the node hierarchy)");
    if (depth > kMaxNodeDepth) fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth));
    onStack_[static_cast<size_t>(index)] = 1;
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
    const glm::dmat4 world = parent * localTransform(node, index);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model_.meshes.size())) fail("node " + std::to_string(index) + " refers to a missing mesh");
      for (const tinygltf::Primitive& p : model_.meshes[static_cast<size_t>(node.mesh)].primitives) primitive(p, world);
    }
    if (node.camera >= 0) camera(node, world);
    for (int child : node.children) visit(child, world, depth + 1);
    onStack_[static_cast<size_t>(index)] = 0;
  }

  void camera(const tinygltf::Node& node, const glm::dmat4& world) {
    if (node.camera >= static_cast<int>(model_.cameras.size())) fail("node '" + node.name + "' refers to a missing camera");
    const tinygltf::Camera& c = model_.cameras[static_cast<size_t>(node.camera)];
    if (c.type != "perspective") return;  // orthographic viewpoints are not offered
    SceneCamera out;
    out.name = c.name.empty() ? node.name : c.name;
    // Cameras look down their local -z; drop any scale from the node transform.
    glm::dmat4 rigid = world;
    for (int k = 0; k < 3; ++k) rigid[k] = glm::dvec4(glm::normalize(glm::dvec3(world[k])), 0.0);
    out.view = glm::mat4(glm::inverse(rigid));
    out.yfovRadians = static_cast<float>(c.perspective.yfov);
    out.aspectRatio = static_cast<float>(c.perspective.aspectRatio);
    out.znear = static_cast<float>(c.perspective.znear);
    out.zfar = static_cast<float>(c.perspective.zfar);
    scene_.cameras.push_back(out);
  }

  // Validates accessor a against its buffer view and buffer; returns the first element
  // and the stride. Sparse accessors and out-of-bounds views are errors.
  std::pair<const uint8_t*, size_t> view(int a, const std::string& what) const {
    if (a < 0 || a >= static_cast<int>(model_.accessors.size())) fail(what + " refers to a missing accessor");
    const tinygltf::Accessor& acc = model_.accessors[static_cast<size_t>(a)];
    if (acc.sparse.isSparse) fail(what + " uses a sparse accessor, which sortboth does not support");
    if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(model_.bufferViews.size())) fail(what + " has no valid buffer view");
    const tinygltf::BufferView& bv = model_.bufferViews[static_cast<size_t>(acc.bufferView)];
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model_.buffers.size())) fail(what + " refers to a missing buffer");
    const tinygltf::Buffer& buffer = model_.buffers[static_cast<size_t>(bv.buffer)];
    const size_t element = componentSize(acc.componentType) * static_cast<size_t>(componentsOf(acc.type));
    if (element == 0) fail(what + " has an unsupported component type or shape");
    const size_t stride = bv.byteStride ? bv.byteStride : element;
    if (stride < element) fail(what + ": byte stride " + std::to_string(stride) + " is smaller than an element");
    const uint64_t span = acc.count == 0 ? 0 : uint64_t{stride} * (acc.count - 1) + element;
    if (uint64_t{bv.byteOffset} + bv.byteLength > buffer.data.size() || uint64_t{acc.byteOffset} + span > bv.byteLength) {
      fail(what + " reads past the end of its buffer");
    }
    return {buffer.data.data() + bv.byteOffset + acc.byteOffset, stride};
  }

  const tinygltf::Accessor& accessor(int a) const { return model_.accessors[static_cast<size_t>(a)]; }

  std::vector<glm::vec3> readVec3(int a, const std::string& what) const {
    auto [data, stride] = view(a, what);
    const tinygltf::Accessor& acc = accessor(a);
    if (acc.type != TINYGLTF_TYPE_VEC3 || acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(what + " must be float VEC3");
    std::vector<glm::vec3> out(acc.count);
    for (size_t i = 0; i < acc.count; ++i) std::memcpy(&out[i], data + i * stride, sizeof(glm::vec3));
    return out;
  }

  std::vector<glm::vec4> readColors(int a) const {
    auto [data, stride] = view(a, "COLOR_0");
    const tinygltf::Accessor& acc = accessor(a);
    const int n = componentsOf(acc.type);
    if (n != 3 && n != 4) fail("COLOR_0 must be VEC3 or VEC4");
    std::vector<glm::vec4> out(acc.count, glm::vec4(1.0f));
    for (size_t i = 0; i < acc.count; ++i) {
      const uint8_t* p = data + i * stride;
      for (int c = 0; c < n; ++c) {
        switch (acc.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float v;
            std::memcpy(&v, p + 4 * c, 4);
            out[i][c] = v;
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            out[i][c] = static_cast<float>(p[c]) / 255.0f;
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p + 2 * c, 2);
            out[i][c] = static_cast<float>(v) / 65535.0f;
            break;
          }
          default:
            fail("COLOR_0 must be float, normalized unsigned byte or normalized unsigned short");
        }
      }
    }
    return out;
  }

  std::vector<uint32_t> readIndices(int a, size_t vertexCount) const {
    auto [data, stride] = view(a, "indices");
    const tinygltf::Accessor& acc = accessor(a);
    if (acc.type != TINYGLTF_TYPE_SCALAR) fail("indices must be SCALAR");
    std::vector<uint32_t> out(acc.count);
    for (size_t i = 0; i < acc.count; ++i) {
      const uint8_t* p = data + i * stride;
      switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          out[i] = p[0];
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t v;
          std::memcpy(&v, p, 2);
          out[i] = v;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
          std::memcpy(&out[i], p, 4);
          break;
        default:
          fail("indices must be unsigned byte, short or int");
      }
      if (out[i] >= vertexCount) {
        fail("index " + std::to_string(out[i]) + " at position " + std::to_string(i) + " is out of range (" + std::to_string(vertexCount) +
             " vertices)");
      }
    }
    return out;
  }

  // Triangle list from the primitive's mode; lines and points are not drawn.
  std::vector<uint32_t> triangulate(const std::vector<uint32_t>& idx, int mode) const {
    std::vector<uint32_t> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES || mode == -1) {
      if (idx.size() % 3 != 0) fail("a triangle list has " + std::to_string(idx.size()) + " indices, not a multiple of 3");
      tris = idx;
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t i = 2; i < idx.size(); ++i) {
        if (i % 2 == 0)
          tris.insert(tris.end(), {idx[i - 2], idx[i - 1], idx[i]});
        else
          tris.insert(tris.end(), {idx[i - 1], idx[i - 2], idx[i]});  // keep the winding
      }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t i = 2; i < idx.size(); ++i) tris.insert(tris.end(), {idx[0], idx[i - 1], idx[i]});
    }
    return tris;
  }

  void primitive(const tinygltf::Primitive& p, const glm::dmat4& world) {
    if (p.mode >= 0 && p.mode < TINYGLTF_MODE_TRIANGLES) return;  // points and lines
    if (p.mode > TINYGLTF_MODE_TRIANGLE_FAN) fail("primitive mode " + std::to_string(p.mode) + " is not valid glTF");
    if (p.extensions.count("KHR_draco_mesh_compression")) fail("a primitive is Draco-compressed, which sortboth does not support");
    const auto position = p.attributes.find("POSITION");
    if (position == p.attributes.end()) fail("a primitive has no POSITION attribute");
    const std::vector<glm::vec3> positions = readVec3(position->second, "POSITION");
    std::vector<glm::vec3> normals;
    if (auto n = p.attributes.find("NORMAL"); n != p.attributes.end()) {
      normals = readVec3(n->second, "NORMAL");
      if (normals.size() != positions.size())
        fail("NORMAL has " + std::to_string(normals.size()) + " elements, POSITION " + std::to_string(positions.size()));
    }
    std::vector<glm::vec4> colors;
    if (auto c = p.attributes.find("COLOR_0"); c != p.attributes.end()) {
      colors = readColors(c->second);
      if (colors.size() != positions.size())
        fail("COLOR_0 has " + std::to_string(colors.size()) + " elements, POSITION " + std::to_string(positions.size()));
    }
    std::vector<uint32_t> indices;
    if (p.indices >= 0) {
      indices = readIndices(p.indices, positions.size());
    } else {
      indices.resize(positions.size());
      for (uint32_t i = 0; i < indices.size(); ++i) indices[i] = i;
    }
    if (p.material >= static_cast<int>(scene_.materials.size())) fail("a primitive refers to a missing material");
    const Material material = p.material >= 0 ? scene_.materials[static_cast<size_t>(p.material)] : Material{};
    scene_.doubleSided = scene_.doubleSided || material.doubleSided;

    const glm::dmat3 linear(world);
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(linear) < 0.0;
    const auto base = static_cast<uint32_t>(scene_.vertices.size());
    if (uint64_t{base} + positions.size() > UINT32_MAX) fail("more than 4 billion vertices");
    bool normalsUsable = !normals.empty();
    for (size_t i = 0; i < positions.size(); ++i) {
      const glm::vec3 wp(world * glm::dvec4(positions[i], 1.0));
      if (!std::isfinite(wp.x) || !std::isfinite(wp.y) || !std::isfinite(wp.z)) {
        fail("vertex " + std::to_string(i) + " has a non-finite position");
      }
      glm::vec3 wn(0.0f, 0.0f, 1.0f);
      if (normalsUsable) {
        const glm::dvec3 n = normalMatrix * glm::dvec3(normals[i]);
        const double len = glm::length(n);
        if (std::isfinite(len) && len > 0.0)
          wn = glm::vec3(n / len);
        else
          normalsUsable = false;  // broken normals: recomputed from the faces below
      }
      glm::vec4 color = material.baseColor * (colors.empty() ? glm::vec4(1.0f) : colors[i]);
      if (material.alphaMode == AlphaMode::Opaque) color.a = 1.0f;
      if (material.alphaMode == AlphaMode::Mask) color.a = color.a >= material.alphaCutoff ? 1.0f : 0.0f;
      scene_.vertices.push_back({wp, wn, packColor(color)});
    }
    const auto firstIndex = static_cast<uint32_t>(scene_.indices.size());
    const std::vector<uint32_t> triangles = triangulate(indices, p.mode);
    for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
      uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
      if (mirrored) std::swap(b, c);  // a mirroring transform flips the winding
      if (material.alphaMode == AlphaMode::Mask) {
        auto masked = [&](uint32_t v) { return (scene_.vertices[base + v].color >> 24) == 0; };
        if (masked(a) && masked(b) && masked(c)) continue;  // cut out: per-vertex mask
      }
      scene_.indices.insert(scene_.indices.end(), {base + a, base + b, base + c});
    }
    if (!normalsUsable) computeVertexNormals(scene_.vertices, scene_.indices, base, firstIndex);
  }

  std::string file_;
  const tinygltf::Model& model_;
  Scene& scene_;
  std::vector<char> onStack_;
};

}  // namespace

Scene loadGltf(const std::filesystem::path& path, uint32_t groupSize, LoadTimings* timings) {
  detail::Stopwatch clock;
  if (!std::filesystem::is_regular_file(path)) throw LoadError(path.string(), "no such file");
  detail::checkGltfSchema(path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skipImage, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  bool ok = false;
  try {
    ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &error, &warning, path.string())
                       : loader.LoadASCIIFromFile(&model, &error, &warning, path.string());
  } catch (const std::exception& e) {
    throw LoadError(path.string(), std::string("not a readable glTF file: ") + e.what());
  }
  if (!ok) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    throw LoadError(path.string(), "not a readable glTF file: " + (error.empty() ? std::string("unknown error") : error));
  }
  const double parseMs = clock.lap();
  Scene scene;
  scene.name = path.filename().string();
  GltfFlattener(path, model, scene).flatten();
  const double tessellateMs = clock.lap();
  buildSpatialGroups(scene, groupSize);
  if (timings) *timings = {parseMs, tessellateMs, clock.lap()};
  return scene;
}

}  // namespace sb
