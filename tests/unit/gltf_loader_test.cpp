// glTF loading: transforms, instancing, alpha modes, containers, primitive modes,
// cameras, normals; and every broken file is a LoadError, never a crash.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <glm/gtc/quaternion.hpp>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"
#include "support/gltf_writer.hpp"
#include "support/temp_folder.hpp"

namespace sb::test {
namespace {

class GltfLoader : public TempFolderTest {
 protected:
  Scene write(const GltfDocument& doc, const char* name, GltfContainer container = GltfContainer::EmbeddedBase64) {
    writeGltf(doc, out(name), container);
    return loadGltf(out(name));
  }
};

GltfDocument oneCube() {
  GltfDocument doc;
  doc.meshes.push_back(cubeMesh());
  doc.nodes.push_back({.mesh = 0});
  doc.sceneNodes = {0};
  return doc;
}

TEST_F(GltfLoader, ContainersGiveTheSameScene) {
  GltfDocument doc = oneCube();
  doc.nodes[0].translation = {1, 2, 3};
  const Scene external = write(doc, "cube.gltf", GltfContainer::ExternalBin);
  const Scene embedded = write(doc, "cube_embedded.gltf", GltfContainer::EmbeddedBase64);
  const Scene binary = write(doc, "cube.glb", GltfContainer::Binary);
  for (const Scene* s : {&external, &embedded, &binary}) {
    EXPECT_EQ(s->triangleCount(), 12u);
    EXPECT_EQ(s->bounds.min, glm::vec3(0.5f, 1.5f, 2.5f));
    EXPECT_EQ(s->bounds.max, glm::vec3(1.5f, 2.5f, 3.5f));
    EXPECT_NO_THROW(s->validate());
  }
  EXPECT_EQ(0,
            std::memcmp(external.vertices.data(), binary.vertices.data(), external.vertices.size() * sizeof(Vertex)));
}

TEST_F(GltfLoader, NodeHierarchyTransformsAndInstancing) {
  GltfDocument doc;
  doc.meshes.push_back(cubeMesh());
  // A parent scaled by 2 and moved along x; two children share the same mesh.
  doc.nodes.push_back({.translation = {10, 0, 0}, .scale = {2, 2, 2}, .children = {1, 2}});
  doc.nodes.push_back({.mesh = 0, .translation = {0, 1, 0}});
  const glm::quat quarter = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  doc.nodes.push_back({.mesh = 0, .translation = {0, -1, 0}, .rotation = {quarter.x, quarter.y, quarter.z, quarter.w}});
  doc.sceneNodes = {0};
  const Scene s = write(doc, "instanced.gltf");
  EXPECT_EQ(s.triangleCount(), 24u) << "a mesh used by two nodes is drawn twice";
  EXPECT_NEAR(s.bounds.min.x, 9.0f, 1e-5f);
  EXPECT_NEAR(s.bounds.max.x, 11.0f, 1e-5f);
  EXPECT_NEAR(s.bounds.min.y, -3.0f, 1e-5f);
  EXPECT_NEAR(s.bounds.max.y, 3.0f, 1e-5f);
  for (const Vertex& v : s.vertices) EXPECT_NEAR(glm::length(v.normal), 1.0f, 1e-5f);
}

TEST_F(GltfLoader, AlphaModes) {
  GltfDocument doc;
  for (const char* mode : {"OPAQUE", "BLEND", "MASK"}) {
    GltfMeshSpec cube = cubeMesh();
    cube.material = static_cast<int>(doc.materials.size());
    doc.materials.push_back({.baseColor = {1.0f, 0.5f, 0.25f, 0.4f}, .alphaMode = mode, .alphaCutoff = 0.5f});
    doc.meshes.push_back(cube);
    doc.nodes.push_back(
        {.mesh = static_cast<int>(doc.meshes.size() - 1), .translation = {3.0f * float(doc.nodes.size()), 0, 0}});
    doc.sceneNodes.push_back(static_cast<int>(doc.nodes.size() - 1));
  }
  const Scene s = write(doc, "alpha.gltf");
  // OPAQUE: alpha forced to 1; BLEND: alpha kept; MASK with 0.4 < cutoff: cut away.
  EXPECT_EQ(s.triangleCount(), 24u);
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[1].alphaMode, AlphaMode::Blend);
  EXPECT_EQ(s.materials[2].alphaMode, AlphaMode::Mask);
  size_t opaque = 0, translucent = 0;
  for (const DrawGroup& g : s.groups) (g.translucent ? translucent : opaque) += g.triangleCount();
  EXPECT_EQ(opaque, 12u);
  EXPECT_EQ(translucent, 12u);
  for (const Vertex& v : s.vertices) {
    const uint32_t a = v.color >> 24;
    EXPECT_TRUE(a == 255 || a == 102 || a == 0) << a;
    EXPECT_EQ(v.color & 0xff, 255u) << "base colour red";
  }
}

TEST_F(GltfLoader, StripsFansNonIndexedAndMissingNormals) {
  GltfDocument doc;
  GltfMeshSpec strip;  // a 2x1 quad strip: 4 vertices, 2 triangles
  strip.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  strip.mode = 5;
  GltfMeshSpec fan;  // a fan of 5 vertices: 3 triangles
  fan.positions = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {-1, 1, 1}};
  fan.mode = 6;
  GltfMeshSpec lines;  // not drawn
  lines.positions = {{0, 0, 0}, {5, 5, 5}};
  lines.mode = 1;
  doc.meshes = {strip, fan, lines};
  doc.nodes = {{.mesh = 0}, {.mesh = 1}, {.mesh = 2}};
  doc.sceneNodes = {0, 1, 2};
  const Scene s = write(doc, "modes.glb", GltfContainer::Binary);
  EXPECT_EQ(s.triangleCount(), 5u);
  EXPECT_LE(s.bounds.max.x, 1.0f) << "lines are not drawn";
  for (const Vertex& v : s.vertices) {
    if (v.position.z == 5.0f) continue;
    EXPECT_NEAR(v.normal.z, 1.0f, 1e-5f) << "computed normals face +z (CCW triangles)";
  }
}

