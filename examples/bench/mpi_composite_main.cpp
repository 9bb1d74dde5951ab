// sortboth-bench-mpi: the compositing schedules under mpirun, in the form IceT's numbers
// are quoted (ranks, size, coverage, image collected at one rank; median ms per composite
// at the collecting rank). One rank per layer; every rank builds its own synthetic layer.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "bench/child_runs.hpp"  // median
#include "bench/synthetic_layer.hpp"
#include "common/arguments.hpp"
#include "common/cli_main.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/mpi_transport.hpp"
#include "sortboth/process_tuning.hpp"

namespace {

struct Options {
  std::string schedules = "serial,direct-send,ilca,binary-swap,radix-k";
  std::string modes = "over,depth";
  std::string size = "1280x960";
  std::string coverages = "1.0,0.3";
  uint32_t repeats = 15;
  uint32_t alpha = 255;
  std::string json;
};

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int run(sb::MpiSession& mpi, const Options& o) {
  sb::keepFreedMemoryMapped();
  std::unique_ptr<sb::Transport> world = mpi.world();
  const int rank = world->rank(), ranks = world->size();
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  const std::vector<sb::CompositeMode> modes = sb::cli::parseCompositeModes(o.modes);
  std::vector<std::unique_ptr<sb::CompositingSchedule>> schedules;
  for (const std::string& name : CLI::detail::split(o.schedules, ',')) schedules.push_back(sb::makeSchedule(name));
  std::ofstream json;
  if (rank == 0 && !o.json.empty()) json.open(o.json);
  if (rank == 0) {
    fmt::print(
        "{} ranks, {}x{}, RGBA8 at alpha {}, image collected at rank 0; median of {} composites at rank 0 (ms)\n",
        ranks, size.width, size.height, o.alpha, o.repeats);
    fmt::print("{:<12} {:<6} {:>9} {:>8} {:>10} {:>10}\n", "schedule", "mode", "coverage", "sparse", "ms median",
               "ms min");
  }
  for (const std::string& coverageText : CLI::detail::split(o.coverages, ',')) {
    const double coverage = std::stod(coverageText);
    if (!(coverage >= 0 && coverage <= 1))
      throw sb::Error(sb::ErrorCode::InvalidArgument, "coverage must be in [0, 1]");
    sb::Image layer = sb::bench::syntheticLayer(size.width, size.height, uint32_t(rank), coverage, uint8_t(o.alpha));
    for (sb::CompositeMode mode : modes) {
      for (const auto& schedule : schedules) {
        for (bool sparse : {false, true}) {
          std::vector<double> ms;
          for (uint32_t r = 0; r < o.repeats + 1; ++r) {
            mpi.allSucceeded(true);  // a barrier: every rank starts together
            const double start = nowMs();
            schedule->run(*world, {.layer = &layer, .mode = mode, .gatherRank = 0, .sparse = sparse});
            if (r > 0) ms.push_back(nowMs() - start);  // the first run warms buffers up
          }
          if (rank != 0) continue;
          const char* modeName = mode == sb::CompositeMode::Depth ? "depth" : "over";
          fmt::print("{:<12} {:<6} {:>9.2f} {:>8} {:>10.2f} {:>10.2f}\n", schedule->name(), modeName, coverage,
                     sparse ? "yes" : "no", sb::bench::median(ms), *std::min_element(ms.begin(), ms.end()));
          if (json) {
            json << nlohmann::json{{"schedule", schedule->name()},
                                   {"mode", modeName},
                                   {"ranks", ranks},
                                   {"width", size.width},
                                   {"height", size.height},
                                   {"coverage", coverage},
                                   {"sparse", sparse},
                                   {"alpha", o.alpha},
                                   {"ms", sb::bench::median(ms)}}
                        .dump()
                 << "\n";
          }
        }
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sb::MpiSession mpi(argc, argv);
  CLI::App app{"sortboth-bench-mpi: compositing schedules under mpirun (one layer per rank), in IceT's form"};
  Options o;
  app.add_option("--schedule", o.schedules, "Schedules, comma separated")->capture_default_str();
  app.add_option("--mode", o.modes, "over, depth or both")->capture_default_str();
  app.add_option("--size", o.size, "Layer size WxH")->capture_default_str();
  app.add_option("--coverage", o.coverages, "Shares of covered rows, comma separated (1.0 = full-screen layers)")
      ->capture_default_str();
  app.add_option("--repeats", o.repeats, "Timed composites per case")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--alpha", o.alpha,
                 "Alpha of the covered pixels, colour premultiplied (255: opaque, where over skips the blend)")
      ->capture_default_str()
      ->check(CLI::Range(1, 255));
  app.add_option("--json", o.json, "One JSON line per case (rank 0)");
  app.footer("Example: mpirun -np 8 --oversubscribe --bind-to none sortboth-bench-mpi --mode over");
  return sb::cli::runTool(
      "sortboth-bench-mpi", app, argc, argv, [&] { return run(mpi, o); }, [&] { mpi.abort(1); });
}
