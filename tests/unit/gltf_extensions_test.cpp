// glTF as people ship it: Draco, meshopt and quantized geometry give the scene of the
// uncompressed file (same triangles, bounds within the quantization step), sparse
// accessors, GPU instancing and skins in the rest pose load as the specification says,
// shading-only required extensions load with a warning, and malformed compressed
// streams are LoadErrors naming the file and the mesh.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"
#include "support/gltf_variants.hpp"
#include "support/gltf_writer.hpp"
#include "support/temp_folder.hpp"

namespace sb::test {
namespace {

const std::filesystem::path kKhronos = std::filesystem::path(SORTBOTH_TEST_DATA) / "gltf_khronos";

class GltfExtensions : public TempFolderTest {
 protected:
  // A copy of a Khronos file with its JSON changed by edit.
  std::filesystem::path edited(const char* file, const std::function<void(nlohmann::json&)>& edit) {
    std::ifstream in(kKhronos / file);
    nlohmann::json j = nlohmann::json::parse(in);
    edit(j);
    const std::filesystem::path out = folder_ / (std::string("edited_") + file);
    std::ofstream(out) << j.dump();
    return out;
  }
};

void expectSameShape(const Scene& plain, const Scene& variant, float tolerance, const std::string& name) {
  EXPECT_EQ(variant.triangleCount(), plain.triangleCount()) << name;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(variant.bounds.min[k], plain.bounds.min[k], tolerance) << name << " axis " << k;
    EXPECT_NEAR(variant.bounds.max[k], plain.bounds.max[k], tolerance) << name << " axis " << k;
  }
}

float extent(const Scene& s) {
  const glm::vec3 d = s.bounds.max - s.bounds.min;
  return std::max({d.x, d.y, d.z});
}

TEST_F(GltfExtensions, KhronosBoxVariantsGiveTheBox) {
  const Scene plain = loadModel(kKhronos / "Box.gltf");
  ASSERT_EQ(plain.triangleCount(), 12u);
  for (const char* file : {"Box_draco.glb", "Box_meshopt.glb", "Box_quantized.glb"}) {
    const Scene variant = loadModel(kKhronos / file);
    expectSameShape(plain, variant, extent(plain) / 1000, file);
    EXPECT_TRUE(variant.warnings.empty()) << file;
  }
}

TEST_F(GltfExtensions, KhronosDracoEngineLoads) {
  // 2CylinderEngine as Khronos ships it with Draco; the encoder dropped the uncompressed
  // file's zero-area faces (110,342 there, after our own drop of faces that repeat a corner).
  const Scene engine = loadModel(std::filesystem::path(SORTBOTH_TEST_DATA) /
                                 "malformed_gltf/assimp/draco_required/2CylinderEngine.gltf");
  EXPECT_EQ(engine.triangleCount(), 110336u);
  EXPECT_NEAR(engine.bounds.min.x, -371.69f, 0.01f);
  EXPECT_NEAR(engine.bounds.max.y, 92.04f, 0.05f);
}

// Made at test time from a molecule: every compressed and quantized form that Debian's
// tools write, against the plain file.
TEST_F(GltfExtensions, ToolMadeVariantsMatchThePlainFile) {
  ASSERT_TRUE(haveProgram("gltfpack") && haveProgram("draco_transcoder"))
      << "gltfpack and draco_transcoder: run scripts/install-deps";
  const std::filesystem::path plainFile = folder_ / "molecule.glb";
  writeGltf(moleculeDocument(6000), plainFile, GltfContainer::Binary);
  const Scene plain = loadModel(plainFile);
  const std::string in = "'" + plainFile.string() + "'";
  const std::vector<std::tuple<std::string, std::string, float>> variants{
      // Draco quantizes positions to 11 bits by default, gltfpack to 14.
      {"draco", "draco_transcoder -i " + in + " -o '" + out("draco.glb") + "'", extent(plain) / 2047},
      {"meshopt", "gltfpack -i " + in + " -o '" + out("meshopt.glb") + "' -c", extent(plain) / 16383},
      {"meshopt-cc", "gltfpack -i " + in + " -o '" + out("meshopt-cc.glb") + "' -cc", extent(plain) / 16383},
      {"quantized", "gltfpack -i " + in + " -o '" + out("quantized.glb") + "'", extent(plain) / 16383},
      {"quantized-normalized", "gltfpack -i " + in + " -o '" + out("quantized-normalized.glb") + "' -vpn",
       extent(plain) / 16383},
  };
  for (const auto& [name, command, step] : variants) {
    ASSERT_TRUE(runQuietly(command)) << command;
    const Scene variant = loadModel(folder_ / (name + ".glb"));
    expectSameShape(plain, variant, step, name);
  }
}

// Accessor counts that expand beyond memory (4e9 instances of the box, in a file of a
// few hundred bytes: an accessor without a buffer view reads as zeros) are refused from
// the declared counts, naming the numbers, before anything is decoded.
TEST_F(GltfExtensions, AccessorCountsBeyondMemoryAreRefusedUpFront) {
  const auto path = edited("Box.gltf", [](nlohmann::json& j) {
    j["accessors"].push_back({{"count", 4000000000ULL}, {"type", "VEC3"}, {"componentType", 5126}});
    const auto translations = j["accessors"].size() - 1;
    for (auto& node : j["nodes"])
      if (node.contains("mesh"))
        node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"] = translations;
    j["extensionsUsed"].push_back("EXT_mesh_gpu_instancing");
  });
  try {
    loadModel(path);
    ADD_FAILURE() << "4e9 instances were accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << e.what();
    EXPECT_NE(std::string(e.what()).find("triangles need about"), std::string::npos) << e.what();
  }
}

TEST_F(GltfExtensions, GpuInstancingExpandsEveryInstance) {
  ASSERT_TRUE(haveProgram("gltfpack")) << "gltfpack: run scripts/install-deps";
  GltfDocument doc{.meshes = {cubeMesh(0.25f)}};
  for (int i = 0; i < 27; ++i) {
    doc.nodes.push_back({.mesh = 0, .translation = glm::vec3(i % 3, (i / 3) % 3, i / 9) * 2.0f});
    doc.sceneNodes.push_back(i);
  }
  writeGltf(doc, folder_ / "grid.glb", GltfContainer::Binary);
  ASSERT_TRUE(runQuietly("gltfpack -i '" + out("grid.glb") + "' -o '" + out("instanced.gltf") + "' -mi"));
  std::ifstream json(folder_ / "instanced.gltf");
  std::stringstream text;
  text << json.rdbuf();
  ASSERT_NE(text.str().find("EXT_mesh_gpu_instancing"), std::string::npos) << "gltfpack wrote no instancing";
  const Scene plain = loadModel(folder_ / "grid.glb"), instanced = loadModel(folder_ / "instanced.gltf");
  EXPECT_EQ(plain.triangleCount(), 27u * 12u);
  expectSameShape(plain, instanced, 1e-3f, "instanced");
}

TEST_F(GltfExtensions, CommittedInstancedBoxHasEveryInstance) {
  const Scene grid = loadModel(kKhronos / "Box_instanced.glb");  // 9 instances on a 3 m grid (make-gltf-variants)
  EXPECT_EQ(grid.triangleCount(), 9u * 12u);
  EXPECT_NEAR(grid.bounds.min.x, -0.5f, 1e-3f);
  EXPECT_NEAR(grid.bounds.max.x, 6.5f, 1e-3f);
  EXPECT_NEAR(grid.bounds.max.y, 6.5f, 1e-3f);
}

TEST_F(GltfExtensions, SparseAccessorsSubstituteTheirValues) {
  const Scene s = loadModel(kKhronos / "SimpleSparseAccessor.gltf");
  EXPECT_EQ(s.triangleCount(), 12u);
  EXPECT_EQ(s.bounds.max.y, 4.0f);  // only the sparse values reach y = 4 (the base view stops at 1)
  EXPECT_EQ(s.bounds.max.x, 6.0f);
  const auto bad = [&](const char* field, int value) {
    return edited("SimpleSparseAccessor.gltf", [&](nlohmann::json& j) { j["accessors"][1]["sparse"][field] = value; });
  };
  EXPECT_THROW(loadModel(bad("count", 15)), LoadError);  // more substitutions than elements
  try {
    loadModel(edited("SimpleSparseAccessor.gltf", [](nlohmann::json& j) { j["bufferViews"][2]["byteLength"] = 2; }));
    ADD_FAILURE() << "sparse indices past their view loaded";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("sparse"), std::string::npos) << e.what();
  }
}

