// sortboth-bench render: ms/frame of the per-node renderer over an orbit, per scene,
// triangle count and LP_NUM_THREADS. Lavapipe reads LP_NUM_THREADS when the device is
// created, so each thread count runs in a child process of this same binary.
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "common/arguments.hpp"
#include "sortboth/sortboth.hpp"

namespace sb::bench {
namespace {

struct RenderBenchOptions {
  std::vector<std::string> models;
  std::string scenes = "molecule";
  std::string triangles = "100000,500000,1450000";
  std::string size = "1280x960";
  std::string lpThreads = "0,1,2";
  uint32_t frames = 10;
  uint32_t warmup = 2;
  std::string orders = "grouped";  // grouped (the scene's draw groups) and/or file (one draw, input order)
  std::string json;
  bool child = false;
};

std::vector<std::string> splitNames(const std::string& text) {
  std::vector<std::string> names;
  std::stringstream stream(text);
  for (std::string name; std::getline(stream, name, ',');)
    if (!name.empty()) names.push_back(name);
  return names;
}

// Child: the runs for the LP_NUM_THREADS of this process; one JSON line each on stdout.
void runChild(const RenderBenchOptions& o) {
  const cli::FrameSize size = cli::parseSize(o.size);
  const char* lp = std::getenv("LP_NUM_THREADS");
  VulkanDevice device;
  struct Run {
    std::string name, order;
    std::function<Scene()> build;
  };
  std::vector<Run> scenes;
  for (const std::string& order : splitNames(o.orders)) {
    const uint32_t groupSize = order == "file" ? kOneGroupInFileOrder : kDefaultGroupSize;
    for (const std::string& model : o.models)
      scenes.push_back({model, order, [model, groupSize] { return loadModel(model, {.groupSize = groupSize}); }});
    if (o.models.empty()) {
      for (const std::string& sceneName : splitNames(o.scenes))
        for (uint64_t triangles : cli::parseCountList(o.triangles))
          scenes.push_back({sceneName, order, [sceneName, triangles, groupSize] {
                              return makeBuiltinScene(sceneName, {.triangles = triangles, .groupSize = groupSize});
                            }});
    }
  }
  const uint64_t frameBytes = uint64_t{size.width} * size.height * 4;
  std::vector<uint8_t> copyFrom(frameBytes, 1), copyTo(frameBytes, 2);  // the memcpy that readback is held against
  {
    for (const auto& [sceneName, order, build] : scenes) {
      const Scene scene = build();
      Renderer renderer(device, scene);
      const float aspect = static_cast<float>(size.width) / static_cast<float>(size.height);
      std::vector<double> total, readback, memcpyMs, invocations;
      for (uint32_t f = 0; f < o.warmup + o.frames; ++f) {
        const OrbitView view{30.0f + 360.0f * static_cast<float>(f) / static_cast<float>(o.frames), 20.0f, 1.0f};
        renderer.render(Camera::orbit(scene.bounds, view, aspect),
                        {.frameWidth = size.width, .frameHeight = size.height});
        const auto copyStart = std::chrono::steady_clock::now();
        std::memcpy(copyTo.data(), copyFrom.data(), frameBytes);
        const double copied =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - copyStart).count();
        if (f < o.warmup) continue;  // shaders compile at the first draw
        total.push_back(renderer.lastStats().totalMs);
        readback.push_back(renderer.lastStats().copyMs + renderer.lastStats().readbackMs);  // device copy + memcpy
        memcpyMs.push_back(copied);
        invocations.push_back(double(renderer.lastStats().vertexShaderInvocations));
      }
      const double ms = median(total);
      const nlohmann::json line{{"scene", sceneName},
                                {"order", order},
                                {"vs_invocations", median(invocations)},
                                {"memcpy_ms", median(memcpyMs)},
                                {"triangles", scene.triangleCount()},
                                {"width", size.width},
                                {"height", size.height},
                                {"lp_threads", lp ? std::stoi(lp) : -1},
                                {"ms_median", ms},
                                {"ms_min", *std::min_element(total.begin(), total.end())},
                                {"ms_max", *std::max_element(total.begin(), total.end())},
                                {"readback_ms", median(readback)},
                                {"triangles_per_s", static_cast<double>(scene.triangleCount()) / (ms / 1000.0)}};
      fmt::print("{}\n", line.dump());
      std::fflush(stdout);
    }
  }
}

int runParent(const RenderBenchOptions& o) {
  cli::parseSize(o.size);
  cli::parseCountList(o.triangles);
  for (const std::string& name : splitNames(o.scenes)) makeBuiltinScene(name, {.triangles = 1});  // validates names
  std::string models;
  for (const std::string& m : o.models) models += " " + shellQuote(m);
  std::vector<uint64_t> threadCounts;
  for (const std::string& t : splitNames(o.lpThreads)) threadCounts.push_back(std::stoul(t));
  std::vector<nlohmann::json> rows;
  for (uint64_t threads : threadCounts) {
    fmt::print(stderr, "running LP_NUM_THREADS={} ...\n", threads);
    const auto lines = runChildProcess(
        fmt::format("LP_NUM_THREADS={}", threads),
        fmt::format("render --child --builtin {} --triangles {} --size {} --frames {} --warmup {} --order {}{}",
                    shellQuote(o.scenes), shellQuote(o.triangles), shellQuote(o.size), o.frames, o.warmup,
                    shellQuote(o.orders), models),
        [](const nlohmann::json& r) {
          fmt::print(stderr, "  {} {} triangles: {:.1f} ms\n", r["scene"].get<std::string>(),
                     r["triangles"].get<uint64_t>(), r["ms_median"].get<double>());
        });
    rows.insert(rows.end(), lines.begin(), lines.end());
  }

  fmt::print("{:<24} {:>7} {:>10} {:>11} {:>4} {:>10} {:>9} {:>9} {:>11} {:>9} {:>10} {:>9} {:>10}\n", "scene", "order",
             "triangles", "size", "lp", "ms median", "ms min", "ms max", "readback ms", "readback%", "memcpy ms",
             "Mtri/s", "VS invoc.");
  for (const auto& r : rows) {
    const double ms = r["ms_median"].get<double>();
    fmt::print(
        "{:<24} {:>7} {:>10} {:>11} {:>4} {:>10.1f} {:>9.1f} {:>9.1f} {:>11.2f} {:>8.1f}% {:>10.2f} {:>9.2f} "
        "{:>10.0f}\n",
        std::filesystem::path(r["scene"].get<std::string>()).filename().string(), r["order"].get<std::string>(),
        r["triangles"].get<uint64_t>(), fmt::format("{}x{}", r["width"].get<uint32_t>(), r["height"].get<uint32_t>()),
        r["lp_threads"].get<int>(), ms, r["ms_min"].get<double>(), r["ms_max"].get<double>(),
        r["readback_ms"].get<double>(), 100.0 * r["readback_ms"].get<double>() / ms, r["memcpy_ms"].get<double>(),
        r["triangles_per_s"].get<double>() / 1e6, r["vs_invocations"].get<double>());
  }
  if (!o.json.empty()) {
    std::ofstream file(o.json);
    if (!file) throw Error(ErrorCode::Io, "cannot write " + o.json);
    for (const auto& r : rows) file << r.dump() << "\n";
  }
  return 0;
}

}  // namespace

