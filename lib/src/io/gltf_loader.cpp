// glTF 2.0 through tinygltf, flattened into world space: node transforms, meshes used by
// several nodes, GPU instancing and skins in their rest pose, with Draco, meshopt and
// quantized geometry decoded. The scene graph is walked twice: once for every primitive
// instance's pieces (io/gltf_pieces.hpp), which decide the groups, and once to build
// only the held groups' vertices. tinygltf accepts several broken files without
// complaint (indices out of range, wrong types, node cycles, infinities), so every
// accessor, index, value and node reference is checked here, in the first walk.
#include <tiny_gltf.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <functional>
#include <map>
#include <optional>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <string>

#include "io/gltf_buffers.hpp"
#include "io/gltf_draco.hpp"
#include "io/gltf_pieces.hpp"
#include "io/gltf_primitive.hpp"
#include "io/gltf_schema_check.hpp"
#include "support/stopwatch.hpp"
#include "scene/memory_budget.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

using detail::decodeDracoPrimitive;
using detail::DracoPrimitive;
using detail::GltfBuffers;
using detail::PlacedPrimitive;

using detail::kByte, detail::kFloat, detail::kShort, detail::kUByte, detail::kUShort;
constexpr int kMaxNodeDepth = 256;
// Triangles a flattened scene may have, held whole (about 4 GB of indices) or spread
// over ranks (the first walk alone then takes about an hour): a small file can expand to
// any size through instances, so both the declared counts and the walk are held to it.
constexpr uint64_t kMaxWholeTriangles = (uint64_t{1} << 30) / 3, kMaxSpreadTriangles = (uint64_t{1} << 34) / 3;

// Textures are not drawn: accept the bytes without decoding them.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

class GltfFlattener {
 public:
  GltfFlattener(const std::filesystem::path& path, const tinygltf::Model& model, Scene& scene)
      : file_(path.string()),
        model_(model),
        scene_(scene),
        buffers_(path.string(), model),
        onStack_(model.nodes.size(), 0) {}

  // Materials, parents and the expanded size checked, Draco streams decoded: all a walk needs.
  void prepare(bool wholeSceneHeld) {
    // Required extensions were checked on the JSON already (prepareGltf).
    for (const tinygltf::Material& m : model_.materials) scene_.materials.push_back(material(m));
    parents_.assign(model_.nodes.size(), -1);
    for (size_t n = 0; n < model_.nodes.size(); ++n)
      for (int c : model_.nodes[n].children) {
        if (c < 0 || c >= int(parents_.size())) continue;  // reported when visited
        // The node hierarchy is a set of trees (glTF 2.0): a second parent would repeat a
        // subtree, and chains of them multiply the work beyond any file size.
        if (parents_[size_t(c)] >= 0)
          fail("node " + std::to_string(c) + " has two parents (nodes " + std::to_string(parents_[size_t(c)]) +
               " and " + std::to_string(n) + ")");
        parents_[size_t(c)] = int(n);
      }
    checkExpandedSceneFits(wholeSceneHeld);  // before anything is decoded
    decodeDraco();
  }

  /// What a walk does with each primitive instance, numbered in the walk's fixed order
  /// (depth-first nodes, their primitives, their GPU instances).
  struct Visitor {
    std::function<bool(uint64_t instance)> wants;
    std::function<void(uint64_t instance, PlacedPrimitive& placed)> take;
    bool cameras = false;  ///< also collect the viewpoints
  };

  // Refuses a scene of more triangles than a load may walk.
  void checkTriangles(double triangles, bool wholeSceneHeld) const {
    const uint64_t limit = wholeSceneHeld ? kMaxWholeTriangles : kMaxSpreadTriangles;
    if (triangles > double(limit))
      fail("the scene would hold more than " + std::to_string(limit) +
           " triangles (instances and meshes used by several nodes are expanded" +
           (wholeSceneHeld ? "; spread it over render ranks with distributed data)" : ")"));
  }

  void walk(const Visitor& visitor) {
    nextInstance_ = 0;
    for (int root : rootNodes()) visit(root, glm::dmat4(1.0), 0, visitor);
  }

