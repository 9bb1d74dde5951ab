#include "io/gltf_schema_check.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

using nlohmann::json;

// Required extensions sortboth reads (geometry decoders, instancing, the specular-
// glossiness base colour) or that change nothing for an untextured renderer.
const std::set<std::string> kSupportedRequired = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                                  "KHR_meshopt_compression",    "KHR_mesh_quantization",
                                                  "EXT_mesh_gpu_instancing",    "KHR_materials_pbrSpecularGlossiness",
                                                  "KHR_texture_transform",      "KHR_texture_basisu",
                                                  "EXT_texture_webp",           "EXT_texture_avif"};
// Required extensions that only change shading: the base colour still holds, so the file
// loads with a warning naming them.
const std::set<std::string> kShadingOnly = {"KHR_materials_clearcoat",
                                            "KHR_materials_iridescence",
                                            "KHR_materials_transmission",
                                            "KHR_materials_volume",
                                            "KHR_materials_sheen",
                                            "KHR_materials_specular",
                                            "KHR_materials_ior",
                                            "KHR_materials_emissive_strength",
                                            "KHR_materials_anisotropy",
                                            "KHR_materials_dispersion",
                                            "KHR_materials_diffuse_transmission",
                                            "KHR_materials_unlit",
                                            "KHR_materials_variants"};

class SchemaChecker {
 public:
  explicit SchemaChecker(std::string file) : file_(std::move(file)) {}
  const std::vector<std::string>& warnings() const { return warnings_; }

  void check(const json& root) {
    require(root.is_object(), "the top level is not a JSON object");
    if (root.contains("extensionsRequired")) {
      require(root["extensionsRequired"].is_array(), "extensionsRequired must be an array");
      std::string unsupported, shading;
      int unsupportedCount = 0;
      for (const json& ext : root["extensionsRequired"]) {
        require(ext.is_string(), "extensionsRequired must hold strings");
        const std::string name = ext.get<std::string>();
        if (kSupportedRequired.count(name)) continue;
        std::string& list = kShadingOnly.count(name) ? shading : unsupported;
        list += (list.empty() ? "" : ", ") + name;
        unsupportedCount += kShadingOnly.count(name) ? 0 : 1;
      }
      if (unsupportedCount > 0) {
        throw LoadError(file_,
                        std::string(unsupportedCount == 1 ? "requires the extension " : "requires the extensions ") +
                            unsupported + ", which sortboth does not support");
      }
      if (!shading.empty())
        warnings_.push_back("drawn with its base colour only: requires " + shading +
                            " (shading sortboth does not draw)");
    }
    arrayOf(root, "scenes", [&](const json& s, const std::string& at) { indexArray(s, "nodes", at); });
    arrayOf(root, "nodes", [&](const json& n, const std::string& at) {
      integer(n, "mesh", at);
      integer(n, "camera", at);
      indexArray(n, "children", at);
      numbers(n, "matrix", 16, at);
      numbers(n, "translation", 3, at);
      numbers(n, "rotation", 4, at);
      numbers(n, "scale", 3, at);
    });
    arrayOf(root, "meshes", [&](const json& m, const std::string& at) {
      require(m.contains("primitives") && m["primitives"].is_array(), at + ".primitives must be an array");
      arrayOf(
          m, "primitives",
          [&](const json& p, const std::string& pat) {
            require(p.contains("attributes") && p["attributes"].is_object(), pat + ".attributes must be an object");
            for (const auto& [name, value] : p["attributes"].items())
              require(value.is_number_integer(), pat + ".attributes." + name + " must be an index");
            integer(p, "indices", pat);
            integer(p, "mode", pat);
            integer(p, "material", pat);
          },
          at);
    });
    arrayOf(root, "materials", [&](const json& m, const std::string& at) {
      if (m.contains("pbrMetallicRoughness")) {
        const json& pbr = m["pbrMetallicRoughness"];
        require(pbr.is_object(), at + ".pbrMetallicRoughness must be an object");
        numbers(pbr, "baseColorFactor", 4, at + ".pbrMetallicRoughness");
      }
      if (m.contains("alphaMode")) {
        const json& mode = m["alphaMode"];
        require(mode.is_string() && (mode == "OPAQUE" || mode == "MASK" || mode == "BLEND"),
                at + ".alphaMode must be OPAQUE, MASK or BLEND");
      }
      if (m.contains("alphaCutoff")) require(m["alphaCutoff"].is_number(), at + ".alphaCutoff must be a number");
      if (m.contains("doubleSided")) require(m["doubleSided"].is_boolean(), at + ".doubleSided must be true or false");
    });
    arrayOf(root, "accessors", [&](const json& a, const std::string& at) {
      integer(a, "bufferView", at);
      integer(a, "componentType", at);
      integer(a, "count", at);
      integer(a, "byteOffset", at);
      if (a.contains("type")) require(a["type"].is_string(), at + ".type must be a string");
    });
  }