TEST_F(GltfExtensions, SkinsAreDrawnInTheRestPoseIgnoringTheirNode) {
  const Scene rest = loadModel(kKhronos / "SimpleSkin.gltf");
  EXPECT_EQ(rest.triangleCount(), 8u);
  EXPECT_EQ(rest.bounds.min, glm::vec3(-0.5f, 0.0f, 0.0f));
  EXPECT_EQ(rest.bounds.max, glm::vec3(0.5f, 2.0f, 0.0f));
  // The skinned mesh's own node transform is ignored (glTF 2.0, skins).
  const Scene moved = loadModel(edited("SimpleSkin.gltf", [](nlohmann::json& j) {
    j["nodes"][0]["translation"] = {10.0, 0.0, 0.0};
  }));
  EXPECT_EQ(moved.bounds.min, rest.bounds.min);
  // Moving the root joint up by 2 moves every vertex up by 2 (both joints follow it).
  const Scene raised = loadModel(edited("SimpleSkin.gltf", [](nlohmann::json& j) {
    j["nodes"][1]["translation"] = {0.0, 3.0, 0.0};
  }));
  EXPECT_NEAR(raised.bounds.min.y, 2.0f, 1e-6f);
  EXPECT_NEAR(raised.bounds.max.y, 4.0f, 1e-6f);
  // Rotating the upper joint 90 degrees about z swings the top of the strip sideways.
  const Scene bent = loadModel(edited("SimpleSkin.gltf", [](nlohmann::json& j) {
    j["nodes"][2]["rotation"] = {0.0, 0.0, 0.7071068, 0.7071068};
  }));
  EXPECT_LT(bent.bounds.max.y, 2.0f - 0.25f);
  EXPECT_GT(bent.bounds.max.x - bent.bounds.min.x, 1.0f + 0.25f);
  EXPECT_THROW(loadModel(edited("SimpleSkin.gltf", [](nlohmann::json& j) { j["skins"][0]["joints"] = {1}; })),
               LoadError);  // joint 1 named, 1 joint
}

