// sortboth-bench: benchmarks that print tables (never timed tests). Quote medians and
// ratios from one run: these machines are shared and noisy.
#include <fmt/core.h>

#include "bench/benches.hpp"
#include "common/cli_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sortboth benchmarks: each subcommand prints a table and can write JSON lines."};
  app.require_subcommand(1);
  int exitCode = 0;
  sb::bench::addRenderBench(app, exitCode);
  sb::bench::addLoadBench(app, exitCode);
  sb::bench::addGroupsBench(app, exitCode);
  sb::bench::addPartitionBench(app, exitCode);
  sb::bench::addCalibrateBench(app, exitCode);
  sb::bench::addCompositeBench(app, exitCode);
  sb::bench::addSimulateBench(app, exitCode);
  sb::bench::addPlanBench(app, exitCode);
  sb::bench::addReplayBench(app, exitCode);
  const int status = sb::cli::runTool("sortboth-bench", app, argc, argv, {});
  return status != 0 ? status : exitCode;
}
