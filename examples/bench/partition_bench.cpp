// sortboth-bench partition: sort-first partitioners over an orbit camera. Per algorithm
// and n: load imbalance (median, max), overlap factor measured vs predicted (eq. 4.1.6),
// partition time; --json writes one line per (algo, n, frame) with every tile.
#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "common/arguments.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/sortboth.hpp"
#include "sortboth/frame_stats.hpp"
#include "sortboth/partition.hpp"

namespace sb::bench {
namespace {

struct PartitionBenchOptions {
  cli::ModelArguments model;
  std::string algos = "dpbp,static,interleaved,median-cut,mahd";
  std::string counts = "2,4,8,16,32,64";
  std::string size = "1280x960";
  std::string weights;
  uint32_t frames = 20;
  double k = 0.0;
  std::string costFile;
  std::string partitionDevice = "cpu";
  uint32_t coarseLevels = 0;
  uint32_t refineDepth = 2;
  PartitionOptions dpbp;  // feedback passes and cut search
  uint32_t granularity = 4;
  std::string json;
};

std::vector<float> parseWeights(const std::string& text) {
  std::vector<float> out;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, ',');) out.push_back(std::stof(part));
  return out;
}

int run(const PartitionBenchOptions& o) {
  const cli::FrameSize size = cli::parseSize(o.size);
  const Scene scene = cli::loadScene(o.model);
  const double k = o.costFile.empty() ? o.k : loadCostCalibration(o.costFile).k;
  std::optional<VulkanDevice> device;
  std::ofstream json;
  if (!o.json.empty()) {
    json.open(o.json);
    if (!json) throw Error(ErrorCode::Io, "cannot write " + o.json);
  }
  fmt::print("scene: {} triangles, {} groups, {}x{}, k = {}, {} frames\n", scene.triangleCount(), scene.groups.size(),
             size.width, size.height, k, o.frames);
  fmt::print("{:<12} {:>4} {:>10} {:>9} {:>10} {:>9} {:>9} {:>10} {:>9} {:>9}\n", "algo", "n", "imb med %", "imb max %",
             "cost med %", "overlap", "predicted", "ms median", "list KB", "box px");
  std::stringstream algoList(o.algos);
  for (std::string algo; std::getline(algoList, algo, ',');) {
    if ((algo == "dpbp-gpu" || (algo == "dpbp" && o.partitionDevice != "cpu")) && !device) device.emplace();
    auto partitioner = algo == "dpbp"
                           ? makeDpbpPartitioner(parseComputeDevice(o.partitionDevice), device ? &*device : nullptr)
                           : makePartitioner(algo, device ? &*device : nullptr);
    for (uint64_t n : cli::parseCountList(o.counts)) {
      std::vector<double> imbalance, costImbalance, overlap, predicted, ms, bytes, box;
      PartitionRequest request{.frameWidth = size.width, .frameHeight = size.height, .scene = &scene};
      request.capability = o.weights.empty() ? std::vector<float>(n, 1.0f) : parseWeights(o.weights);
      if (request.capability.size() != n) {
        throw Error(ErrorCode::InvalidArgument,
                    fmt::format("--capability has {} values but n = {}", request.capability.size(), n));
      }
      request.options = {.cost = {k},
                         .coarseLevels = o.coarseLevels,
                         .refineDepth = o.refineDepth,
                         .feedbackPasses = o.dpbp.feedbackPasses,
                         .warmStart = o.dpbp.warmStart,
                         .cutSearchMoves = o.dpbp.cutSearchMoves,
                         .cutSearchEscalate = o.dpbp.cutSearchEscalate,
                         .granularity = o.granularity,
                         .subBoxesPerAxis = o.dpbp.subBoxesPerAxis};
      for (uint32_t f = 0; f < o.frames + 1; ++f) {
        const Camera camera = Camera::orbit(scene.bounds, {30.0f + 360.0f * float(f) / float(o.frames), 20.0f, 1.0f},
                                            float(size.width) / float(size.height));
        request.camera = &camera;
        const Partition p = partitioner->partition(request);
        if (f == 0) continue;  // warm-up (shader compilation on the GPU path)
        const PartitionMetrics& m = p.metrics;
        imbalance.push_back(m.imbalanceTriangles);
        costImbalance.push_back(m.imbalanceCost);
        overlap.push_back(m.overlapMeasured);
        predicted.push_back(m.overlapPredicted);
        ms.push_back(m.partitionMs);
        bytes.push_back(double(m.listBytes));
        box.push_back(std::sqrt(m.meanBoxWidth * m.meanBoxHeight));
        if (json) {
          nlohmann::json tiles = nlohmann::json::array();
          for (const NodeWork& w : p.nodes) {
            nlohmann::json rects = nlohmann::json::array();
            for (const Rect& r : w.rects) rects.push_back({r.x, r.y, r.width, r.height});
            const Rect& r = w.rects.front();
            tiles.push_back({{"x", r.x},
                             {"y", r.y},
                             {"w", r.width},
                             {"h", r.height},
                             {"rects", rects},
                             {"groups", w.groups.size()},
                             {"triangles", w.triangles},
                             {"cost", w.cost}});
          }
          nlohmann::json line{{"algo", algo},          {"n", n},        {"frame", f - 1}, {"width", size.width},
                              {"height", size.height}, {"tiles", tiles}};
          line.update(nlohmann::json::parse(partitionMetricsJson(m)));  // the names every tool writes
          json << line.dump() << "\n";
        }
      }
      fmt::print("{:<12} {:>4} {:>10.2f} {:>9.2f} {:>10.2f} {:>9.3f} {:>9.3f} {:>10.3f} {:>9.1f} {:>9.1f}\n", algo, n,
                 100 * median(imbalance), 100 * *std::max_element(imbalance.begin(), imbalance.end()),
                 100 * median(costImbalance), median(overlap), median(predicted), median(ms), median(bytes) / 1024.0,
                 median(box));
    }
  }
  return 0;
}

}  // namespace

void addPartitionBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<PartitionBenchOptions>();
  CLI::App* sub =
      app.add_subcommand("partition", "Sort-first partitioners: imbalance, overlap measured vs predicted, time");
  cli::addModelOptions(*sub, o->model);
  sub->add_option("--algo", o->algos, "Algorithms: dpbp,dpbp-gpu,static,interleaved,median-cut,mahd")
      ->capture_default_str();
  sub->add_option("--n", o->counts, "Node counts, comma separated")->capture_default_str();
  sub->add_option("--size", o->size, "Frame size WxH")->capture_default_str();
  sub->add_option("--capability,--weights", o->weights, "Node capabilities a,b,... (one per node; needs a single --n)");
  sub->add_option("--frames", o->frames, "Orbit frames")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--cost-k", o->k, "Cost = triangles + k * pixels")->capture_default_str();
  sub->add_option("--partition-device", o->partitionDevice,
                  "Where --algo dpbp runs: auto (time both, keep the faster), cpu, gpu")
      ->capture_default_str();
  sub->add_option("--cost-file", o->costFile, "Take k from a calibration written by `sortboth-bench calibrate`");
  sub->add_option("--coarse-levels", o->coarseLevels, "Start from tree nodes this many levels above the groups")
      ->capture_default_str();
  sub->add_option("--refine-depth", o->refineDepth, "DPBP: refine coarse units crossing a cut this deep")
      ->capture_default_str();
  sub->add_option("--feedback-passes", o->dpbp.feedbackPasses,
                  "DPBP: feedback passes after the first (0 = the dissertation's single pass)")
      ->capture_default_str();
  sub->add_option("--cut-search-moves", o->dpbp.cutSearchMoves,
                  "DPBP: cut-search moves per node after the passes (0 = off)")
      ->capture_default_str();
  sub->add_flag(
      "--cut-search-escalate,!--no-cut-search-escalate", o->dpbp.cutSearchEscalate,
      "DPBP: when the cut search is stuck, also move cuts of larger subtrees (default; slower, better at high n)");
  sub->add_flag(
      "--warm-start", o->dpbp.warmStart,
      "DPBP: start each frame from the split ratios the previous frame's loads called for (the viewer's client does)");
  sub->add_option("--pieces", o->dpbp.subBoxesPerAxis,
                  "Cut every group's screen box into P x P pieces sharing its weight (the viewer's client: 4)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  sub->add_option("--granularity", o->granularity, "interleaved: tiles per node")->capture_default_str();
  sub->add_option("--json", o->json, "One JSON line per (algo, n, frame)");
  sub->callback([o, &exitCode] { exitCode = run(*o); });
}

}  // namespace sb::bench