  // The flattened size from the accessors' declared counts alone (instances and meshes
  // used by several nodes expanded), refused before anything is decoded if it cannot fit.
  void checkExpandedSceneFits(bool wholeSceneHeld) const {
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
      const bool fits =
          a.count == 0 || double(a.byteOffset) + double(a.count - 1) * stride + element <= double(view.byteLength);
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
            if (attributes.IsObject() && attributes.Has(name) &&
                (attributes.Get(name).IsInt() || attributes.Get(name).IsNumber()))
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
    if (wholeSceneHeld)
      detail::checkSceneFits(uint64_t(std::min(vertices, 1e18)), uint64_t(std::min(indices, 1e18)), file_);
    checkTriangles(indices / 3, wholeSceneHeld);
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { throw LoadError(file_, problem); }

  std::vector<int> rootNodes() const {
    if (!model_.scenes.empty()) {
      const int chosen = model_.defaultScene >= 0 && model_.defaultScene < static_cast<int>(model_.scenes.size())
                             ? model_.defaultScene
                             : 0;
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
          if (!d.Get(c).IsNumber() && !d.Get(c).IsInt())
            fail("material '" + m.name + "': diffuseFactor must be 4 numbers");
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
    finite(node.translation);
    finite(node.rotation);
    finite(node.scale);
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3)
      m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4)
      m *= glm::mat4_cast(glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    if (node.scale.size() == 3) m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
  }

  void visit(int index, const glm::dmat4& parent, int depth, const Visitor& visitor) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      fail("a scene refers to node " + std::to_string(index) + ", which does not exist");
    if (onStack_[static_cast<size_t>(index)])
      fail("node " + std::to_string(index) + " is its own ancestor (a cycle in the node hierarchy)");
    if (depth > kMaxNodeDepth) fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth));
    onStack_[static_cast<size_t>(index)] = 1;
    const tinygltf::Node& node = model_.nodes[static_cast<size_t>(index)];
    const glm::dmat4 world = parent * localTransform(node, index);
    if (node.mesh >= 0) visitMesh(node, index, world, visitor);
    if (node.camera >= 0 && visitor.cameras) camera(node, world);
    for (int child : node.children) visit(child, world, depth + 1, visitor);
    onStack_[static_cast<size_t>(index)] = 0;
  }

  void visitMesh(const tinygltf::Node& node, int index, const glm::dmat4& world, const Visitor& visitor) {
    if (node.mesh >= static_cast<int>(model_.meshes.size()))
      fail("node " + std::to_string(index) + " refers to a missing mesh");
    const std::vector<glm::dmat4> joints = node.skin >= 0 ? jointMatrices(node.skin, index) : std::vector<glm::dmat4>{};
    // A skinned mesh ignores its own node's transform (glTF 2.0, 3.7.3.3): joints place it.
    const std::vector<glm::dmat4> placements = instances(node, index, node.skin >= 0 ? glm::dmat4(1.0) : world);
    const auto& primitives = model_.meshes[static_cast<size_t>(node.mesh)].primitives;
    for (size_t p = 0; p < primitives.size(); ++p) {
      const tinygltf::Primitive& prim = primitives[p];
      if (prim.mode >= 0 && prim.mode < TINYGLTF_MODE_TRIANGLES) continue;  // points and lines
      const uint64_t first = nextInstance_;
      nextInstance_ += placements.size();
      bool wanted = false;
      for (uint64_t k = 0; k < placements.size() && !wanted; ++k) wanted = visitor.wants(first + k);
      if (!wanted) continue;
      const std::string what = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
      const auto draco = draco_.find({node.mesh, p});
      const detail::PrimitiveSource source =
          detail::readPrimitive(buffers_, prim, draco == draco_.end() ? nullptr : &draco->second, file_, what);
      if (prim.material >= static_cast<int>(scene_.materials.size())) fail("a primitive refers to a missing material");
      const Material material = prim.material >= 0 ? scene_.materials[static_cast<size_t>(prim.material)] : Material{};
      scene_.doubleSided = scene_.doubleSided || material.doubleSided;
      for (uint64_t k = 0; k < placements.size(); ++k) {
        if (!visitor.wants(first + k)) continue;
        PlacedPrimitive placed(source, material, placements[k], joints, file_, what);
        visitor.take(first + k, placed);
      }
    }
  }

  void camera(const tinygltf::Node& node, const glm::dmat4& world) {
    if (node.camera >= static_cast<int>(model_.cameras.size()))
      fail("node '" + node.name + "' refers to a missing camera");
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

  // World transform of any node, through its parents (joints need not be in the scene).
  glm::dmat4 globalTransform(int node, int depth = 0) const {
    if (depth > kMaxNodeDepth)
      fail("the node hierarchy above node " + std::to_string(node) + " is deeper than " +
           std::to_string(kMaxNodeDepth) + " (a cycle?)");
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
      inverseBind = buffers_.floats(skin.inverseBindMatrices, "skin " + std::to_string(s) + " inverseBindMatrices",
                                    {kFloat}, {16});
      if (inverseBind.size() != skin.joints.size() * 16)
        fail("skin " + std::to_string(s) + " has one inverse bind matrix per joint too few or many");
    }
    std::vector<glm::dmat4> out;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int joint = skin.joints[j];
      if (joint < 0 || joint >= int(model_.nodes.size()))
        fail("skin " + std::to_string(s) + " refers to a missing joint node");
      const glm::dmat4 bind =
          inverseBind.empty() ? glm::dmat4(1.0) : glm::dmat4(glm::make_mat4(inverseBind.data() + j * 16));
      out.push_back(globalTransform(joint) * bind);
    }
    return out;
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
      r = buffers_.floats(attributes.Get("ROTATION").GetNumberAsInt(), what + " ROTATION", {kFloat, kByte, kShort},
                          {4});
    if (attributes.Has("SCALE"))
      s = buffers_.floats(attributes.Get("SCALE").GetNumberAsInt(), what + " SCALE", anyNumber, {3});
    const size_t count = std::max({t.size() / 3, r.size() / 4, s.size() / 3});
    if ((!t.empty() && t.size() / 3 != count) || (!r.empty() && r.size() / 4 != count) ||
        (!s.empty() && s.size() / 3 != count)) {
      fail(what + ": its attributes have different counts");
    }
    std::vector<glm::dmat4> out;
    out.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      glm::dmat4 m(1.0);
      if (!t.empty()) m = glm::translate(m, glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
      if (!r.empty())
        m *= glm::mat4_cast(glm::normalize(glm::dquat(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2])));
      if (!s.empty()) m = glm::scale(m, glm::dvec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]));
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
          if (!std::isfinite(m[c][k])) fail(what + ": instance " + std::to_string(i) + " has a non-finite transform");
      out.push_back(world * m);
    }
    return out;
  }

  std::string file_;
  const tinygltf::Model& model_;
  Scene& scene_;
  GltfBuffers buffers_;
  std::vector<char> onStack_;
  std::vector<int> parents_;                                // per node: its parent, -1 for roots
  std::map<std::pair<int, size_t>, DracoPrimitive> draco_;  // (mesh, primitive) -> decoded
  uint64_t nextInstance_ = 0;
};

}  // namespace

