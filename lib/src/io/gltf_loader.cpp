// glTF 2.0 through tinygltf, flattened to one world-space mesh: node transforms, meshes
// used by several nodes, GPU instancing and skins in their rest pose, with Draco,
// meshopt and quantized geometry decoded. tinygltf accepts several broken files without
// complaint (indices out of range, wrong types, node cycles, infinities), so every
// accessor, index, value and node reference is checked here.
#include <tiny_gltf.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <map>
#include <optional>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "io/gltf_buffers.hpp"
#include "io/gltf_draco.hpp"
#include "io/gltf_schema_check.hpp"
#include "io/stopwatch.hpp"
#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

using detail::decodeDracoPrimitive;
using detail::DracoPrimitive;
using detail::GltfBuffers;

constexpr int kMaxNodeDepth = 256;
// A flattened scene larger than this is refused before it is built (about 8 GB of
// vertices, 4 GB of indices): a small file can expand to it through instances.
constexpr uint64_t kMaxVertices = uint64_t{1} << 28, kMaxIndices = uint64_t{1} << 30;

// Textures are not drawn: accept the bytes without decoding them.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

class GltfFlattener {
 public:
  GltfFlattener(const std::filesystem::path& path, const tinygltf::Model& model, Scene& scene)
      : file_(path.string()), model_(model), scene_(scene), buffers_(path.string(), model), onStack_(model.nodes.size(), 0) {}

  void flatten() {
    // Required extensions were checked on the JSON already (prepareGltf).
    for (const tinygltf::Material& m : model_.materials) scene_.materials.push_back(material(m));
    parents_.assign(model_.nodes.size(), -1);
    for (size_t n = 0; n < model_.nodes.size(); ++n)
      for (int c : model_.nodes[n].children) {
        if (c < 0 || c >= int(parents_.size())) continue;  // reported when visited
        // The node hierarchy is a set of trees (glTF 2.0): a second parent would repeat a
        // subtree, and chains of them multiply the work beyond any file size.
        if (parents_[size_t(c)] >= 0)
          fail("node " + std::to_string(c) + " has two parents (nodes " + std::to_string(parents_[size_t(c)]) + " and " +
               std::to_string(n) + ")");
        parents_[size_t(c)] = int(n);
      }
    checkExpandedSceneFits();  // before anything is decoded
    decodeDraco();
    for (int root : rootNodes()) visit(root, glm::dmat4(1.0), 0);
    if (scene_.indices.empty()) fail("the scene has no triangles to draw");
  }

