#include "common/model_arguments.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "sortboth/builtin_scenes.hpp"
#include "sortboth/model_loading.hpp"

namespace sb::cli {

void addModelOptions(CLI::App& app, ModelArguments& a) {
  app.add_option("model", a.model, "Model file: .gltf, .glb, .pdb, .ent, .cif, .mmcif (molecules also .gz); default: --builtin");
  app.add_option("--builtin", a.builtin,
                 "Built-in scene when no MODEL is given: 1hpv (the bundled molecule), molecule or translucent (synthetic)")
      ->capture_default_str();
  app.add_option("--triangles", a.triangles,
                 "Target triangle count (default: 1000000 for 1hpv, 200000 for the synthetic scenes); molecule files are "
                 "tessellated to about this many (atoms split between two sphere levels)");
  app.add_option("--detail", a.detail, "Molecule sphere detail 0..5: 20 * 4^L triangles per atom (default 1)")->check(CLI::Range(0, 5));
  app.add_option("--radius-scale", a.radiusScale, "Molecule: atom radius = scale * van der Waals radius")
      ->capture_default_str()
      ->check(CLI::Range(0.001f, 100.0f));
  app.add_flag("--no-waters", a.noWaters, "Molecule: drop water molecules");
  app.add_flag("--no-hydrogens", a.noHydrogens, "Molecule: drop hydrogen atoms");
  app.add_flag("--all-models", a.allModels, "Molecule: every model of an NMR file (default: the first)");
  app.add_flag("--bonds", a.bonds, "Molecule: also draw bonds (from covalent radii) as cylinders");
  app.add_option("--seed", a.seed, "Seed of the built-in scene")->capture_default_str();
  app.add_option("--group-size", a.groupSize, "Triangles per draw group")->capture_default_str()->check(CLI::PositiveNumber);
}

Scene loadScene(const ModelArguments& a, const GroupsToHold& hold) {
  if (a.model.empty()) {
    const uint64_t triangles = a.triangles.value_or(a.builtin == "1hpv" ? 1000000 : 200000);
    return makeBuiltinScene(a.builtin, {.triangles = triangles, .seed = a.seed, .groupSize = a.groupSize, .hold = hold});
  }
  ModelOptions options;
  options.groupSize = a.groupSize;
  options.hold = hold;
  options.molecule = {.detail = a.detail,
                      .triangles = a.triangles,
                      .radiusScale = a.radiusScale,
                      .dropWaters = a.noWaters,
                      .dropHydrogens = a.noHydrogens,
                      .allModels = a.allModels,
                      .bonds = a.bonds};
  Scene scene = loadModel(a.model, options);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s: %s\n", a.model.c_str(), w.c_str());
  return scene;
}

std::string sceneInfoJson(const ModelArguments& a, const Scene& scene) {
  nlohmann::json info{
      {"file", a.model.empty() ? "builtin:" + a.builtin : a.model},
      {"triangles", scene.triangleCount()},
      {"groups", scene.groups.size()},
      {"bounds",
       {{scene.bounds.min.x, scene.bounds.min.y, scene.bounds.min.z}, {scene.bounds.max.x, scene.bounds.max.y, scene.bounds.max.z}}}};
  if (scene.atomCount > 0) info["atoms"] = scene.atomCount;
  if (!scene.cameras.empty()) info["cameras"] = scene.cameras.size();
  info["memory_bytes"] = scene.memoryBytes();
  return info.dump();
}

}  // namespace sb::cli