Scene loadGltf(const std::filesystem::path& path, uint32_t groupSize, LoadTimings* timings, const GroupsToHold& hold) {
  if (groupSize == 0) throw Error(ErrorCode::InvalidArgument, "group size must be at least 1");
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
    ok = file.binary ? loader.LoadBinaryFromMemory(&model, &error, &warning, data,
                                                   static_cast<unsigned>(file.bytes.size()), base)
                     : loader.LoadASCIIFromString(&model, &error, &warning, file.bytes.data(),
                                                  static_cast<unsigned>(file.bytes.size()), base);
  } catch (const std::exception& e) {
    throw LoadError(path.string(), std::string("not a readable glTF file: ") + e.what());
  }
  if (!ok) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    throw LoadError(path.string(),
                    "not a readable glTF file: " + (error.empty() ? std::string("unknown error") : error));
  }
  const double parseMs = clock.lap();
  Scene scene;
  scene.name = path.filename().string();
  scene.warnings = std::move(file.warnings);
  std::string().swap(file.bytes);  // tinygltf holds its own copy of the buffers now
  double readMs = 0, groupMs = 0;
  try {
    GltfFlattener flattener(path, model, scene);
    flattener.prepare(/*wholeSceneHeld=*/!hold);
    detail::GltfPieces pieces(groupSize);
    flattener.walk({.wants = [](uint64_t) { return true; },
                    .take = [&](uint64_t, PlacedPrimitive& placed) { pieces.add(placed); },
                    .cameras = true});
    if (pieces.pieces().empty()) throw LoadError(path.string(), "the scene has no triangles to draw");
    readMs = clock.lap();
    pieces.place(detail::placePieceGroups(scene, pieces.pieces(), groupSize, hold));
    groupMs = clock.lap();
    flattener.walk({.wants = [&](uint64_t instance) { return pieces.wanted(instance); },
                    .take = [&](uint64_t instance, PlacedPrimitive& placed) { pieces.fill(instance, placed, scene); }});
  } catch (const std::bad_alloc&) {
    throw LoadError(path.string(), "ran out of memory while decoding and flattening its meshes");
  }
  if (timings) *timings = {parseMs, readMs + clock.lap(), groupMs};
  return scene;
}

}  // namespace sb
