// sortboth-bench calibrate: measures k of the cost model N_prim + k * N_pixel for this
// device by rendering tiles of many sizes and group subsets of many sizes, then fitting
// ms = t0 + a * triangles + b * pixels (k = b / a). Writes the result as JSON.
#include <fmt/core.h>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "common/arguments.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/sortboth.hpp"
#include "sortboth/partition.hpp"

namespace sb::bench {
namespace {

struct CalibrateOptions {
  cli::ModelArguments model;
  std::string size = "1280x960";
  std::string out = "cost-calibration.json";
  uint32_t repeats = 3;
};

int run(const CalibrateOptions& o) {
  const cli::FrameSize size = cli::parseSize(o.size);
  cli::ModelArguments args = o.model;
  if (args.model.empty() && !args.triangles) args.triangles = 1000000;
  const Scene scene = cli::loadScene(args);
  VulkanDevice device;
  Renderer renderer(device, scene);
  const Camera camera = Camera::orbit(scene.bounds, {}, float(size.width) / float(size.height));
  std::vector<CostSample> samples;
  for (const CostProbe& probe : costProbes(scene, camera, size.width, size.height)) {
    const RenderRequest request{
        .frameWidth = size.width, .frameHeight = size.height, .tile = probe.tile, .groups = probe.groups};
    renderer.render(camera, request);  // warm-up
    std::vector<double> ms;
    for (uint32_t r = 0; r < o.repeats; ++r) {
      renderer.render(camera, request);
      ms.push_back(renderer.lastStats().executeMs);
    }
    samples.push_back({probe.triangles, probe.pixels, median(ms)});
    fmt::print("  tile {}x{} (centred), {} groups: {:>9.0f} triangles {:>10.0f} pixels {:>8.2f} ms\n", probe.tile.width,
               probe.tile.height, probe.groups.size(), probe.triangles, probe.pixels, samples.back().ms);
  }
  CostCalibration c = fitCostModel(samples);
  c.device = device.deviceName();
  saveCostCalibration(o.out, c);
  fmt::print("k = {:.4f} (ms/triangle {:.3e}, ms/pixel {:.3e}, fixed {:.2f} ms) on {} -> {}\n", c.k, c.msPerTriangle,
             c.msPerPixel, c.fixedMs, c.device, o.out);
  return 0;
}

}  // namespace

void addCalibrateBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub =
      app.add_subcommand("calibrate", "Measure k of the cost model (triangles + k * pixels) for this device");
  cli::addModelOptions(*sub, o->model);
  sub->add_option("--size", o->size, "Frame size WxH")->capture_default_str();
  sub->add_option("--out", o->out, "Where to write the calibration JSON")->capture_default_str();
  sub->add_option("--repeats", o->repeats, "Timed renders per sample")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->callback([o, &exitCode] { exitCode = run(*o); });
}

}  // namespace sb::bench
