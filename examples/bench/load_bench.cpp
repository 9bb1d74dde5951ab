// sortboth-bench load: time to parse, tessellate and group model files, and the peak
// memory of doing so (each model in a fresh child process, so ru_maxrss is its own).
#include <fmt/core.h>
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/model_loading.hpp"

namespace sb::bench {
namespace {

struct LoadBenchOptions {
  std::vector<std::string> models;
  std::optional<uint64_t> triangles;
  std::optional<uint32_t> detail;
  uint32_t groupSize = kDefaultGroupSize;
  std::string json;
  uint32_t repeats = 1;
  bool child = false;
};

void runChild(const LoadBenchOptions& o) {
  LoadTimings timings;
  ModelOptions options{
      .molecule = {.detail = o.detail, .triangles = o.triangles}, .groupSize = o.groupSize, .timings = &timings};
  const Scene scene = loadModel(o.models.at(0), options);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const nlohmann::json line{{"model", o.models[0]},
                            {"triangles", scene.triangleCount()},
                            {"atoms", scene.atomCount},
                            {"groups", scene.groups.size()},
                            {"parse_ms", timings.parseMs},
                            {"tessellate_ms", timings.tessellateMs},
                            {"group_ms", timings.groupMs},
                            {"scene_mb", static_cast<double>(scene.memoryBytes()) / 1e6},
                            {"file_mb", static_cast<double>(std::filesystem::file_size(o.models[0])) / 1e6},
                            // File to triangles (grouping is the same for every format).
                            {"mb_per_s", static_cast<double>(std::filesystem::file_size(o.models[0])) / 1e6 /
                                             ((timings.parseMs + timings.tessellateMs) / 1e3)},
                            {"triangles_per_s", static_cast<double>(scene.triangleCount()) /
                                                    ((timings.parseMs + timings.tessellateMs) / 1e3)},
                            {"peak_rss_mb", static_cast<double>(usage.ru_maxrss) / 1024.0}};
  fmt::print("{}\n", line.dump());
}

int runParent(const LoadBenchOptions& o) {
  std::vector<nlohmann::json> rows;
  std::string extra = fmt::format("--group-size {}", o.groupSize);
  if (o.triangles) extra += fmt::format(" --triangles {}", *o.triangles);
  if (o.detail) extra += fmt::format(" --detail {}", *o.detail);
  for (const std::string& model : o.models) {
    // The run with the median file-to-triangles time of --repeats fresh processes.
    std::vector<nlohmann::json> runs;
    for (uint32_t r = 0; r < std::max(1u, o.repeats); ++r) {
      fmt::print(stderr, "loading {} ...\n", model);
      const auto lines = runChildProcess("", fmt::format("load --child {} {}", shellQuote(model), extra),
                                         [](const nlohmann::json&) {});
      runs.insert(runs.end(), lines.begin(), lines.end());
    }
    std::sort(runs.begin(), runs.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
      return a["mb_per_s"].get<double>() < b["mb_per_s"].get<double>();
    });
    if (!runs.empty()) rows.push_back(runs[runs.size() / 2]);
  }
  fmt::print("{:<28} {:>10} {:>7} {:>7} {:>9} {:>11} {:>9} {:>9} {:>9} {:>8} {:>8} {:>11}\n", "model", "triangles",
             "atoms", "groups", "parse ms", "tessel. ms", "group ms", "scene MB", "peak MB", "file MB", "MB/s",
             "Mtris/s");
  for (const auto& r : rows) {
    fmt::print("{:<28} {:>10} {:>7} {:>7} {:>9.0f} {:>11.0f} {:>9.0f} {:>9.1f} {:>9.1f} {:>8.1f} {:>8.1f} {:>11.2f}\n",
               std::filesystem::path(r["model"].get<std::string>()).filename().string(), r["triangles"].get<uint64_t>(),
               r["atoms"].get<uint64_t>(), r["groups"].get<uint64_t>(), r["parse_ms"].get<double>(),
               r["tessellate_ms"].get<double>(), r["group_ms"].get<double>(), r["scene_mb"].get<double>(),
               r["peak_rss_mb"].get<double>(), r["file_mb"].get<double>(), r["mb_per_s"].get<double>(),
               r["triangles_per_s"].get<double>() / 1e6);
  }
  if (!o.json.empty()) {
    std::ofstream file(o.json);
    for (const auto& r : rows) file << r.dump() << "\n";
  }
  return 0;
}

}  // namespace

void addLoadBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<LoadBenchOptions>();
  CLI::App* sub =
      app.add_subcommand("load", "Model loading: parse, tessellate and group time, scene size and peak memory");
  sub->add_option("models", o->models, "Model files (.gltf, .glb, .pdb, .cif, optionally .gz)")->required();
  sub->add_option("--triangles", o->triangles, "Molecules: pick the sphere detail whose total is closest");
  sub->add_option("--detail", o->detail, "Molecules: sphere detail 0..5");
  sub->add_option("--group-size", o->groupSize, "Triangles per draw group")->capture_default_str();
  sub->add_option("--json", o->json, "Write one JSON line per model");
  sub->add_option("--repeats", o->repeats, "Load each model this many times (fresh processes) and keep the median")
      ->capture_default_str();
  sub->add_flag("--child", o->child, "Internal")->group("");
  sub->callback([o, &exitCode] {
    if (o->child) {
      runChild(*o);
    } else {
      exitCode = runParent(*o);
    }
  });
}

}  // namespace sb::bench
