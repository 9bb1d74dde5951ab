#pragma once
// sortboth-viewer's options: what the command line sets, and the checks of combinations
// that parsing alone cannot see.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "common/model_arguments.hpp"
#include "frame_sequence.hpp"
#include "live_mode.hpp"

namespace sb::cli {

struct ViewerOptions {
  ModelArguments model;
  LiveArguments live;
  std::string layout, capability, mode = "sort-both", schedule = "ilca", size = "1280x960";
  uint32_t frames = 8, pipelineDepth = 1;
  double rankTimeout = 60;
  std::string out = "out/frame_%04d.exr", stats, camera = "orbit", network = "modern", calibration;
  std::string dpbpDevice = "auto", compositeDevice = "auto", displayCompression = "lz4", data = "replicated",
              traceMessages;
  bool overlay = false, pingPong = false, renderFeedback = true, responseFeedback = false, sparse = true,
       balancedStrips = false, resume = false;
};

/// Registers every viewer option on app.
void addViewerOptions(CLI::App& app, ViewerOptions& o);

/// Refuses options that the mode asked for cannot honour (sb::Error(InvalidArgument)),
/// on every rank alike, before any work.
void refuseUnusedViewerOptions(const CLI::App& app, const ViewerOptions& o);

/// What the batch sequence takes of the options.
SequenceOptions sequenceOptions(const ViewerOptions& o);

}  // namespace sb::cli
