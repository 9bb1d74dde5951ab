#pragma once
// Loading model files into an sb::Scene: glTF 2.0 (.gltf, .glb) through tinygltf and
// molecules (.pdb, .cif, .mmcif, .ent, optionally .gz) through gemmi. Every problem is
// an sb::LoadError naming the file and what is wrong.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>

#include "sortboth/scene.hpp"

namespace sb {

/// How atoms become triangles.
struct MoleculeOptions {
  std::optional<uint32_t> detail;  ///< icosphere level: 20 * 4^detail triangles per atom
  std::optional<uint64_t>
      triangles;             ///< else: about this many, atoms split between two adjacent levels (larger atoms finer)
  float radiusScale = 1.0f;  ///< times the van der Waals radius
  bool dropWaters = false;
  bool dropHydrogens = false;
  bool allModels = false;  ///< NMR files: every model instead of the first
  bool bonds = false;      ///< also draw bonds (distance-based) as cylinders
};

/// Where loading time went (milliseconds), for benchmarks.
struct LoadTimings {
  double parseMs = 0;       ///< reading and parsing the file
  double tessellateMs = 0;  ///< building triangles (spheres, flattening glTF nodes)
  double groupMs = 0;       ///< spatial groups, boxes and the group tree
};

/// Which draw groups a rank keeps the triangles of, chosen from the scene's metadata
/// (groups, cells, tree) once grouping is done: a distributed placement's share
/// (sb::groupsToHold). Unset: all.
using GroupsToHold = std::function<GroupRange(const Scene& metadata)>;

/// Options for loadModel.
struct ModelOptions {
  MoleculeOptions molecule;
  uint32_t groupSize = kDefaultGroupSize;
  LoadTimings* timings = nullptr;  ///< filled when set
  /// Only these groups' triangles are built; the others stay metadata
  /// (docs/data-distribution.md, "Loading").
  GroupsToHold hold;
};

/// Icosphere level used when neither detail nor triangles is given (80 per atom).
constexpr uint32_t kDefaultSphereDetail = 1;

/// The icosphere level (0..5) whose total atoms * 20 * 4^level is closest to triangles.
uint32_t sphereDetailForTriangles(uint64_t atoms, uint64_t triangles);

/// Whether loadModel reads this file as a molecule (.pdb, .ent, .cif, .mmcif, .mcif, optionally .gz).
bool isMoleculeFile(const std::filesystem::path& path);

/// Loads a model by its extension; throws sb::LoadError (or InvalidArgument for options).
Scene loadModel(const std::filesystem::path& path, const ModelOptions& options = {});

/// A molecule from PDB text in memory (name is used in messages and as the scene name).
Scene loadMoleculeFromPdbText(std::string text, const std::string& name, const MoleculeOptions& options = {},
                              uint32_t groupSize = kDefaultGroupSize, const GroupsToHold& hold = {});

/// Loads the default scene (or the first) of a glTF 2.0 file; with hold, builds only the
/// vertices of those groups (the others stay metadata).
Scene loadGltf(const std::filesystem::path& path, uint32_t groupSize = kDefaultGroupSize,
               LoadTimings* timings = nullptr, const GroupsToHold& hold = {});

/// Loads a PDB or mmCIF file (plain or gzip) as spheres with CPK colours.
Scene loadMolecule(const std::filesystem::path& path, const MoleculeOptions& options = {},
                   uint32_t groupSize = kDefaultGroupSize, LoadTimings* timings = nullptr,
                   const GroupsToHold& hold = {});

}  // namespace sb
