// sortboth-bench simulate: the dissertation's experiments on the virtual cluster (every
// number MODELLED: real partitioning, rendering and compositing, simulated network).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <nlohmann/json.hpp>

#include "bench/benches.hpp"
#include "bench/virtual_runs.hpp"
#include "common/arguments.hpp"
#include "common/cli_main.hpp"
#include "sortboth/error.hpp"
#include "sortboth/frame_stats.hpp"
#include "sortboth/partition.hpp"

namespace sb::bench {
namespace {

struct SimulateOptions {
  VirtualOptions v;
  std::string nodes = "4,8,16,32,64";
  std::string sizes = "640x480,800x600,1024x768,1280x960";
  std::string capabilities = "1,1,2,4";
  std::string mode = "sort-both";
  std::string layout = "2x2";
};

// Table 6.1 of the dissertation (speedups at 1280x960), for the closest model.
const std::map<uint64_t, std::map<uint32_t, std::array<double, 3>>> kTable61{
    {681160, {{16, {10.7, 9.2, 12.8}}, {32, {15.9, 11.6, 23.3}}, {64, {23.6, 12.7, 39.1}}}},
    {1453290, {{16, {11.2, 7.8, 14.8}}, {32, {16.7, 9.7, 27.6}}, {64, {24.3, 11.0, 43.2}}}}};

const std::map<uint32_t, std::array<double, 3>>* dissertationRow(uint64_t triangles) {
  for (const auto& [t, rows] : kTable61)
    if (std::abs(double(triangles) - double(t)) < 0.1 * double(t)) return &rows;
  return nullptr;
}

// Speedups per frame against the reference render timed next to it (VirtualFrame::referenceMs,
// else singleMs), then the median: the machine's speed drifts by 20-40 % over minutes.
nlohmann::json frameJson(PipelineMode mode, const ClusterLayout& layout, const std::vector<VirtualFrame>& frames,
                         double singleMs) {
  auto reference = [singleMs](const VirtualFrame& f) { return f.referenceMs > 0 ? f.referenceMs : singleMs; };
  const double server = medianOf(frames, [](const VirtualFrame& f) { return f.serverMs; });
  const double render = medianOf(frames, [](const VirtualFrame& f) { return f.renderMsMax; });
  return {{"mode", pipelineModeName(mode)},
          {"nodes", layout.nodes()},
          {"clusters", layout.clusters()},
          {"layout", layout.text()},
          {"network", frames[0].network.name},
          {"speedup", medianOf(frames, [&](const VirtualFrame& f) { return reference(f) / f.serverMs; })},
          {"speedup_end_to_end", medianOf(frames, [&](const VirtualFrame& f) { return reference(f) / f.frameMs; })},
          {"server_ms", server},
          {"frame_ms", medianOf(frames, [](const VirtualFrame& f) { return f.frameMs; })},
          // Back-to-back frames at pipeline depth 1 and 2: throughput and latency, end to end.
          {"fps_end_to_end", medianOf(frames, [](const VirtualFrame& f) { return f.depth1.fps(); })},
          {"latency_ms", medianOf(frames, [](const VirtualFrame& f) { return f.depth1.latencyMs; })},
          {"fps_end_to_end_depth2", medianOf(frames, [](const VirtualFrame& f) { return f.depth2.fps(); })},
          {"latency_ms_depth2", medianOf(frames, [](const VirtualFrame& f) { return f.depth2.latencyMs; })},
          {"bytes_to_display", medianOf(frames, [](const VirtualFrame& f) { return f.bytesToDisplay; })},
          {"client_ms", medianOf(frames, [](const VirtualFrame& f) { return f.clientMs; })},
          {"render_ms_max", render},
          {"redistribution_ms", server - render},
          {"composite_cpu_ms_max", medianOf(frames, [](const VirtualFrame& f) { return f.compositeMsMax; })},
          {"bytes_intra", medianOf(frames, [](const VirtualFrame& f) { return f.bytesIntra; })},
          {"bytes_inter", medianOf(frames, [](const VirtualFrame& f) { return f.bytesInter; })},
          {"pixel_bytes", medianOf(frames, [](const VirtualFrame& f) { return f.pixelBytes(); })},
          {"imbalance_render", medianOf(frames, [](const VirtualFrame& f) { return f.imbalanceRenderTime; })},
          {"imbalance_cost", medianOf(frames, [](const VirtualFrame& f) { return f.partition.imbalanceCost; })},
          {"overlap", medianOf(frames, [](const VirtualFrame& f) { return f.partition.overlapMeasured; })},
          // What the nodes really drew (after culling) and rendered in all: the work the layout costs.
          {"triangles_drawn", medianOf(frames,
                                       [](const VirtualFrame& f) {
                                         return std::accumulate(f.nodeTriangles.begin(), f.nodeTriangles.end(), 0.0);
                                       })},
          {"render_ms_sum", medianOf(frames,
                                     [](const VirtualFrame& f) {
                                       return std::accumulate(f.nodeRenderMs.begin(), f.nodeRenderMs.end(), 0.0);
                                     })},
          {"single_node_ms", medianOf(frames, reference)},
          {"frames", frames.size()},
          {"modelled", true}};
}

void printRow(const nlohmann::json& j) {
  fmt::print(
      "{:<8} {:<16} {:>5} {:>8} {:>8.1f} {:>10.2f} {:>10.2f} {:>10.2f} {:>10.2f} {:>9.2f} {:>9.2f} {:>7.1f} {:>7.1f} "
      "{:>8.1f}\n",
      j["network"].get<std::string>(), j["mode"].get<std::string>(), j["nodes"].get<uint32_t>(),
      j["layout"].get<std::string>(), j["speedup"].get<double>(), j["server_ms"].get<double>(),
      j["render_ms_max"].get<double>(), j["redistribution_ms"].get<double>(), j["frame_ms"].get<double>(),
      j["bytes_intra"].get<double>() / 1e6, j["pixel_bytes"].get<double>() / 1e6, j["fps_end_to_end"].get<double>(),
      j["fps_end_to_end_depth2"].get<double>(), j["latency_ms_depth2"].get<double>());
}

void printHeader() {
  fmt::print(
      "{:<8} {:<16} {:>5} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9} {:>7} {:>7} {:>8}   (all MODELLED)\n",
      "network", "mode", "nodes", "layout", "speedup", "server ms", "render ms", "redist ms", "frame ms", "MB intra",
      "MB pixels", "fps d1", "fps d2", "lat d2");
}

struct Config {
  PipelineMode mode;
  ClusterLayout layout;
};

// Runs configs once each and reports them on every network.
std::vector<nlohmann::json> runConfigs(VirtualBench& bench, const VirtualOptions& o, const std::vector<Config>& configs,
                                       JsonLines& out, const std::string& experiment, uint32_t w = 0, uint32_t h = 0,
                                       const std::vector<float>& capability = {}) {
  const double single = median(bench.singleNodeMs());
  std::vector<nlohmann::json> rows;
  size_t done = 0;
  for (const Config& c : configs) {
    showProgress(fmt::format("{} {} {} {}", experiment, pipelineModeName(c.mode), c.layout.text(),
                             w ? fmt::format("{}x{}", w, h) : ""),
                 done++, configs.size());
    const std::vector<VirtualFrame> frames = bench.run(
        c.mode, c.layout,
        capability.empty() ? capability : std::vector<float>(capability.begin(), capability.begin() + c.layout.nodes()),
        w, h);
    for (const NetworkModel& net : networks(o)) {
      std::vector<VirtualFrame> timed;
      for (const VirtualFrame& f : frames) timed.push_back(f.timedOn(net));
      nlohmann::json j = frameJson(c.mode, c.layout, timed, single);
      j["experiment"] = experiment;
      j["triangles"] = bench.scene().triangleCount();
      j["size"] = fmt::format("{}x{}", w ? w : bench.width(), h ? h : bench.height());
      rows.push_back(j);
      out.write(j.dump());
    }
  }
  showProgress(experiment + " done", configs.size(), configs.size());
  return rows;
}

std::vector<Config> modesFor(uint32_t n, bool depthBaselines = false) {
  std::vector<Config> c{{PipelineMode::SortFirst, ClusterLayout::parse(fmt::format("{}x1", n))},
                        {PipelineMode::SortLast, ClusterLayout::parse(fmt::format("1x{}", n))}};
  if (depthBaselines) c.push_back({PipelineMode::SortLastDepth, ClusterLayout::parse(fmt::format("1x{}", n))});
  for (uint32_t k : divisors(n)) {
    if (k == 1 || k == n) continue;
    c.push_back({PipelineMode::SortBoth, ClusterLayout::parse(fmt::format("{}x{}", k, n / k))});
    if (depthBaselines)
      c.push_back({PipelineMode::SortBothDepth, ClusterLayout::parse(fmt::format("{}x{}", k, n / k))});
  }
  return c;
}

int speedup(const SimulateOptions& o) {
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  std::vector<Config> configs;
  for (uint64_t n : cli::parseCountList(o.nodes)) {
    if (n > 256) throw Error(ErrorCode::InvalidArgument, "--nodes: at most 256 virtual nodes");
    for (const Config& c : modesFor(uint32_t(n))) configs.push_back(c);
  }
  const std::vector<nlohmann::json> rows = runConfigs(bench, o.v, configs, out, "speedup");
  fmt::print("single-node render (measured, median of {} frames): {:.1f} ms\n", bench.cameras().size(),
             median(bench.singleNodeMs()));
  printHeader();
  for (const auto& j : rows) printRow(j);
  // The summary: Table 6.1 (speedup = single-node render / server time).
  const auto* paper = dissertationRow(bench.scene().triangleCount());
  fmt::print("\nTable 6.1 form, speedup over server time (MODELLED){}:\n", paper ? "; dissertation in brackets" : "");
  fmt::print("{:<8} {:>5} {:>14} {:>14} {:>22} {:>10}\n", "network", "nodes", "sort-first", "sort-last",
             "sort-both (best K)", "fastest");
  std::map<std::pair<std::string, uint32_t>, std::array<nlohmann::json, 3>> best;
  for (const auto& j : rows) {
    auto& b = best[{j["network"], j["nodes"]}];
    const std::string mode = j["mode"];
    const int i = mode == "sort-first" ? 0 : mode == "sort-last" ? 1 : 2;
    if (b[size_t(i)].is_null() || j["speedup"].get<double>() > b[size_t(i)]["speedup"].get<double>()) b[size_t(i)] = j;
  }
  for (const auto& [key, b] : best) {
    auto cell = [&](int i) {
      if (b[size_t(i)].is_null()) return std::string("-");
      std::string s = fmt::format("{:.1f}", b[size_t(i)]["speedup"].get<double>());
      if (i == 2) s += fmt::format(" (K={})", b[2]["clusters"].get<uint32_t>());
      if (paper && paper->count(key.second)) s += fmt::format(" [{:.1f}]", paper->at(key.second)[size_t(i)]);
      return s;
    };
    int fastest = 0;
    for (int i = 1; i < 3; ++i)
      if (!b[size_t(i)].is_null() &&
          (b[size_t(fastest)].is_null() || b[size_t(i)]["speedup"] > b[size_t(fastest)]["speedup"]))
        fastest = i;
    fmt::print("{:<8} {:>5} {:>14} {:>14} {:>22} {:>10}\n", key.first, key.second, cell(0), cell(1), cell(2),
               std::array{"sort-first", "sort-last", "sort-both"}[size_t(fastest)]);
  }
  return 0;
}

int layouts(const SimulateOptions& o) {
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  const auto nodes = cli::parseCountList(o.nodes);
  if (nodes.size() != 1) throw Error(ErrorCode::InvalidArgument, "simulate layouts takes one --nodes value");
  const std::vector<nlohmann::json> rows = runConfigs(bench, o.v, modesFor(uint32_t(nodes[0]), true), out, "layouts");
  printHeader();
  for (const auto& j : rows) printRow(j);
  auto megabytes = [&](const char* mode) {
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const nlohmann::json& j) { return j["mode"] == mode; });
    return (*row)["pixel_bytes"].get<double>() / 1e6;
  };
  fmt::print(
      "\nBytes per frame, dissertation accounting (every layer leaves its node once): sort-first {:.1f} MB, "
      "sort-last-depth {:.1f} MB, sort-both and sort-both-depth per K above (dissertation, 32 nodes 1024x768: "
      "3.1 / 200 / 25 (depth) / 12.5 (ILCA) MB)\n",
      megabytes("sort-first"), megabytes("sort-last-depth"));
  return 0;
}