 private:
  void require(bool ok, const std::string& problem) const {
    if (!ok) throw LoadError(file_, "invalid glTF: " + problem);
  }
  template <typename Fn>
  void arrayOf(const json& parent, const char* key, Fn&& each, const std::string& at = "") {
    if (!parent.contains(key)) return;
    const json& array = parent[key];
    const std::string where = (at.empty() ? "" : at + ".") + key;
    require(array.is_array(), where + " must be an array");
    for (size_t i = 0; i < array.size(); ++i) {
      require(array[i].is_object(), where + "[" + std::to_string(i) + "] must be an object");
      each(array[i], where + "[" + std::to_string(i) + "]");
    }
  }
  void integer(const json& o, const char* key, const std::string& at) const {
    if (o.contains(key)) require(o[key].is_number_integer(), at + "." + key + " must be an integer");
  }
  void indexArray(const json& o, const char* key, const std::string& at) const {
    if (!o.contains(key)) return;
    require(o[key].is_array(), at + "." + key + " must be an array");
    for (const json& v : o[key]) require(v.is_number_integer(), at + "." + key + " must hold integers");
  }
  void numbers(const json& o, const char* key, size_t count, const std::string& at) const {
    if (!o.contains(key)) return;
    const json& v = o[key];
    require(v.is_array() && v.size() == count, at + "." + key + " must be " + std::to_string(count) + " numbers");
    for (const json& x : v) require(x.is_number(), at + "." + key + " must be " + std::to_string(count) + " numbers");
  }

  std::string file_;
  std::vector<std::string> warnings_;
};

// The JSON text of a .gltf, or the JSON chunk of a .glb.
// tinygltf refuses two things that glTF extensions allow: the accessors of a Draco
// primitive have no buffer view (the stream replaces them), and an EXT_meshopt_compression
// fallback buffer may have no data at all. Both are rewritten so tinygltf loads the file;
// the loader then decodes the extensions itself. Returns whether anything changed.
bool adaptForTinygltf(json& root) {
  bool changed = false;
  if (root.contains("meshes") && root["meshes"].is_array()) {
    for (json& mesh : root["meshes"]) {
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
      for (json& p : mesh["primitives"]) {
        if (p.is_object() && p.contains("extensions") && p["extensions"].is_object() &&
            p["extensions"].contains("KHR_draco_mesh_compression") && p.contains("indices")) {
          p.erase("indices");  // the Draco stream's faces are the indices
          changed = true;
        }
      }
    }
  }
  if (root.contains("buffers") && root["buffers"].is_array()) {
    for (json& b : root["buffers"]) {
      if (!b.is_object() || b.contains("uri") || !b.contains("extensions") || !b["extensions"].is_object()) continue;
      const json& ext = b["extensions"];
      if (!ext.contains("EXT_meshopt_compression") && !ext.contains("KHR_meshopt_compression")) continue;
      b["uri"] = "data:application/octet-stream;base64,AA==";  // a fallback that is never read
      b["byteLength"] = 1;
      changed = true;
    }
  }
  return changed;
}

}  // namespace

PreparedGltf prepareGltf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError(path.string(), "cannot be read");
  PreparedGltf out;
  out.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  out.binary = out.bytes.size() >= 4 && out.bytes.compare(0, 4, "glTF") == 0;
  std::string text = out.bytes;
  uint32_t jsonLength = 0;
  if (out.binary) {
    if (out.bytes.size() >= 20) std::memcpy(&jsonLength, out.bytes.data() + 12, 4);
    if (out.bytes.size() < 20 || out.bytes.compare(16, 4, "JSON") != 0 ||
        uint64_t{jsonLength} + 20 > out.bytes.size()) {
      throw LoadError(path.string(), "invalid glTF binary: the first chunk is not a complete JSON chunk");
    }
    text = out.bytes.substr(20, jsonLength);
  }
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw LoadError(path.string(), std::string("invalid glTF JSON: ") + e.what());
  }
  SchemaChecker checker(path.string());
  checker.check(root);
  out.warnings = checker.warnings();
  if (!adaptForTinygltf(root)) return out;
  std::string adapted = root.dump();
  if (!out.binary) {
    out.bytes = std::move(adapted);
    return out;
  }
  adapted.resize((adapted.size() + 3) / 4 * 4, ' ');  // chunks are 4-byte aligned
  const std::string rest = out.bytes.substr(20 + size_t(jsonLength));
  const auto total = static_cast<uint32_t>(20 + adapted.size() + rest.size()),
             chunk = static_cast<uint32_t>(adapted.size());
  std::string glb = out.bytes.substr(0, 8);  // magic and version
  glb.append(reinterpret_cast<const char*>(&total), 4).append(reinterpret_cast<const char*>(&chunk), 4).append("JSON");
  out.bytes = glb + adapted + rest;
  return out;
}

}  // namespace sb::detail