TEST_F(GltfExtensions, RequiredExtensionsLoadWarnOrAreAllNamed) {
  const Scene coat = loadModel(edited("Box.gltf", [](nlohmann::json& j) {
    j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_materials_clearcoat"};
  }));
  ASSERT_EQ(coat.warnings.size(), 1u);
  EXPECT_NE(coat.warnings[0].find("KHR_materials_clearcoat"), std::string::npos);
  try {
    loadModel(edited("Box.gltf", [](nlohmann::json& j) {
      j["extensionsRequired"] = {"EXT_foo", "KHR_materials_sheen", "EXT_bar"};
    }));
    ADD_FAILURE() << "unknown required extensions loaded";
  } catch (const LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("EXT_foo"), std::string::npos) << what;
    EXPECT_NE(what.find("EXT_bar"), std::string::npos) << what;
    EXPECT_EQ(what.find("sheen"), std::string::npos) << what;
  }
  // Specular-glossiness keeps its base colour in diffuseFactor.
  const Scene green = loadModel(edited("Box.gltf", [](nlohmann::json& j) {
    j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
    j["materials"][0] = {
        {"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"diffuseFactor", {0.0, 1.0, 0.0, 1.0}}}}}}};
  }));
  EXPECT_EQ(green.vertices[0].color, packColor({0, 1, 0, 1}));
  EXPECT_TRUE(green.warnings.empty());
}

TEST_F(GltfExtensions, HostileCountsOffsetsAndHierarchiesAreLoadErrors) {
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, const char*>> cases{
      {[](nlohmann::json& j) { j["accessors"][0]["count"] = 4611686018427387920ULL; }, "too many"},
      {[](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["mode"] = -2; }, "is not valid glTF"},
      {[](nlohmann::json& j) { j["bufferViews"][0]["byteOffset"] = 18446744073709551552ULL; }, "past the end"},
      {[](nlohmann::json& j) { j["accessors"][2]["byteOffset"] = 18446744073709539616ULL; }, "past the end"},
      {[](nlohmann::json& j) {
         j["nodes"].push_back({{"children", {1}}});
         j["scenes"][0]["nodes"].push_back(2);
       },
       "two parents"},
  };
  for (const auto& [edit, words] : cases) {
    try {
      loadModel(edited("Box.gltf", edit));
      ADD_FAILURE() << "loaded: " << words;
    } catch (const LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a LoadError (" << words << "): " << e.what();
    }
  }
}

TEST_F(GltfExtensions, MalformedCompressedStreamsAreLoadErrors) {
  for (const char* file : {"Box_draco.glb", "Box_meshopt.glb"}) {
    std::ifstream in(kKhronos / file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    uint32_t jsonLength = 0;
    std::memcpy(&jsonLength, bytes.data() + 12, 4);
    for (size_t i = 20 + jsonLength + 8; i < bytes.size(); ++i)
      bytes[i] = char(bytes[i] ^ 0x5a);  // the BIN chunk's data
    const std::filesystem::path broken = folder_ / (std::string("broken_") + file);
    std::ofstream(broken, std::ios::binary) << bytes;
    try {
      loadModel(broken);
      ADD_FAILURE() << file << " loaded with a corrupt stream";
    } catch (const LoadError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(broken.filename().string()), std::string::npos) << what;
      EXPECT_TRUE(what.find("mesh 0") != std::string::npos || what.find("buffer view") != std::string::npos) << what;
      EXPECT_TRUE(what.find("malformed") != std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace sb::test
