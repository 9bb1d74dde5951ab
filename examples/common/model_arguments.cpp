#include "common/model_arguments.hpp"

#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb::cli {

void addModelOptions(CLI::App& app, ModelArguments& a) {
  app.add_option("model", a.model,
                 "Model file: .gltf, .glb, .pdb, .ent, .cif, .mmcif (molecules also .gz); default: --builtin");
  app.add_option(
         "--builtin", a.builtin,
         "Built-in scene when no MODEL is given: 1hpv (the bundled molecule), molecule or translucent (synthetic)")
      ->capture_default_str();
  app.add_option(
      "--triangles", a.triangles,
      "Target triangle count (default: 1000000 for 1hpv, 200000 for the synthetic scenes); molecule files are "
      "tessellated to about this many (atoms split between two sphere levels)");
  const auto noteGiven = [&a](const char* name) {
    return [&a, name](const std::string&) {
      if (std::find(a.given.begin(), a.given.end(), name) == a.given.end()) a.given.push_back(name);
    };
  };
  app.add_option("--detail", a.detail, "Molecule sphere detail 0..5: 20 * 4^L triangles per atom (default 1)")
      ->check(CLI::Range(0, 5))
      ->each(noteGiven("--detail"));
  app.add_option("--radius-scale", a.radiusScale, "Molecule: atom radius = scale * van der Waals radius")
      ->capture_default_str()
      ->check(CLI::Range(0.001f, 100.0f))
      ->each(noteGiven("--radius-scale"));
  app.add_flag("--no-waters", a.noWaters, "Molecule: drop water molecules")->each(noteGiven("--no-waters"));
  app.add_flag("--no-hydrogens", a.noHydrogens, "Molecule: drop hydrogen atoms")->each(noteGiven("--no-hydrogens"));
  app.add_flag("--all-models", a.allModels, "Molecule: every model of an NMR file (default: the first)")
      ->each(noteGiven("--all-models"));
  app.add_flag("--bonds", a.bonds, "Molecule: also draw bonds (from covalent radii) as cylinders")
      ->each(noteGiven("--bonds"));
  app.add_option("--seed", a.seed, "Seed of the synthetic built-in scenes (molecule, translucent)")
      ->capture_default_str()
      ->each(noteGiven("--seed"));
  app.add_option("--group-size", a.groupSize, "Triangles per draw group")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

namespace {

// Throws when an option was given that the chosen model cannot use.
void refuseUnusedOptions(const ModelArguments& a) {
  const std::string what = a.model.empty() ? "--builtin " + a.builtin : a.model;
  std::string given;
  for (const std::string& name : a.given)
    if (name != "--seed") given += (given.empty() ? "" : ", ") + name;
  const bool molecule = a.model.empty() ? a.builtin == "1hpv" : isMoleculeFile(a.model);
  if (!given.empty() && !molecule)
    throw Error(ErrorCode::InvalidArgument,
                given + ": molecule options apply to molecule files and --builtin 1hpv, not to " + what);
  const bool synthetic = a.model.empty() && a.builtin != "1hpv";
  if (std::find(a.given.begin(), a.given.end(), "--seed") != a.given.end() && !synthetic)
    throw Error(ErrorCode::InvalidArgument,
                "--seed varies the synthetic scenes (--builtin molecule or translucent), not " + what);
}

}  // namespace

Scene loadScene(const ModelArguments& a, const GroupsToHold& hold) {
  refuseUnusedOptions(a);
  const MoleculeOptions molecule{.detail = a.detail,
                                 .triangles = a.triangles,
                                 .radiusScale = a.radiusScale,
                                 .dropWaters = a.noWaters,
                                 .dropHydrogens = a.noHydrogens,
                                 .allModels = a.allModels,
                                 .bonds = a.bonds};
  if (a.model.empty()) {
    const uint64_t triangles = a.triangles.value_or(a.builtin == "1hpv" ? 1000000 : 200000);
    return makeBuiltinScene(a.builtin, {.triangles = triangles,
                                        .seed = a.seed,
                                        .groupSize = a.groupSize,
                                        .hold = hold,
                                        .molecule = a.builtin == "1hpv" ? molecule : MoleculeOptions{}});
  }
  ModelOptions options;
  options.groupSize = a.groupSize;
  options.hold = hold;
  options.molecule = molecule;
  Scene scene = loadModel(a.model, options);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s: %s\n", a.model.c_str(), w.c_str());
  return scene;
}

std::string sceneInfoJson(const ModelArguments& a, const Scene& scene) {
  nlohmann::json info{{"file", a.model.empty() ? "builtin:" + a.builtin : a.model},
                      {"triangles", scene.triangleCount()},
                      {"groups", scene.groups.size()},
                      {"bounds",
                       {{scene.bounds.min.x, scene.bounds.min.y, scene.bounds.min.z},
                        {scene.bounds.max.x, scene.bounds.max.y, scene.bounds.max.z}}}};
  if (scene.atomCount > 0) info["atoms"] = scene.atomCount;
  if (!scene.cameras.empty()) info["cameras"] = scene.cameras.size();
  info["memory_bytes"] = scene.memoryBytes();
  return info.dump();
}

}  // namespace sb::cli