  // The flattened size from the accessors' declared counts alone (instances and meshes
  // used by several nodes expanded), refused before anything is decoded if it cannot fit.
  void checkExpandedSceneFits() const {
    double vertices = 0, indices = 0;
    // A count its buffer view cannot hold is malformed, not large: geometry() names it.
    auto count = [&](int index) {
      if (index < 0 || index >= int(model_.accessors.size())) return 0.0;
      const tinygltf::Accessor& a = model_.accessors[size_t(index)];
      if (a.bufferView < 0) return double(a.count);  // zeros (and sparse values): any count is cheap to declare
      if (a.bufferView >= int(model_.bufferViews.size())) return 0.0;
      const tinygltf::BufferView& view = model_.bufferViews[size_t(a.bufferView)];
      const double element = std::max(0, tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) *
                             std::max(0, tinygltf::GetNumComponentsInType(uint32_t(a.type)));
      const double stride = view.byteStride > 0 ? double(view.byteStride) : element;
      const bool fits = a.count == 0 || double(a.byteOffset) + double(a.count - 1) * stride + element <= double(view.byteLength);
      return fits ? double(a.count) : 0.0;
    };
    auto add = [&](auto& self, int index, int depth) -> void {
      if (index < 0 || index >= int(model_.nodes.size()) || depth > kMaxNodeDepth) return;  // visit() names these
      const tinygltf::Node& node = model_.nodes[size_t(index)];
      if (node.mesh >= 0 && node.mesh < int(model_.meshes.size())) {
        double copies = 1;
        const auto ext = node.extensions.find("EXT_mesh_gpu_instancing");
        if (ext != node.extensions.end() && ext->second.IsObject() && ext->second.Has("attributes")) {
          const tinygltf::Value& attributes = ext->second.Get("attributes");
          for (const char* name : {"TRANSLATION", "ROTATION", "SCALE"})
            if (attributes.IsObject() && attributes.Has(name) && attributes.Get(name).IsInt())
              copies = std::max(copies, count(attributes.Get(name).GetNumberAsInt()));
        }
        for (const tinygltf::Primitive& p : model_.meshes[size_t(node.mesh)].primitives) {
          const auto position = p.attributes.find("POSITION");
          const double corners = position == p.attributes.end() ? 0.0 : count(position->second);
          vertices += copies * corners;
          indices += copies * 3 * (p.indices >= 0 ? count(p.indices) : corners);  // strips and fans: up to 3 per corner
        }
      }
      for (int child : node.children) self(self, child, depth + 1);
    };
    for (int root : rootNodes()) add(add, root, 0);
    detail::checkSceneFits(uint64_t(std::min(vertices, 1e18)), uint64_t(std::min(indices, 1e18)), file_);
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
    // The specular-glossiness workflow keeps its base colour in diffuseFactor.
    if (const auto sg = m.extensions.find("KHR_materials_pbrSpecularGlossiness"); sg != m.extensions.end()) {
      out.baseColor = glm::vec4(1.0f);
      if (sg->second.Has("diffuseFactor")) {
        const tinygltf::Value& d = sg->second.Get("diffuseFactor");
        if (!d.IsArray() || d.ArrayLen() != 4) fail("material '" + m.name + "': diffuseFactor must be 4 numbers");
        for (int c = 0; c < 4; ++c) {
          if (!d.Get(c).IsNumber() && !d.Get(c).IsInt()) fail("material '" + m.name + "': diffuseFactor must be 4 numbers");
          out.baseColor[c] = static_cast<float>(d.Get(c).GetNumberAsDouble());
        }
      }
    }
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
      const std::vector<glm::dmat4> joints = node.skin >= 0 ? jointMatrices(node.skin, index) : std::vector<glm::dmat4>{};
      // A skinned mesh ignores its own node's transform (glTF 2.0, 3.7.3.3): joints place it.
      std::vector<glm::dmat4> placements = instances(node, index, node.skin >= 0 ? glm::dmat4(1.0) : world);
      const auto& primitives = model_.meshes[static_cast<size_t>(node.mesh)].primitives;
      for (size_t p = 0; p < primitives.size(); ++p) {
        const std::string what = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
        const tinygltf::Primitive& prim = primitives[p];
        if (prim.mode >= 0 && prim.mode < TINYGLTF_MODE_TRIANGLES) continue;  // points and lines
        Geometry g = geometry(prim, node.mesh, p, what);
        if (!joints.empty()) skin(g, joints, what);
        for (const glm::dmat4& placement : placements) emit(g, prim, placement);
      }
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

  // One primitive's vertices in model space (or, skinned, in world space).
  struct Geometry {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> colors, weights;
    std::vector<glm::uvec4> joints;
    std::vector<uint32_t> indices;     // as the primitive's mode lists them
    std::optional<glm::dmat3> linear;  // skinned: one vertex's blend, for the winding
  };

  static constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kByte = TINYGLTF_COMPONENT_TYPE_BYTE,
                       kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, kShort = TINYGLTF_COMPONENT_TYPE_SHORT,
                       kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;

  template <int N>
  static std::vector<glm::vec<N, float>> group(const std::vector<float>& flat, int components, float fill) {
    std::vector<glm::vec<N, float>> out(flat.size() / size_t(components), glm::vec<N, float>(fill));
    for (size_t i = 0; i < out.size(); ++i)
      for (int c = 0; c < std::min(N, components); ++c) out[i][c] = flat[i * size_t(components) + size_t(c)];
    return out;
  }

  // Every Draco primitive of the model, decoded once (a mesh may be drawn by many nodes)
  // and one per core at a time.
  void decodeDraco() {
    std::vector<std::pair<int, size_t>> todo;
    for (size_t m = 0; m < model_.meshes.size(); ++m)
      for (size_t p = 0; p < model_.meshes[m].primitives.size(); ++p)
        if (model_.meshes[m].primitives[p].extensions.count("KHR_draco_mesh_compression")) todo.emplace_back(int(m), p);
    std::vector<DracoPrimitive> decoded(todo.size());
    detail::forEachInParallel(todo.size(), [&](size_t i) {
      const auto [m, p] = todo[i];
      const std::string what = "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
      const tinygltf::Value& ext = model_.meshes[size_t(m)].primitives[p].extensions.at("KHR_draco_mesh_compression");
      if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Has("attributes") || !ext.Get("attributes").IsObject()) {
        fail(what + ": KHR_draco_mesh_compression needs a bufferView and attributes");
      }
      std::map<std::string, int> ids;
      for (const char* name : {"POSITION", "NORMAL", "COLOR_0", "JOINTS_0", "WEIGHTS_0"}) {
        if (ext.Get("attributes").Has(name)) ids[name] = ext.Get("attributes").Get(name).GetNumberAsInt();
      }
      if (!ids.count("POSITION")) fail(what + ": the Draco stream has no POSITION");
      const auto [data, length] = buffers_.bufferView(ext.Get("bufferView").GetNumberAsInt(), what + " (Draco)");
      decoded[i] = decodeDracoPrimitive(file_, what, {data, length}, ids);
    });
    for (size_t i = 0; i < todo.size(); ++i) draco_[todo[i]] = std::move(decoded[i]);
  }

