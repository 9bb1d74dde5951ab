#pragma once
// Compressed and quantized variants of a glTF file made at test time with Debian's
// draco_transcoder and gltfpack (scripts/install-deps installs both), and a molecule
// scene written as a plain glTF to make them from.
#include <cstdlib>
#include <filesystem>
#include <string>

#include "sortboth/builtin_scenes.hpp"
#include "support/gltf_writer.hpp"

namespace sb::test {

/// A built-in molecule as one glTF mesh with normals and vertex colours.
inline GltfDocument moleculeDocument(uint64_t triangles) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = triangles, .seed = 5});
  GltfMeshSpec mesh;
  for (const Vertex& v : scene.vertices) {
    mesh.positions.push_back(v.position);
    mesh.normals.push_back(v.normal);
    const uint32_t c = v.color;
    mesh.colors.emplace_back(float(c & 255) / 255.0f, float((c >> 8) & 255) / 255.0f, float((c >> 16) & 255) / 255.0f,
                             1.0f);
  }
  mesh.indices = scene.indices;
  return {.meshes = {mesh}, .nodes = {{.mesh = 0}}, .sceneNodes = {0}};
}

/// Runs a shell command quietly; true when it exits 0.
inline bool runQuietly(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()) == 0; }

/// Whether a program is on PATH.
inline bool haveProgram(const char* name) { return runQuietly(std::string("command -v ") + name); }

}  // namespace sb::test
