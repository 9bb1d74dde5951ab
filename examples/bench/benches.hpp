#pragma once
// The sortboth-bench subcommands; each registers itself on the CLI app.
#include <CLI/CLI.hpp>

namespace sb::bench {

/// `sortboth-bench render`: per-node renderer throughput over LP_NUM_THREADS settings.
void addRenderBench(CLI::App& app, int& exitCode);

/// `sortboth-bench load`: model parse/tessellate/group time and peak memory.
void addLoadBench(CLI::App& app, int& exitCode);

/// `sortboth-bench partition`: sort-first partitioners.
void addPartitionBench(CLI::App& app, int& exitCode);

/// `sortboth-bench calibrate`: k of the cost model for this device.
void addCalibrateBench(CLI::App& app, int& exitCode);

/// `sortboth-bench composite`: compositing schedules and the over kernel.
void addCompositeBench(CLI::App& app, int& exitCode);

/// `sortboth-bench groups`: the group-size trade-off for tiles and slabs.
void addGroupsBench(CLI::App& app, int& exitCode);

/// `sortboth-bench simulate <experiment>`: the dissertation's experiments, virtual cluster.
void addSimulateBench(CLI::App& app, int& exitCode);

/// `sortboth-bench plan`: the performance model and the layout planner.
void addPlanBench(CLI::App& app, int& exitCode);

/// `sortboth-bench replay`: a recorded real run on the network model.
void addReplayBench(CLI::App& app, int& exitCode);

}  // namespace sb::bench