  // Geometry from the primitive's accessors or, with KHR_draco_mesh_compression, its
  // Draco stream. Attribute types follow glTF 2.0 plus KHR_mesh_quantization.
  Geometry geometry(const tinygltf::Primitive& p, int mesh, size_t index, const std::string& what) const {
    if (p.mode > TINYGLTF_MODE_TRIANGLE_FAN) fail("primitive mode " + std::to_string(p.mode) + " is not valid glTF");
    Geometry g;
    if (const auto cached = draco_.find({mesh, index}); cached != draco_.end()) {
      const DracoPrimitive& d = cached->second;
      const auto has = [&](const char* name) { return d.attributes.count(name) > 0; };
      auto shape = [&](const char* name, std::initializer_list<int> allowed) {
        const int n = d.components.at(name);
        if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
          fail(what + ": Draco " + name + " has " + std::to_string(n) + " components");
        return n;
      };
      g.positions = group<3>(d.attributes.at("POSITION"), shape("POSITION", {3}), 0.0f);
      if (has("NORMAL")) g.normals = group<3>(d.attributes.at("NORMAL"), shape("NORMAL", {3}), 0.0f);
      if (has("COLOR_0")) g.colors = group<4>(d.attributes.at("COLOR_0"), shape("COLOR_0", {3, 4}), 1.0f);
      if (has("WEIGHTS_0")) g.weights = group<4>(d.attributes.at("WEIGHTS_0"), shape("WEIGHTS_0", {4}), 0.0f);
      if (has("JOINTS_0")) {
        for (const glm::vec4& j : group<4>(d.attributes.at("JOINTS_0"), shape("JOINTS_0", {4}), 0.0f)) g.joints.push_back(glm::uvec4(j));
      }
      if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) fail(what + ": a Draco primitive must be a triangle list");
      g.indices = d.indices;
      return g;
    }
    const auto attribute = [&](const char* name) {
      const auto a = p.attributes.find(name);
      return a == p.attributes.end() ? -1 : a->second;
    };
    const int position = attribute("POSITION");
    if (position < 0) fail(what + " has no POSITION attribute");
    const std::vector<int> anyNumber{kFloat, kByte, kUByte, kShort, kUShort};
    g.positions = group<3>(buffers_.floats(position, "POSITION", anyNumber, {3}), 3, 0.0f);
    const size_t count = g.positions.size();
    auto sameCount = [&](size_t n, const char* name) {
      if (n != count) fail(std::string(name) + " has " + std::to_string(n) + " elements, POSITION " + std::to_string(count));
    };
    if (const int a = attribute("NORMAL"); a >= 0) {
      g.normals = group<3>(buffers_.floats(a, "NORMAL", {kFloat, kByte, kShort}, {3}), 3, 0.0f);
      sameCount(g.normals.size(), "NORMAL");
    }
    if (const int a = attribute("COLOR_0"); a >= 0) {
      // Integer colours are normalized whatever the flag says (exporters forget it).
      const std::vector<float> flat = buffers_.floats(a, "COLOR_0", {kFloat, kUByte, kUShort}, {3, 4}, true);  // validates a
      g.colors = group<4>(flat, buffers_.componentsOf(a), 1.0f);
      sameCount(g.colors.size(), "COLOR_0");
    }
    if (const int a = attribute("WEIGHTS_0"); a >= 0) {
      g.weights = group<4>(buffers_.floats(a, "WEIGHTS_0", {kFloat, kUByte, kUShort}, {4}, true), 4, 0.0f);
      sameCount(g.weights.size(), "WEIGHTS_0");
    }
    if (const int a = attribute("JOINTS_0"); a >= 0) {
      const std::vector<uint32_t> flat = buffers_.integers(a, "JOINTS_0", {kUByte, kUShort});  // validates a
      if (buffers_.componentsOf(a) != 4) fail("JOINTS_0 must be VEC4");
      for (size_t i = 0; i + 3 < flat.size(); i += 4) g.joints.emplace_back(flat[i], flat[i + 1], flat[i + 2], flat[i + 3]);
      sameCount(g.joints.size(), "JOINTS_0");
    }
    if (p.indices >= 0) {
      g.indices = buffers_.integers(p.indices, "indices", {kUByte, kUShort, kUInt});
      if (buffers_.componentsOf(p.indices) != 1) fail("indices must be SCALAR");
    } else {
      g.indices.resize(count);
      for (uint32_t i = 0; i < g.indices.size(); ++i) g.indices[i] = i;
    }
    for (size_t i = 0; i < g.indices.size(); ++i)
      if (g.indices[i] >= count) {
        fail("index " + std::to_string(g.indices[i]) + " at position " + std::to_string(i) + " is out of range (" + std::to_string(count) +
             " vertices)");
      }
    return g;
  }

  // World transform of any node, through its parents (joints need not be in the scene).
  glm::dmat4 globalTransform(int node, int depth = 0) const {
    if (depth > kMaxNodeDepth)
      fail("the node hierarchy above node " + std::to_string(node) + " is deeper than " + std::to_string(kMaxNodeDepth) + " (a cycle?)");
    const glm::dmat4 local = localTransform(model_.nodes[size_t(node)], node);
    const int parent = parents_[size_t(node)];
    return parent < 0 ? local : globalTransform(parent, depth + 1) * local;
  }

  // Skin s's joint matrices in the rest pose: joint's world transform x inverse bind.
  std::vector<glm::dmat4> jointMatrices(int s, int node) const {
    if (s >= int(model_.skins.size())) fail("node " + std::to_string(node) + " refers to a missing skin");
    const tinygltf::Skin& skin = model_.skins[size_t(s)];
    if (skin.joints.empty()) fail("skin " + std::to_string(s) + " has no joints");
    std::vector<float> inverseBind;
    if (skin.inverseBindMatrices >= 0) {
      inverseBind = buffers_.floats(skin.inverseBindMatrices, "skin " + std::to_string(s) + " inverseBindMatrices", {kFloat}, {16});
      if (inverseBind.size() != skin.joints.size() * 16)
        fail("skin " + std::to_string(s) + " has one inverse bind matrix per joint too few or many");
    }
    std::vector<glm::dmat4> out;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int joint = skin.joints[j];
      if (joint < 0 || joint >= int(model_.nodes.size())) fail("skin " + std::to_string(s) + " refers to a missing joint node");
      const glm::dmat4 bind = inverseBind.empty() ? glm::dmat4(1.0) : glm::dmat4(glm::make_mat4(inverseBind.data() + j * 16));
      out.push_back(globalTransform(joint) * bind);
    }
    return out;
  }

  // Linear-blend skinning of positions and normals into world space.
  void skin(Geometry& g, const std::vector<glm::dmat4>& joints, const std::string& what) const {
    if (g.joints.size() != g.positions.size() || g.weights.size() != g.positions.size()) {
      fail(what + " is skinned but lacks JOINTS_0 or WEIGHTS_0 for every vertex");
    }
    for (size_t i = 0; i < g.positions.size(); ++i) {
      glm::dmat4 m(0.0);
      double sum = 0;
      for (int k = 0; k < 4; ++k) {
        const double w = g.weights[i][k];
        if (w == 0.0) continue;
        if (g.joints[i][k] >= joints.size())
          fail(what + ": vertex " + std::to_string(i) + " names joint " + std::to_string(g.joints[i][k]) + " of " +
               std::to_string(joints.size()));
        m += w * joints[g.joints[i][k]], sum += w;
      }
      if (!(sum > 0.0)) m = glm::dmat4(1.0);  // no weights: the bind pose
      g.positions[i] = glm::vec3(m * glm::dvec4(g.positions[i], 1.0));
      if (!g.normals.empty()) g.normals[i] = glm::vec3(glm::transpose(glm::inverse(glm::dmat3(m))) * glm::dvec3(g.normals[i]));
      if (i == 0) g.linear = glm::dmat3(m);
    }
  }

  // EXT_mesh_gpu_instancing: one world transform per instance (TRANSLATION, ROTATION,
  // SCALE per instance, after the node's own), or just the node's.
  std::vector<glm::dmat4> instances(const tinygltf::Node& node, int index, const glm::dmat4& world) const {
    const auto ext = node.extensions.find("EXT_mesh_gpu_instancing");
    if (ext == node.extensions.end()) return {world};
    const std::string what = "node " + std::to_string(index) + " (EXT_mesh_gpu_instancing)";
    if (!ext->second.IsObject() || !ext->second.Has("attributes") || !ext->second.Get("attributes").IsObject())
      fail(what + " has no attributes");
    const tinygltf::Value& attributes = ext->second.Get("attributes");
    const std::vector<int> anyNumber{kFloat, kByte, kUByte, kShort, kUShort};
    std::vector<float> t, r, s;
    if (attributes.Has("TRANSLATION"))
      t = buffers_.floats(attributes.Get("TRANSLATION").GetNumberAsInt(), what + " TRANSLATION", anyNumber, {3});
    if (attributes.Has("ROTATION"))
      r = buffers_.floats(attributes.Get("ROTATION").GetNumberAsInt(), what + " ROTATION", {kFloat, kByte, kShort}, {4});
    if (attributes.Has("SCALE")) s = buffers_.floats(attributes.Get("SCALE").GetNumberAsInt(), what + " SCALE", anyNumber, {3});
    const size_t count = std::max({t.size() / 3, r.size() / 4, s.size() / 3});
    if ((!t.empty() && t.size() / 3 != count) || (!r.empty() && r.size() / 4 != count) || (!s.empty() && s.size() / 3 != count)) {
      fail(what + ": its attributes have different counts");
    }
    std::vector<glm::dmat4> out;
    out.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      glm::dmat4 m(1.0);
      if (!t.empty()) m = glm::translate(m, glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
      if (!r.empty()) m *= glm::mat4_cast(glm::normalize(glm::dquat(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2])));
      if (!s.empty()) m = glm::scale(m, glm::dvec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]));
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
          if (!std::isfinite(m[c][k])) fail(what + ": instance " + std::to_string(i) + " has a non-finite transform");
      out.push_back(world * m);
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

  // Appends one placement of a primitive's geometry to the scene.
  void emit(const Geometry& g, const tinygltf::Primitive& p, const glm::dmat4& world) {
    const std::vector<glm::vec3>& positions = g.positions;
    const std::vector<glm::vec3>& normals = g.normals;
    const std::vector<glm::vec4>& colors = g.colors;
    const std::vector<uint32_t>& indices = g.indices;
    if (p.material >= static_cast<int>(scene_.materials.size())) fail("a primitive refers to a missing material");
    const Material material = p.material >= 0 ? scene_.materials[static_cast<size_t>(p.material)] : Material{};
    scene_.doubleSided = scene_.doubleSided || material.doubleSided;

    const glm::dmat3 linear(world);
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = glm::determinant(g.linear ? linear * *g.linear : linear) < 0.0;
    const auto base = static_cast<uint32_t>(scene_.vertices.size());
    if (uint64_t{base} + positions.size() > kMaxVertices || uint64_t{scene_.indices.size()} + indices.size() > kMaxIndices) {
      fail("the scene would hold more than " + std::to_string(kMaxVertices) + " vertices or " + std::to_string(kMaxIndices) +
           " indices (instances and meshes used by several nodes are expanded)");
    }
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
      if (a == b || b == c || a == c) continue;  // a corner listed twice: it draws nothing
      if (mirrored) std::swap(b, c);             // a mirroring transform flips the winding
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
  GltfBuffers buffers_;
  std::vector<char> onStack_;
  std::vector<int> parents_;                                // per node: its parent, -1 for roots
  std::map<std::pair<int, size_t>, DracoPrimitive> draco_;  // (mesh, primitive) -> decoded
};

}  // namespace

