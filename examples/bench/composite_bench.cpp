// sortboth-bench composite: compositing schedules on synthetic layers of a given
// coverage, in-process (one thread per rank: on 2 cores, a measure of work and bytes
// more than of a network). Also times the CPU over kernel against memcpy of the same bytes.
#include <fmt/core.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "bench/synthetic_layer.hpp"
#include "common/arguments.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/process_tuning.hpp"
#include "sortboth/vulkan_device.hpp"

namespace sb::bench {
namespace {

struct CompositeBenchOptions {
  std::string schedules = "serial,direct-send,ilca,binary-swap,ring,radix-k";
  std::string modes = "over,depth";
  std::string layers = "2,4,8";
  std::string sizes = "800x600,1280x960";
  double coverage = 0.3;
  bool sparse = false;
  uint32_t repeats = 5;
  std::string json;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string p; std::getline(stream, p, ',');) parts.push_back(p);
  return parts;
}

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One schedule, mode and layer set, timed o.repeats times: one table row (and JSON line).
void timeSchedule(const CompositeBenchOptions& o, const std::string& name, CompositeMode mode,
                  const std::vector<Image>& layers, const std::string& sizeText, std::ofstream& json) {
  const auto n = static_cast<int>(layers.size());
  const char* modeName = mode == CompositeMode::Depth ? "depth" : "over";
  std::vector<double> ms;
  uint64_t total = 0, busiest = 0;
  for (uint32_t r = 0; r < o.repeats; ++r) {
    LinkCounters counters(n);
    const double start = nowMs();
    runInProcess(
        n,
        [&](Transport& t) {
          makeSchedule(name)->run(
              t, {.layer = &layers[size_t(t.rank())], .mode = mode, .gatherRank = 0, .sparse = o.sparse});
        },
        &counters);
    ms.push_back(nowMs() - start);
    total = counters.total();
    busiest = 0;
    for (int k = 0; k < n; ++k) busiest = std::max(busiest, counters.sentBy(k));
  }
  fmt::print("{:<12} {:<6} {:>6} {:>10} {:>10.2f} {:>10.2f} {:>12.2f}\n", name, modeName, n, sizeText, median(ms),
             total / 1e6, busiest / 1e6);
  if (json) {
    json << nlohmann::json{{"schedule", name},
                           {"mode", modeName},
                           {"layers", n},
                           {"width", layers[0].width()},
                           {"height", layers[0].height()},
                           {"sparse", o.sparse},
                           {"ms", median(ms)},
                           {"bytes_total", total},
                           {"bytes_max_rank", busiest}}
                .dump()
         << "\n";
  }
}

// The over kernel against the memory floor: 8 layers of 1280x960 RGBA8, opaque, at alpha
// 128 (premultiplied: every pixel takes the full arithmetic), and in GLSL on the device.
int timeOverKernel(const CompositeBenchOptions& o) {
  std::vector<Image> eight;
  for (uint32_t i = 0; i < 8; ++i) eight.push_back(syntheticLayer(1280, 960, i, 1.0));
  for (Image& layer : eight) layer.clearDepth();
  std::vector<double> over, copy;
  // Distinct destinations: a copy that streams through memory like the kernel does.
  std::vector<std::vector<uint8_t>> targets(8, std::vector<uint8_t>(eight[0].bytes().size(), 1));
  for (uint32_t r = 0; r < o.repeats; ++r) {
    double start = nowMs();
    const Image out = compositeBackToFront(eight);
    over.push_back(nowMs() - start);
    start = nowMs();
    for (size_t i = 0; i < eight.size(); ++i)
      std::memcpy(targets[i].data(), eight[i].bytes().data(), targets[i].size());
    copy.push_back(nowMs() - start);
    if (out.width() == 0) return 1;
  }
  fmt::print(
      "over kernel (one-pass C++), 8 x 1280x960 RGBA8 opaque layers: {:.2f} ms; memcpy of the same 39 MB {:.2f} ms; "
      "ratio {:.2f}\n",
      median(over), median(copy), median(over) / median(copy));
  for (Image& layer : eight)
    for (uint64_t i = 0; i < layer.pixelCount(); ++i) {
      uint8_t* p = layer.bytes().data() + 4 * i;
      for (int c = 0; c < 3; ++c) p[c] = uint8_t(p[c] / 2);
      p[3] = 128;
    }
  std::vector<double> translucent;
  for (uint32_t r = 0; r < o.repeats; ++r) {
    const double start = nowMs();
    const Image out = compositeBackToFront(eight);
    translucent.push_back(nowMs() - start);
    if (out.width() == 0) return 1;
  }
  fmt::print("over kernel, the same layers at alpha 128: {:.2f} ms; ratio to memcpy {:.2f}\n", median(translucent),
             median(translucent) / median(copy));
  VulkanDevice device;
  GpuLayerCompositor gpu(device);
  std::vector<double> kernel;
  for (uint32_t r = 0; r < o.repeats + 1; ++r) {
    gpu.composite(eight, CompositeMode::Over);
    if (r > 0) kernel.push_back(gpu.lastKernelMs());  // the first dispatch compiles the shader
  }
  fmt::print("over kernel (GLSL on {}), same layers: {:.2f} ms device time; ratio to memcpy {:.2f}\n",
             device.deviceName(), median(kernel), median(kernel) / median(copy));
  return 0;
}

int run(const CompositeBenchOptions& o) {
  keepFreedMemoryMapped();  // as a rendering rank would (its VulkanDevice does this)
  const std::vector<CompositeMode> modes = cli::parseCompositeModes(o.modes);  // bad input fails before any work
  std::ofstream json;
  if (!o.json.empty()) json.open(o.json);
  fmt::print("{:<12} {:<6} {:>6} {:>10} {:>10} {:>10} {:>12}\n", "schedule", "mode", "layers", "size", "ms median",
             "MB total", "MB max rank");
  for (const std::string& sizeText : split(o.sizes)) {
    const cli::FrameSize size = cli::parseSize(sizeText);
    for (uint64_t n : cli::parseCountList(o.layers)) {
      std::vector<Image> layers;
      for (uint32_t i = 0; i < n; ++i) layers.push_back(syntheticLayer(size.width, size.height, i, o.coverage));
      for (const CompositeMode mode : modes)
        for (const std::string& name : split(o.schedules)) timeSchedule(o, name, mode, layers, sizeText, json);
    }
  }
  return timeOverKernel(o);
}

}  // namespace

void addCompositeBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<CompositeBenchOptions>();
  CLI::App* sub =
      app.add_subcommand("composite", "Compositing schedules (in-process): ms, bytes total and on the busiest rank");
  sub->add_option("--schedule", o->schedules, "Schedules, comma separated")->capture_default_str();
  sub->add_option("--mode", o->modes, "over,depth")->capture_default_str();
  sub->add_option("--layers", o->layers, "Layer counts (ranks), comma separated")->capture_default_str();
  sub->add_option("--size", o->sizes, "Sizes WxH, comma separated")->capture_default_str();
  sub->add_option("--coverage", o->coverage, "Share of each layer's rows that hold geometry")->capture_default_str();
  sub->add_flag("--sparse", o->sparse, "Active-pixel encoding of pieces");
  sub->add_option("--repeats", o->repeats, "Timed runs")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--json", o->json, "One JSON line per run");
  sub->callback([o, &exitCode] { exitCode = run(*o); });
}

}  // namespace sb::bench