int compositing(const SimulateOptions& o, bool acrossK) {
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  const auto nodes = cli::parseCountList(o.nodes);
  if (nodes.size() != 1) throw Error(ErrorCode::InvalidArgument, "this experiment takes one --nodes value");
  const uint32_t n = uint32_t(nodes[0]);
  std::vector<nlohmann::json> rows;
  for (const std::string& sizeText : CLI::detail::split(o.sizes, ',')) {
    const cli::FrameSize size = cli::parseSize(sizeText);
    std::vector<Config> configs;
    if (acrossK) {
      for (uint32_t k : divisors(n))
        if (k > 1 && k < n)
          configs.push_back({PipelineMode::SortBoth, ClusterLayout::parse(fmt::format("{}x{}", k, n / k))});
    } else {
      configs = {{PipelineMode::SortLast, ClusterLayout::parse(fmt::format("1x{}", n))},
                 {PipelineMode::SortLastDepth, ClusterLayout::parse(fmt::format("1x{}", n))}};
    }
    for (auto& j :
         runConfigs(bench, o.v, configs, out, acrossK ? "redistribution" : "compositing", size.width, size.height))
      rows.push_back(j);
  }
  fmt::print("{:<8} {:<16} {:>10} {:>8} {:>12} {:>14} {:>10}   (MODELLED)\n", "network", "mode", "size", "layout",
             "redist ms", "composite cpu", "MB pixels");
  for (const auto& j : rows) {
    fmt::print("{:<8} {:<16} {:>10} {:>8} {:>12.2f} {:>14.2f} {:>10.2f}\n", j["network"].get<std::string>(),
               j["mode"].get<std::string>(), j["size"].get<std::string>(), j["layout"].get<std::string>(),
               j["redistribution_ms"].get<double>(), j["composite_cpu_ms_max"].get<double>(),
               j["pixel_bytes"].get<double>() / 1e6);
  }
  return 0;
}

