#pragma once
// The model options every tool shares (sortboth-render, sortboth-bench, the viewer):
// a model file or a built-in scene, tessellation and grouping.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "sortboth/model_loading.hpp"
#include "sortboth/scene.hpp"

namespace sb::cli {

struct ModelArguments {
  std::string model;  ///< file; empty = the built-in scene
  std::string builtin = "1hpv";
  std::optional<uint64_t> triangles;  ///< built-in size, or molecule tessellation target
  std::optional<uint32_t> detail;
  float radiusScale = 1.0f;
  bool noWaters = false;
  bool noHydrogens = false;
  bool allModels = false;
  bool bonds = false;
  uint64_t seed = 1;
  uint32_t groupSize = kDefaultGroupSize;
  /// The molecule options and --seed that were given (filled while parsing; defaults do
  /// not count), so that loadScene refuses what the model cannot use. Shared options
  /// structs of several subcommands see only what the command line gave.
  std::vector<std::string> given;
};

/// Registers MODEL (positional) and the model options on app.
void addModelOptions(CLI::App& app, ModelArguments& args);

/// Loads the file or builds the built-in scene; the molecule options go to molecule files
/// and 1hpv (refused for the others), --seed to the synthetic scenes (refused for the
/// others), as sb::Error(InvalidArgument). hold: the groups to keep triangles of
/// (distributed data, ModelOptions::hold).
Scene loadScene(const ModelArguments& args, const GroupsToHold& hold = {});

/// What --info prints: {"file","triangles","groups","atoms"?,"bounds"} as one JSON line.
std::string sceneInfoJson(const ModelArguments& args, const Scene& scene);

}  // namespace sb::cli