TEST_F(GltfLoader, MirroringTransformKeepsFacesOutward) {
  GltfDocument doc = oneCube();
  doc.nodes[0].scale = {-1, 1, 1};
  const Scene s = write(doc, "mirrored.gltf");
  for (size_t t = 0; t < s.indices.size(); t += 3) {
    const Vertex& a = s.vertices[s.indices[t]];
    const glm::vec3 face = glm::cross(s.vertices[s.indices[t + 1]].position - a.position,
                                      s.vertices[s.indices[t + 2]].position - a.position);
    EXPECT_GT(glm::dot(face, a.normal), 0.0f) << "winding agrees with the normal";
  }
}

TEST_F(GltfLoader, CamerasBecomeViewpoints) {
  GltfDocument doc = oneCube();
  doc.perspectiveCamera = true;
  doc.nodes.push_back({.camera = 0, .translation = {0, 0, 5}});
  doc.sceneNodes.push_back(1);
  const Scene s = write(doc, "camera.gltf");
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_NEAR(s.cameras[0].yfovRadians, 0.7f, 1e-6f);
  const glm::vec4 origin = s.cameras[0].view * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR(origin.z, -5.0f, 1e-5f) << "the cube is 5 units in front of the camera";
}

// Every file of the malformed corpus (and our own broken files) is a LoadError or a
// correct scene; none crashes.
TEST_F(GltfLoader, MalformedCorpusGivesLoadErrors) {
  const std::filesystem::path corpus = std::filesystem::path(SORTBOTH_TEST_DATA) / "malformed_gltf" / "assimp";
  const std::vector<std::pair<const char*, const char*>> broken{
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "non-finite"},
      {"IncorrectVertexArrays/Cube.gltf", "multiple of 3"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range"},
      {"IndexOutOfRange/IndexOutOfRange.gltf", "out of range"},
      {"MissingBin/BoxTextured.gltf", "BoxTextured0.bin"},
      {"RecursiveNodes/RecursiveNodes.gltf", "cycle"},
      {"SchemaFailures/sceneWrongType.gltf", "glTF"},
      {"TestNoRootNode/NoScene.gltf", "no triangles"},
      {"TestNoRootNode/SceneWithoutNodes.gltf", "no triangles"},
      {"wrongTypes/badArray.gltf", "must be an array"},
      {"wrongTypes/badObject.gltf", "must be an object"},
  };
  for (const auto& [file, expected] : broken) {
    try {
      loadModel(corpus / file);
      ADD_FAILURE() << file << " loaded";
    } catch (const LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << file << ": " << e.what();
      EXPECT_NE(e.file().find(std::filesystem::path(file).filename().string()), std::string::npos);
    }
  }
  // Wrong types only in fields sortboth does not use (names, textures), bad normals
  // (recomputed from the faces): these load, and the result is sound.
  for (const char* file : {"wrongTypes/badNumber.gltf", "wrongTypes/badString.gltf", "wrongTypes/badUint.gltf",
                           "wrongTypes/badExtension.gltf", "BoxBadNormals-glTF-Binary/BoxBadNormals.glb",
                           "issue_3269/texcoord_crash.gltf"}) {
    const Scene s = loadModel(corpus / file);
    EXPECT_GT(s.triangleCount(), 0u) << file;
    EXPECT_NO_THROW(s.validate()) << file;
    for (const Vertex& v : s.vertices) ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-4f) << file;
  }
}

TEST_F(GltfLoader, TruncatedAndGarbageFilesGiveLoadErrors) {
  writeGltf(oneCube(), out("good.glb"), GltfContainer::Binary);
  std::ifstream in(out("good.glb"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (size_t cut : {size_t{0}, size_t{7}, size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    std::ofstream(out("cut.glb"), std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    EXPECT_THROW(loadModel(out("cut.glb")), LoadError) << "cut at " << cut;
  }
  std::string garbage(3000, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 2654435761u) >> 13);
  for (const char* name : {"garbage.gltf", "garbage.glb", "garbage.pdb", "garbage.cif", "garbage.pdb.gz"}) {
    std::ofstream(out(name), std::ios::binary) << garbage;
    EXPECT_THROW(loadModel(out(name)), LoadError) << name;
  }
  std::ofstream(out("empty.gltf")) << "";
  EXPECT_THROW(loadModel(out("empty.gltf")), LoadError);
  std::ofstream(out("notjson.gltf")) << "{ \"asset\": ";
  EXPECT_THROW(loadModel(out("notjson.gltf")), LoadError);
  EXPECT_THROW(loadModel(out("missing.glb")), LoadError);
  EXPECT_THROW(loadModel(out("model.obj")), LoadError);
}

}  // namespace
}  // namespace sb::test
