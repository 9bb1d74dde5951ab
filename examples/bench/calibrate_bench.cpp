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
  const std::vector<ScreenInterval> intervals = projectUnits(scene, camera, size.width, size.height, {});
  std::vector<CostSample> samples;
  // Tiles from 1/64 of the frame to all of it, each with every 1st, 2nd or 4th group.
  for (uint32_t divisions : {1u, 2u, 4u, 8u}) {
    for (uint32_t stride : {1u, 2u, 4u}) {
      const uint32_t w = size.width / divisions, h = size.height / divisions;
      const Rect tile{(size.width - w) / 2, (size.height - h) / 2, w, h};  // centred: where the scene is
      std::vector<uint32_t> groups;
      double pixels = 0, triangles = 0;
      for (size_t i = 0; i < intervals.size(); i += stride) {
        const ScreenInterval& s = intervals[i];
        const uint32_t x0 = std::max(s.x0, tile.x), x1 = std::min(s.x1, tile.x + tile.width - 1);
        const uint32_t y0 = std::max(s.y0, tile.y), y1 = std::min(s.y1, tile.y + tile.height - 1);
        if (x0 > x1 || y0 > y1) continue;
        groups.push_back(scene.groupTree[s.unit].firstGroup);
        triangles += double(scene.groupTree[s.unit].triangles);
        pixels += double(x1 - x0 + 1) * double(y1 - y0 + 1);
      }
      RenderRequest request{.frameWidth = size.width, .frameHeight = size.height, .tile = tile, .groups = groups};
      renderer.render(camera, request);  // warm-up
      std::vector<double> ms;
      for (uint32_t r = 0; r < o.repeats; ++r) {
        renderer.render(camera, request);
        ms.push_back(renderer.lastStats().executeMs);
      }
      samples.push_back({triangles, pixels, median(ms)});
      fmt::print("  tile 1/{:<2} (centred) groups 1/{}: {:>9.0f} triangles {:>10.0f} pixels {:>8.2f} ms\n", divisions * divisions, stride,
                 triangles, pixels, samples.back().ms);
    }
  }
  CostCalibration c = fitCostModel(samples);
  c.device = device.deviceName();
  saveCostCalibration(o.out, c);
  fmt::print("k = {:.4f} (ms/triangle {:.3e}, ms/pixel {:.3e}, fixed {:.2f} ms) on {} -> {}\n", c.k, c.msPerTriangle, c.msPerPixel,
             c.fixedMs, c.device, o.out);
  return 0;
}

}  // namespace

void addCalibrateBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand("calibrate", "Measure k of the cost model (triangles + k * pixels) for this device");
  cli::addModelOptions(*sub, o->model);
  sub->add_option("--size", o->size, "Frame size WxH")->capture_default_str();
  sub->add_option("--out", o->out, "Where to write the calibration JSON")->capture_default_str();
  sub->add_option("--repeats", o->repeats, "Timed renders per sample")->capture_default_str()->check(CLI::PositiveNumber);
  sub->callback([o, &exitCode] { exitCode = run(*o); });
}

}  // namespace sb::bench