Scene loadGltf(const std::filesystem::path& path, uint32_t groupSize, LoadTimings* timings) {
  detail::Stopwatch clock;
  if (!std::filesystem::is_regular_file(path)) throw LoadError(path.string(), "no such file");
  detail::PreparedGltf file = detail::prepareGltf(path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skipImage, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  bool ok = false;
  const std::string base = path.parent_path().string();
  try {
    const auto* data = reinterpret_cast<const unsigned char*>(file.bytes.data());
    ok = file.binary
             ? loader.LoadBinaryFromMemory(&model, &error, &warning, data, static_cast<unsigned>(file.bytes.size()), base)
             : loader.LoadASCIIFromString(&model, &error, &warning, file.bytes.data(), static_cast<unsigned>(file.bytes.size()), base);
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
  scene.warnings = std::move(file.warnings);
  std::string().swap(file.bytes);  // tinygltf holds its own copy of the buffers now
  try {
    GltfFlattener(path, model, scene).flatten();
  } catch (const std::bad_alloc&) {
    throw LoadError(path.string(), "ran out of memory while decoding and flattening its meshes");
  }
  model = tinygltf::Model();  // the flattened mesh is all the grouping needs: its memory is reused there
  const double tessellateMs = clock.lap();
  buildSpatialGroups(scene, groupSize);
  if (timings) *timings = {parseMs, tessellateMs, clock.lap()};
  return scene;
}

}  // namespace sb