int heterogeneous(const SimulateOptions& o) {
  const std::vector<float> pattern = cli::parseCapabilityList(o.capabilities);  // before the long load
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  std::vector<nlohmann::json> rows;
  for (uint64_t n : cli::parseCountList(o.nodes)) {
    std::vector<float> capability(n);
    for (size_t j = 0; j < n; ++j) capability[j] = pattern[j % pattern.size()];
    std::vector<Config> configs{{PipelineMode::SortFirst, ClusterLayout::parse(fmt::format("{}x1", n))},
                                {PipelineMode::SortLast, ClusterLayout::parse(fmt::format("1x{}", n))}};
    if (n >= 4) configs.push_back({PipelineMode::SortBoth, ClusterLayout::parse(fmt::format("{}x{}", n / 2, 2))});
    for (auto& j : runConfigs(bench, o.v, configs, out, "heterogeneous", 0, 0, capability)) rows.push_back(j);
  }
  fmt::print(
      "capabilities cycle {}, cost k = {}; imbalance = (max - min) * J / sum over the J tiles of estimated cost / "
      "capacity "
      "(DPBP's), and over the N nodes of render time / capability (MODELLED)\n",
      o.capabilities, o.v.costK);
  fmt::print("{:<8} {:<12} {:>6} {:>8} {:>16} {:>16}\n", "network", "mode", "nodes", "layout", "imbalance cost",
             "imbalance time");
  for (const auto& j : rows)
    if (j["network"] == networks(o.v)[0].name)
      fmt::print("{:<8} {:<12} {:>6} {:>8} {:>15.1f}% {:>15.1f}%\n", j["network"].get<std::string>(),
                 j["mode"].get<std::string>(), j["nodes"].get<uint32_t>(), j["layout"].get<std::string>(),
                 100 * j["imbalance_cost"].get<double>(), 100 * j["imbalance_render"].get<double>());
  return 0;
}

