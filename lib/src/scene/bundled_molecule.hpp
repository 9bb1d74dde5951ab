#pragma once
#include "sortboth/builtin_scenes.hpp"

namespace sb::detail {

/// 1HPV tessellated to about options.triangles (atoms split between two sphere levels).
Scene bundledMolecule(const BuiltinSceneOptions& options);

}  // namespace sb::detail
