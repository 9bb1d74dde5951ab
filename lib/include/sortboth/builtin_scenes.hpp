#pragma once
// Built-in scenes: the bundled default molecule and deterministic synthetic ones for tests and benchmarks.
#include <cstdint>
#include <string>
#include <vector>

#include "sortboth/model_loading.hpp"
#include "sortboth/scene.hpp"

namespace sb {

/// Parameters of the built-in scenes.
struct BuiltinSceneOptions {
  uint64_t triangles = 200000;             ///< target total; the result is the closest reachable total
  uint64_t seed = 1;                       ///< the same seed always gives the same scene
  uint32_t groupSize = kDefaultGroupSize;  ///< triangles per draw group
  /// The groups to keep triangles of (distributed data): "1hpv" tessellates only these,
  /// the synthetic scenes are built whole and then drop the others. Unset: all.
  GroupsToHold hold;
  /// "1hpv" only: how its atoms become triangles (detail, radius, waters, hydrogens,
  /// bonds); `triangles` above is its target unless molecule.detail is set. The synthetic
  /// scenes refuse anything but the defaults.
  MoleculeOptions molecule;
};

/// Names accepted by makeBuiltinScene: "1hpv" (the bundled HIV-1 protease, 1631 atoms,
/// tessellated to about `triangles`), "molecule" (synthetic opaque atoms in uneven
/// clusters) and "translucent" (the same, with every other cluster at alpha 0.5).
std::vector<std::string> builtinSceneNames();

/// Builds a built-in scene; throws sb::Error(InvalidArgument) for an unknown name or a
/// zero triangle count.
Scene makeBuiltinScene(const std::string& name, const BuiltinSceneOptions& options = {});

}  // namespace sb