// Partition-only experiments: no rendering, so many frames are cheap.
int partitionOverFrames(const SimulateOptions& o, bool overlap) {
  const VirtualOptions& v = o.v;
  const cli::FrameSize size = cli::parseSize(v.size);
  const Scene scene = cli::loadScene(v.model);
  JsonLines out(v.json);
  auto dpbp = makePartitioner("dpbp");
  const std::vector<uint64_t> tiles =
      overlap ? std::vector<uint64_t>{2, 4, 8, 16, 32, 64, 128, 256} : cli::parseCountList(o.nodes);
  fmt::print("{:<6} {:>7} {:>14} {:>14} {:>14}\n", "tiles", "frames", overlap ? "overlap meas." : "imb. median",
             overlap ? "overlap pred." : "imb. max", overlap ? "ratio" : "imb. mean");
  for (uint64_t n : tiles) {
    std::vector<double> a, b;
    for (uint32_t f = 0; f < v.frames; ++f) {
      const Camera camera = Camera::orbit(scene.bounds, {360.0f * float(f) / float(v.frames), 20.0f, 0.9f},
                                          float(size.width) / float(size.height));
      const Partition p = dpbp->partition({.frameWidth = size.width,
                                           .frameHeight = size.height,
                                           .camera = &camera,
                                           .scene = &scene,
                                           .nodes = uint32_t(n)});
      a.push_back(overlap ? p.metrics.overlapMeasured : p.metrics.imbalanceTriangles);
      b.push_back(p.metrics.overlapPredicted);
      nlohmann::json j{{"experiment", overlap ? "overlap" : "imbalance"},
                       {"tiles", n},
                       {"frame", f},
                       {"triangles", scene.triangleCount()}};
      j.update(nlohmann::json::parse(partitionMetricsJson(p.metrics)));  // the names every tool writes
      out.write(j.dump());
    }
    if (overlap) {
      fmt::print("{:<6} {:>7} {:>14.3f} {:>14.3f} {:>14.2f}\n", n, v.frames, median(a), median(b),
                 median(a) / median(b));
    } else {
      double mean = 0;
      for (double x : a) mean += x / double(a.size());
      fmt::print("{:<6} {:>7} {:>13.1f}% {:>13.1f}% {:>13.1f}%\n", n, v.frames, 100 * median(a),
                 100 * *std::max_element(a.begin(), a.end()), 100 * mean);
    }
  }
  return 0;
}