void addRenderBench(CLI::App& app, int& exitCode) {
  auto options = std::make_shared<RenderBenchOptions>();
  CLI::App* sub =
      app.add_subcommand("render", "Per-node renderer: ms/frame (median over an orbit), triangles/s, readback share");
  sub->add_option("models", options->models, "Model files to render instead of built-in scenes");
  sub->add_option("--builtin", options->scenes, "Built-in scenes, comma separated")->capture_default_str();
  sub->add_option("--triangles", options->triangles, "Triangle counts, comma separated")->capture_default_str();
  sub->add_option("--size", options->size, "Frame size WxH")->capture_default_str();
  sub->add_option("--lp-threads", options->lpThreads, "LP_NUM_THREADS values, comma separated")->capture_default_str();
  sub->add_option("--frames", options->frames, "Timed frames per run")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--warmup", options->warmup, "Untimed frames first (shader compilation)")->capture_default_str();
  sub->add_option("--order", options->orders,
                  "Triangle orders, comma separated: grouped (the draw groups, each in vertex-cache order) and file "
                  "(the input's "
                  "order as one draw: the baseline)")
      ->capture_default_str()
      ->check([](const std::string& text) {
        for (const std::string& order : splitNames(text))
          if (order != "grouped" && order != "file") return "unknown order '" + order + "' (grouped, file)";
        return std::string();
      });
  sub->add_option("--json", options->json, "Write one JSON line per run to this file");
  sub->add_flag("--child", options->child, "Internal: run in this process and print JSON lines")->group("");
  sub->callback([options, &exitCode] {
    if (options->child) {
      runChild(*options);
    } else {
      exitCode = runParent(*options);
    }
  });
}

}  // namespace sb::bench
