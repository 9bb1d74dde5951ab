// sortboth-bench plan: the analytical model (eqs. 6.3.4 / 6.3.5) calibrated on the
// virtual cluster, T(K) for every K | N from the model and from the virtual cluster,
// and the planner's choice against the best layout the virtual cluster finds.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "bench/benches.hpp"
#include "bench/virtual_runs.hpp"
#include "sortboth/error.hpp"

namespace sb::bench {
namespace {

struct PlanOptions {
  VirtualOptions v;
  uint32_t nodes = 32;
  std::string save;
  std::string calibration;
  bool modelOnly = false;
  double nodeMemoryMb = 0;       // 0: no budget
  double processOverheadMb = 0;  // what a render process holds besides its scene
};

// The frame as if the machine had run at the speed it had when `reference` ms was the
// single-node render: this machine's speed drifts between the runs of one plan, so
// each frame's measured work is scaled by reference / the render timed next to it. (Its
// network part is scaled too; it is small in the server time wherever the error matters.)
VirtualFrame atReferenceSpeed(VirtualFrame f, double reference) {
  if (!(f.referenceMs > 0) || !(reference > 0)) return f;
  const double scale = reference / f.referenceMs;
  for (double& ms : f.nodeRenderMs) ms *= scale;
  for (double& ms : f.nodeCompositeMs) ms *= scale;
  f.renderMsMax *= scale;
  f.serverMs *= scale;
  f.compositeMsMax *= scale;
  f.referenceMs = reference;
  return f;
}

using FramesPerK = std::map<uint32_t, std::vector<VirtualFrame>>;

// --node-memory: the budget, the model's and metadata's bytes and the owners' imbalance.
NodeMemory planMemory(const PlanOptions& o, const VirtualBench& bench) {
  NodeMemory memory;
  if (o.nodeMemoryMb <= 0) return memory;
  memory = nodeMemoryOf(bench.scene());
  memory.overheadBytes = uint64_t(o.processOverheadMb * 1e6);
  memory.budgetBytes = uint64_t(o.nodeMemoryMb * 1e6);
  memory.ownerImbalance = [&bench, n = o.nodes](uint32_t k) {
    return ownerImbalance(bench.scene(), k, n, bench.cameras(), bench.width(), bench.height());
  };
  return memory;
}

// The virtual cluster runs each feasible layout as it would run, and sort-first also where
// the budget rules it out: it calibrates the render terms.
FramesPerK runLayouts(const PlanOptions& o, VirtualBench& bench, const LayoutPlan& shape) {
  FramesPerK frames;
  if (o.modelOnly) return frames;
  const uint32_t n = o.nodes;
  for (size_t i = 0; i < shape.options.size(); ++i) {
    const LayoutPlan::Option& option = shape.options[i];
    const uint32_t k = option.clusters;
    if (!option.infeasible.empty() && k != n) continue;
    showProgress(fmt::format("plan: virtual cluster K={}, {}, {} data", k, pipelineModeName(option.mode),
                             dataPlacementName(option.data)),
                 i, shape.options.size());
    frames[k] = bench.run(option.mode, ClusterLayout::parse(fmt::format("{}x{}", k, n / k)), {}, 0, 0, option.data);
  }
  showProgress("plan: virtual cluster done", shape.options.size(), shape.options.size());
  return frames;
}

// --calibration, else a fit on sort-last (K = 1), K = 2 and sort-first (K = N) only (the
// layouts in between are then predictions, not fits), else (--model-only) the built-in.
PerformanceModel planModel(const PlanOptions& o, FramesPerK& frames, const LayoutPlan& shape, double reference,
                           uint32_t w, uint32_t h) {
  if (!o.calibration.empty()) return loadPerformanceModel(o.calibration);
  if (o.modelOnly) return defaultLavapipeModel();
  std::map<uint32_t, PipelineMode> modes;
  for (const LayoutPlan::Option& option : shape.options) modes[option.clusters] = option.mode;
  std::vector<ModelSample> samples;
  for (uint32_t k : {1u, 2u, o.nodes})
    if (frames.count(k))
      for (const VirtualFrame& f : frames[k]) samples.push_back({modes.at(k), atReferenceSpeed(f, reference)});
  return fitPerformanceModel(samples, w, h);
}

void printModel(const PerformanceModel& model, const NetworkModel& network, double reference) {
  fmt::print(
      "model: t0 {:.2f} ms, DC {:.0f} triangles/ms, e {:.2f}, kP {:.2e} ms/pixel, C {:.0f} pixels/ms, w {:.1f} px, z "
      "{:.3f}, "
      "beta {:.2f} (slabs {:.2f}), sigma {:.2f}, tau {:.2f} ms; network {}; times at the speed of a {:.1f} ms "
      "single-node render\n",
      model.fixedMs, 1.0 / model.msPerTriangle,
      model.msPerExtraTriangle > 0 ? model.msPerExtraTriangle / model.msPerTriangle : 1.0, model.msPerTilePixel,
      model.pixelsPerMs, model.boxEdgePixels, model.slabOverlap, model.renderImbalance, model.slabImbalance,
      model.byteFraction, model.perPeerMs, network.name, reference);
}

// The virtual cluster's median server time per feasible K on this network (re-timed once each).
std::map<uint32_t, double> virtualServerMs(FramesPerK& frames, const LayoutPlan& planned, const NetworkModel& network,
                                           double reference) {
  for (const LayoutPlan::Option& option : planned.options)
    if (!option.infeasible.empty()) frames.erase(option.clusters);  // ran for calibration only
  std::map<uint32_t, double> virtualMs;
  for (auto& [k, kFrames] : frames) {
    std::vector<double> server;
    for (VirtualFrame& f : kFrames) {
      f.retime(network);
      server.push_back(atReferenceSpeed(f, reference).serverMs);
    }
    virtualMs[k] = median(server);
  }
  return virtualMs;
}

// One row and one JSON line per K: the model's and the virtual cluster's server time.
void printPlanTable(const LayoutPlan& planned, const std::map<uint32_t, double>& virtualMs, const NetworkModel& network,
                    uint32_t n, uint32_t w, uint32_t h, uint64_t triangles, JsonLines& out) {
  fmt::print("{:>4} {:>8} {:<16} {:<12} {:>8} {:>12} {:>14} {:>8}   (MODELLED; N = {}, {}x{}, {} triangles)\n", "K",
             "layout", "mode", "data", "node MB", "model ms", "virtual ms", "error", n, w, h, triangles);
  for (const LayoutPlan::Option& option : planned.options) {
    const uint32_t k = option.clusters;
    const double measured = virtualMs.count(k) ? virtualMs.at(k) : std::nan("");
    fmt::print("{:>4} {:>8} {:<16} {:<12} {:>8.0f} {:>12.2f} {:>14.2f} {:>7.1f}%{}\n", k,
               fmt::format("{}x{}", k, n / k), pipelineModeName(option.mode), dataPlacementName(option.data),
               double(option.nodeBytes) / 1e6, option.serverMs, measured, 100 * (option.serverMs - measured) / measured,
               option.infeasible.empty() ? "" : "  ruled out: " + option.infeasible);
    out.write(nlohmann::json{
        {"experiment", "plan"},
        {"nodes", n},
        {"clusters", k},
        {"mode", pipelineModeName(option.mode)},
        {"data", dataPlacementName(option.data)},
        {"node_bytes", option.nodeBytes},
        {"feasible", option.infeasible.empty()},
        {"model_ms", std::isnan(option.serverMs) ? nlohmann::json() : nlohmann::json(option.serverMs)},
        {"virtual_ms", std::isnan(measured) ? nlohmann::json() : nlohmann::json(measured)},
        {"network", network.name},
        {"triangles", triangles},
        {"size", fmt::format("{}x{}", w, h)},
        {"modelled",
         true}}.dump());
  }
}

void printPlannerLine(const LayoutPlan& planned, const std::map<uint32_t, double>& virtualMs, uint32_t n,
                      bool inBudget) {
  fmt::print("planner: {} ({} clusters of {}, {}, {} data)", planned.layout().text(), planned.bestClusters,
             n / planned.bestClusters, pipelineModeName(planned.best().mode), dataPlacementName(planned.best().data));
  if (!virtualMs.empty()) {
    const auto best = std::min_element(virtualMs.begin(), virtualMs.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    fmt::print("; virtual cluster's best{}: {}x{} ({:.2f} ms); planner's layout is {:.1f}% slower",
               inBudget ? " in the budget" : "", best->first, n / best->first, best->second,
               100 * (virtualMs.at(planned.bestClusters) / best->second - 1));
  }
  fmt::print("\n");
}

int plan(const PlanOptions& o) {
  const std::vector<NetworkModel> presets = networks(o.v);
  if (presets.size() != 1)
    throw Error(ErrorCode::InvalidArgument,
                "plan takes one --network, not '" + o.v.network + "' (run plan once per network)");
  const NetworkModel& network = presets.front();
  VirtualBench bench(o.v);
  JsonLines out(o.v.json);
  const uint32_t n = o.nodes, w = bench.width(), h = bench.height();
  const uint64_t triangles = bench.scene().triangleCount();
  const NodeMemory memory = planMemory(o, bench);
  // Each K's mode and placement in the budget (they do not depend on the model's constants).
  const LayoutPlan shape = planLayout(defaultLavapipeModel(), n, w, h, triangles, network, memory);
  FramesPerK frames = runLayouts(o, bench, shape);
  std::vector<double> references;
  for (const auto& [k, kFrames] : frames)
    for (const VirtualFrame& f : kFrames)
      if (f.referenceMs > 0) references.push_back(f.referenceMs);
  const double reference = references.empty() ? 0 : median(references);
  const PerformanceModel model = planModel(o, frames, shape, reference, w, h);
  if (!o.save.empty()) savePerformanceModel(o.save, model);
  printModel(model, network, reference);
  const LayoutPlan planned = planLayout(model, n, w, h, triangles, network, memory);
  if (memory.budgetBytes > 0) {
    fmt::print(
        "memory: model {:.0f} MB (scene + device buffers), metadata {:.1f} MB, process overhead {:.0f} MB, budget "
        "{:.0f} MB per node\n",
        double(memory.modelBytes) / 1e6, double(memory.metadataBytes) / 1e6, o.processOverheadMb, o.nodeMemoryMb);
  }
  const std::map<uint32_t, double> virtualMs = virtualServerMs(frames, planned, network, reference);
  printPlanTable(planned, virtualMs, network, n, w, h, triangles, out);
  printPlannerLine(planned, virtualMs, n, memory.budgetBytes > 0);
  return 0;
}

}  // namespace

void addPlanBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<PlanOptions>();
  auto* c = app.add_subcommand("plan",
                               "Performance model and layout planner: T(K) for every K | N, model vs virtual cluster");
  addVirtualOptions(*c, o->v);
  c->add_option("--nodes", o->nodes, "Render nodes N")->capture_default_str()->check(CLI::Range(1, 256));
  c->add_option("--save", o->save, "Write the calibrated model (JSON) for --layout auto");
  c->add_option("--calibration", o->calibration, "Use this model instead of calibrating");
  c->add_flag("--model-only", o->modelOnly,
              "Skip the virtual cluster (uses --calibration or the built-in lavapipe model)");
  c->add_option(
       "--node-memory", o->nodeMemoryMb,
       "Memory budget per node (MB): a layout whose nodes cannot hold the model replicated runs its depth mode with "
       "distributed data (1/n per node), or is ruled out")
      ->check(CLI::PositiveNumber);
  c->add_option("--process-overhead", o->processOverheadMb,
                "With --node-memory: MB a render process holds besides its scene (driver, frame targets; measured by "
                "scripts/bench-distributed)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->callback([o, &exitCode] { exitCode = plan(*o); });
}

}  // namespace sb::bench