// One configuration, one JSON line per network on stdout (scripts/check-simulator).
int single(const SimulateOptions& o) {
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  for (const auto& j :
       runConfigs(bench, o.v, {{parsePipelineMode(o.mode), ClusterLayout::parse(o.layout)}}, out, "run"))
    fmt::print("{}\n", j.dump());
  return 0;
}

}  // namespace

void addSimulateBench(CLI::App& app, int& exitCode) {
  auto* simulate =
      app.add_subcommand("simulate", "The dissertation's experiments on the virtual cluster (MODELLED times)");
  simulate->require_subcommand(1);
  auto o = std::make_shared<SimulateOptions>();
  auto add = [&](const char* name, const char* help, std::function<int()> run, bool nodes = true, bool sizes = false) {
    auto* c = simulate->add_subcommand(name, help);
    addVirtualOptions(*c, o->v);
    if (nodes) c->add_option("--nodes", o->nodes, "Virtual node counts (comma list)")->capture_default_str();
    if (sizes) c->add_option("--sizes", o->sizes, "Frame sizes (comma list)")->capture_default_str();
    c->callback([run, &exitCode] { exitCode = run(); });
    return c;
  };
  add("speedup", "Table 6.1: speedup of sort-first, sort-last and sort-both (every K) per node count",
      [o] { return speedup(*o); });
  add("layouts", "Fig. 6.10: server time and bytes per frame for every K at one node count",
      [o] { return layouts(*o); });
  add(
      "compositing", "Figs. 5.18-5.19: ILCA vs depth compositing time vs resolution (sort-last)",
      [o] { return compositing(*o, false); }, true, true);
  add(
      "redistribution", "Figs. 6.8-6.9: pixel redistribution vs resolution and K (sort-both)",
      [o] { return compositing(*o, true); }, true, true);
  add("heterogeneous", "Imbalance of render time / capability with uneven nodes", [o] { return heterogeneous(*o); })
      ->add_option("--capabilities", o->capabilities, "Capability pattern, repeated over the nodes")
      ->capture_default_str();
  auto* one = add(
      "run", "One mode and layout; prints its JSON line per network", [o] { return single(*o); }, false);
  one->add_option("--mode", o->mode, "Pipeline mode")->capture_default_str();
  one->add_option("--layout", o->layout, "KxN or a,b,c")->capture_default_str();
  // Partition only: the network, compositing, rendering and DPBP tuning options do not apply.
  const std::vector<std::string> unused{
      "--network",       "--schedule",   "--sparse",     "--display-compression", "--balanced-strips",
      "--pieces",        "--cost-cells", "--cost-k",     "--render-repeats",      "--render-feedback",
      "--warmup-frames", "--intra-gbps", "--inter-gbps", "--intra-latency-us",    "--inter-latency-us"};
  for (const bool overlap : {false, true}) {
    auto* c = add(overlap ? "overlap" : "imbalance",
                  overlap ? "Fig. 4.11: measured vs predicted overlap factor vs number of tiles (partition only)"
                          : "Fig. 4.9: DPBP load imbalance over the frames of an orbit (partition only)",
                  {}, !overlap);
    c->callback([c, o, overlap, unused, &exitCode] {
      cli::refuseGiven(
          *c, unused,
          "simulate imbalance and overlap only partition (DPBP as in the dissertation: no network, no rendering)");
      exitCode = partitionOverFrames(*o, overlap);
    });
  }
}

}  // namespace sb::bench
