#pragma once
// The sortboth-bench subcommands; each registers itself on the CLI app.
#include <CLI/CLI.hpp>

namespace sb::bench {

/// `sortboth-bench render`: per-node renderer throughput over LP_NUM_THREADS settings.
void addRenderBench(CLI::App& app, int& exitCode);

}  // namespace sb::bench
