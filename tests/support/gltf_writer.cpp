#include "support/gltf_writer.hpp"

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

namespace sb::test {
namespace {

using nlohmann::json;

std::string base64(const std::vector<uint8_t>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    uint32_t v = uint32_t{data[i]} << 16;
    if (i + 1 < data.size()) v |= uint32_t{data[i + 1]} << 8;
    if (i + 2 < data.size()) v |= data[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < data.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[v & 63] : '=';
  }
  return out;
}

class Builder {
 public:
  // Appends raw bytes as one buffer view + accessor; returns the accessor index.
  int add(const void* bytes, size_t size, size_t count, int componentType, const char* type, bool minMax = false,
          const std::vector<glm::vec3>* points = nullptr) {
    while (bin.size() % 4) bin.push_back(0);
    const size_t offset = bin.size();
    bin.resize(offset + size);
    std::memcpy(bin.data() + offset, bytes, size);
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}});
    json accessor{{"bufferView", views.size() - 1}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (minMax && points && !points->empty()) {
      glm::vec3 lo = points->front(), hi = points->front();
      for (const auto& p : *points) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      accessor["min"] = {lo.x, lo.y, lo.z};
      accessor["max"] = {hi.x, hi.y, hi.z};
    }
    accessors.push_back(accessor);
    return static_cast<int>(accessors.size() - 1);
  }
  std::vector<uint8_t> bin;
  json views = json::array();
  json accessors = json::array();
};

}  // namespace

void writeGltf(const GltfDocument& doc, const std::filesystem::path& path, GltfContainer container) {
  Builder b;
  json meshes = json::array();
  for (const GltfMeshSpec& m : doc.meshes) {
    json attributes{{"POSITION", b.add(m.positions.data(), m.positions.size() * 12, m.positions.size(), 5126, "VEC3",
                                       true, &m.positions)}};
    if (!m.normals.empty())
      attributes["NORMAL"] = b.add(m.normals.data(), m.normals.size() * 12, m.normals.size(), 5126, "VEC3");
    if (!m.colors.empty())
      attributes["COLOR_0"] = b.add(m.colors.data(), m.colors.size() * 16, m.colors.size(), 5126, "VEC4");
    json primitive{{"attributes", attributes}, {"mode", m.mode}};
    if (!m.indices.empty())
      primitive["indices"] = b.add(m.indices.data(), m.indices.size() * 4, m.indices.size(), 5125, "SCALAR");
    if (m.material >= 0) primitive["material"] = m.material;
    meshes.push_back({{"primitives", json::array({primitive})}});
  }
  json nodes = json::array();
  for (const GltfNodeSpec& n : doc.nodes) {
    json node{{"translation", {n.translation.x, n.translation.y, n.translation.z}},
              {"rotation", {n.rotation.x, n.rotation.y, n.rotation.z, n.rotation.w}},
              {"scale", {n.scale.x, n.scale.y, n.scale.z}}};
    if (n.mesh >= 0) node["mesh"] = n.mesh;
    if (n.camera >= 0) node["camera"] = n.camera;
    if (!n.children.empty()) node["children"] = n.children;
    nodes.push_back(node);
  }
  json materials = json::array();
  for (const GltfMaterialSpec& m : doc.materials) {
    materials.push_back(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {m.baseColor.r, m.baseColor.g, m.baseColor.b, m.baseColor.a}}}},
         {"alphaMode", m.alphaMode},
         {"alphaCutoff", m.alphaCutoff},
         {"doubleSided", m.doubleSided}});
  }
  json root{{"asset", {{"version", "2.0"}, {"generator", "sortboth tests"}}},
            {"scene", 0},
            {"scenes", json::array({{{"nodes", doc.sceneNodes}}})},
            {"nodes", nodes},
            {"meshes", meshes},
            {"accessors", b.accessors},
            {"bufferViews", b.views}};
  if (!materials.empty()) root["materials"] = materials;
  if (doc.perspectiveCamera) {
    root["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}}}}});
  }
  json buffer{{"byteLength", b.bin.size()}};
  if (container == GltfContainer::ExternalBin) {
    const std::filesystem::path binPath = path.string() + ".bin";
    std::ofstream(binPath, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.bin.data()), static_cast<std::streamsize>(b.bin.size()));
    buffer["uri"] = binPath.filename().string();
  } else if (container == GltfContainer::EmbeddedBase64) {
    buffer["uri"] = "data:application/octet-stream;base64," + base64(b.bin);
  }
  root["buffers"] = json::array({buffer});
  std::ofstream out(path, std::ios::binary);
  if (container != GltfContainer::Binary) {
    out << root.dump(1);
    return;
  }
  std::string text = root.dump();
  while (text.size() % 4) text += ' ';
  std::vector<uint8_t> bin = b.bin;
  while (bin.size() % 4) bin.push_back(0);
  auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  u32(static_cast<uint32_t>(text.size()));
  u32(0x4E4F534A);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  u32(static_cast<uint32_t>(bin.size()));
  u32(0x004E4942);
  out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
}

GltfMeshSpec cubeMesh(float h, bool withNormals) {
  GltfMeshSpec m;
  const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int a = 0; a < 3; ++a) {
    for (float sign : {1.0f, -1.0f}) {
      const glm::vec3 n = axes[a] * sign;
      const glm::vec3 u = axes[(a + 1) % 3] * sign, v = axes[(a + 2) % 3];  // u x v = n
      const auto base = static_cast<uint32_t>(m.positions.size());
      for (auto [su, sv] : {std::pair{-1.0f, -1.0f}, {1.0f, -1.0f}, {1.0f, 1.0f}, {-1.0f, 1.0f}}) {
        m.positions.push_back((n + u * su + v * sv) * h);
        if (withNormals) m.normals.push_back(n);
      }
      m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
  }
  return m;
}

}  // namespace sb::test
