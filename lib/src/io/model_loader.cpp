// Picks the loader by file name: glTF or molecule.
#include <algorithm>
#include <string>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {

Scene loadModel(const std::filesystem::path& path, const ModelOptions& options) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name.size() > 3 && name.ends_with(".gz")) name.resize(name.size() - 3);
  auto endsWith = [&](const char* ext) { return name.ends_with(ext); };
  if (endsWith(".gltf") || endsWith(".glb")) {
    if (path.filename().string().ends_with(".gz")) throw LoadError(path.string(), "gzip-compressed glTF is not supported");
    return loadGltf(path, options.groupSize, options.timings, options.hold);
  }
  if (endsWith(".pdb") || endsWith(".ent") || endsWith(".cif") || endsWith(".mmcif") || endsWith(".mcif")) {
    return loadMolecule(path, options.molecule, options.groupSize, options.timings, options.hold);
  }
  throw LoadError(path.string(), "unknown model format (expected .gltf, .glb, .pdb, .ent, .cif, .mmcif, optionally .gz)");
}

}  // namespace sb
