// Picks the loader by file name: glTF or molecule.
#include <algorithm>
#include <string>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

// The file name in lower case, without a trailing .gz.
std::string formatName(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name.size() > 3 && name.ends_with(".gz")) name.resize(name.size() - 3);
  return name;
}

}  // namespace

bool isMoleculeFile(const std::filesystem::path& path) {
  const std::string name = formatName(path);
  for (const char* ext : {".pdb", ".ent", ".cif", ".mmcif", ".mcif"})
    if (name.ends_with(ext)) return true;
  return false;
}

Scene loadModel(const std::filesystem::path& path, const ModelOptions& options) {
  const std::string name = formatName(path);
  if (name.ends_with(".gltf") || name.ends_with(".glb")) {
    if (path.filename().string().ends_with(".gz"))
      throw LoadError(path.string(), "gzip-compressed glTF is not supported");
    return loadGltf(path, options.groupSize, options.timings, options.hold);
  }
  if (isMoleculeFile(path))
    return loadMolecule(path, options.molecule, options.groupSize, options.timings, options.hold);
  throw LoadError(path.string(),
                  "unknown model format (expected .gltf, .glb, .pdb, .ent, .cif, .mmcif, optionally .gz)");
}

}  // namespace sb
