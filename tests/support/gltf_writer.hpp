#pragma once
// Writes small, valid glTF 2.0 files for the loader tests: external .bin, embedded
// base64 buffers, or .glb, all from the same description.
#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace sb::test {

struct GltfMeshSpec {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty: no NORMAL attribute
  std::vector<glm::vec4> colors;   // empty: no COLOR_0
  std::vector<uint32_t> indices;   // empty: not indexed
  int mode = 4;                    // TRIANGLES
  int material = -1;
};

struct GltfNodeSpec {
  int mesh = -1;
  int camera = -1;
  glm::vec3 translation{0.0f};
  glm::vec4 rotation{0, 0, 0, 1};  // quaternion x, y, z, w
  glm::vec3 scale{1.0f};
  std::vector<int> children;
};

struct GltfMaterialSpec {
  glm::vec4 baseColor{1.0f};
  std::string alphaMode = "OPAQUE";
  float alphaCutoff = 0.5f;
  bool doubleSided = false;
};

struct GltfDocument {
  std::vector<GltfMeshSpec> meshes;
  std::vector<GltfNodeSpec> nodes;
  std::vector<GltfMaterialSpec> materials;
  std::vector<int> sceneNodes;
  bool perspectiveCamera = false;  // adds camera 0
};

enum class GltfContainer { ExternalBin, EmbeddedBase64, Binary };

/// Writes doc to path (.gltf or .glb as container says; ExternalBin adds path.bin).
void writeGltf(const GltfDocument& doc, const std::filesystem::path& path, GltfContainer container);

/// An axis-aligned cube of half-size h centred at the origin, 12 CCW triangles.
GltfMeshSpec cubeMesh(float h = 0.5f, bool withNormals = true);

}  // namespace sb::test
