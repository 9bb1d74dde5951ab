#include "io/gltf_schema_check.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

using nlohmann::json;

// Extensions a file may *require* that change nothing for an untextured renderer.
const std::set<std::string> kIgnorableRequired = {"KHR_materials_unlit", "KHR_texture_transform", "KHR_texture_basisu", "EXT_texture_webp"};

class SchemaChecker {
 public:
  explicit SchemaChecker(std::string file) : file_(std::move(file)) {}

  void check(const json& root) {
    require(root.is_object(), "the top level is not a JSON object");
    if (root.contains("extensionsRequired")) {
      require(root["extensionsRequired"].is_array(), "extensionsRequired must be an array");
      for (const json& ext : root["extensionsRequired"]) {
        require(ext.is_string(), "extensionsRequired must hold strings");
        if (!kIgnorableRequired.count(ext.get<std::string>())) {
          throw LoadError(file_, "requires the extension " + ext.get<std::string>() + ", which sortboth does not support");
        }
      }
    }
    arrayOf(root, "scenes", [&](const json& s, const std::string& at) { indexArray(s, "nodes", at); });
    arrayOf(root, "nodes", [&](const json& n, const std::string& at) {
      integer(n, "mesh", at), integer(n, "camera", at);
      indexArray(n, "children", at);
      numbers(n, "matrix", 16, at), numbers(n, "translation", 3, at), numbers(n, "rotation", 4, at), numbers(n, "scale", 3, at);
    });
    arrayOf(root, "meshes", [&](const json& m, const std::string& at) {
      require(m.contains("primitives") && m["primitives"].is_array(), at + ".primitives must be an array");
      arrayOf(
          m, "primitives",
          [&](const json& p, const std::string& pat) {
            require(p.contains("attributes") && p["attributes"].is_object(), pat + ".attributes must be an object");
            for (const auto& [name, value] : p["attributes"].items())
              require(value.is_number_integer(), pat + ".attributes." + name + " must be an index");
            integer(p, "indices", pat), integer(p, "mode", pat), integer(p, "material", pat);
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
      integer(a, "bufferView", at), integer(a, "componentType", at), integer(a, "count", at), integer(a, "byteOffset", at);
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
};

// The JSON text of a .gltf, or the JSON chunk of a .glb.
std::string jsonText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0) {
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    if (bytes.compare(16, 4, "JSON") != 0 || uint64_t{length} + 20 > bytes.size()) {
      throw LoadError(path.string(), "invalid glTF binary: the first chunk is not a complete JSON chunk");
    }
    return bytes.substr(20, length);
  }
  return bytes;
}

}  // namespace

void checkGltfSchema(const std::filesystem::path& path) {
  json root;
  try {
    root = json::parse(jsonText(path));
  } catch (const json::exception& e) {
    throw LoadError(path.string(), std::string("invalid glTF JSON: ") + e.what());
  }
  SchemaChecker(path.string()).check(root);
}

}  // namespace sb::detail
