// sortboth-bench groups: how the group size G trades draw calls against culling
// precision. For each G: full-frame ms, the sum over a grid of tiles and over depth
// slabs (ms, draw calls, triangles drawn / triangles = the overlap the groups cause).
#include <fmt/core.h>

#include "bench/benches.hpp"
#include "bench/child_runs.hpp"
#include "common/arguments.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/sortboth.hpp"

namespace sb::bench {
namespace {

struct GroupsBenchOptions {
  cli::ModelArguments model;
  std::string groupSizes = "256,1024,4096,16384,65536";
  std::string size = "1280x960";
  uint32_t tiles = 4;  // tiles x tiles grid
  uint32_t slabs = 8;
  uint32_t frames = 3;
};

struct Totals {
  double ms = 0;
  uint64_t draws = 0;
  uint64_t triangles = 0;
};

int run(const GroupsBenchOptions& o) {
  const cli::FrameSize size = cli::parseSize(o.size);
  VulkanDevice device;
  fmt::print("{:>7} {:>7} {:>9} | {:>10} {:>8} {:>8} | {:>10} {:>8} {:>8}\n", "G", "groups", "full ms", "tiles ms",
             "draws", "overlap", "slabs ms", "draws", "overlap");
  for (uint64_t g : cli::parseCountList(o.groupSizes)) {
    cli::ModelArguments args = o.model;
    args.groupSize = static_cast<uint32_t>(g);
    const Scene scene = cli::loadScene(args);
    Renderer renderer(device, scene);
    std::vector<double> full;
    Totals tiles, slabs;
    for (uint32_t f = 0; f < o.frames + 1; ++f) {
      const Camera camera =
          Camera::orbit(scene.bounds, {30.0f + 40.0f * float(f), 20.0f, 1.0f}, float(size.width) / float(size.height));
      RenderRequest request{.frameWidth = size.width, .frameHeight = size.height};
      renderer.render(camera, request);
      const bool timed = f > 0;  // frame 0 warms up
      if (timed) full.push_back(renderer.lastStats().totalMs);
      for (uint32_t ty = 0; ty < o.tiles; ++ty) {
        for (uint32_t tx = 0; tx < o.tiles; ++tx) {
          const uint32_t x0 = size.width * tx / o.tiles, x1 = size.width * (tx + 1) / o.tiles;
          const uint32_t y0 = size.height * ty / o.tiles, y1 = size.height * (ty + 1) / o.tiles;
          request.tile = Rect{x0, y0, x1 - x0, y1 - y0};
          renderer.render(camera, request);
          if (timed) {
            tiles.ms += renderer.lastStats().totalMs;
            tiles.draws += renderer.lastStats().drawCalls;
            tiles.triangles += renderer.lastStats().trianglesDrawn;
          }
        }
      }
      request.tile.reset();
      for (uint32_t s = 0; s < o.slabs; ++s) {
        request.slab = equalSlab(camera, scene.bounds, s, o.slabs);
        renderer.render(camera, request);
        if (timed) {
          slabs.ms += renderer.lastStats().totalMs;
          slabs.draws += renderer.lastStats().drawCalls;
          slabs.triangles += renderer.lastStats().trianglesDrawn;
        }
      }
    }
    const double frames = o.frames, total = static_cast<double>(scene.triangleCount());
    fmt::print("{:>7} {:>7} {:>9.1f} | {:>10.1f} {:>8.0f} {:>8.3f} | {:>10.1f} {:>8.0f} {:>8.3f}\n", g,
               scene.groups.size(), median(full), tiles.ms / frames, double(tiles.draws) / frames,
               double(tiles.triangles) / frames / total, slabs.ms / frames, double(slabs.draws) / frames,
               double(slabs.triangles) / frames / total);
  }
  return 0;
}

}  // namespace

void addGroupsBench(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<GroupsBenchOptions>();
  CLI::App* sub = app.add_subcommand("groups", "Group size G: draw calls vs culling precision for tiles and slabs");
  cli::addModelOptions(*sub, o->model);
  sub->add_option("--group-sizes", o->groupSizes, "G values, comma separated")->capture_default_str();
  sub->add_option("--size", o->size, "Frame size WxH")->capture_default_str();
  sub->add_option("--tiles", o->tiles, "Tile grid is N x N")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--slabs", o->slabs, "Depth slabs")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--frames", o->frames, "Timed frames (orbit)")->capture_default_str()->check(CLI::PositiveNumber);
  sub->callback([o, &exitCode] { exitCode = run(*o); });
}

}  // namespace sb::bench
