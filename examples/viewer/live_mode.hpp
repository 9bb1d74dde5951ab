#pragma once
// sortboth-viewer --serve: the live mode's options and its loop around sb::LiveViewer.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "sortboth/live_viewer.hpp"
#include "sortboth/shutdown_signals.hpp"

namespace sb::cli {

struct LiveArguments {
  std::optional<uint16_t> port;  ///< --serve; unset: the batch viewer
  std::string bind = "127.0.0.1";
  std::string saveDirectory = "live";
  float movingScale = 0.75f;
};

void addLiveOptions(CLI::App& app, LiveArguments& args);

/// The layout name of a viewer without --layout (no owner overlay there).
inline constexpr const char* kSingleProcess = "single process";

/// What the page starts with and shows: --size (offered first), the mode, layout and schedule, the toggles.
struct LiveStart {
  std::string size, mode, layout, schedule;
  bool sparse = true, renderFeedback = true;
};

/// Serves the page until SIGINT or SIGTERM; prints the URL first.
int serveLive(const LiveArguments& args, ShutdownSignals& signals, const Scene& scene, LiveRenderFunction render,
              const LiveStart& start);

}  // namespace sb::cli
