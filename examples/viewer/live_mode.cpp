// serveLive: the options a user gives become sb::LiveOptions; Ctrl-C or SIGTERM ends the
// session after the frame in progress, and the caller then closes the render ranks.
#include "live_mode.hpp"

#include <fmt/core.h>

#include <unistd.h>

#include <cstdio>

#include "common/arguments.hpp"

namespace sb::cli {

void addLiveOptions(CLI::App& app, LiveArguments& args) {
  app.add_option("--serve", args.port,
                 "Live mode: serve a page on this port (0: any free one) where a browser drives the camera; prints the "
                 "URL with its "
                 "token (docs/live-viewer.md)");
  app.add_option("--bind", args.bind, "--serve: the address to listen on (other interfaces only when given)")
      ->capture_default_str();
  app.add_option("--save-dir", args.saveDirectory, "--serve: where the page's Save writes EXR files")
      ->capture_default_str();
  app.add_option("--moving-scale", args.movingScale,
                 "--serve: frame sides while the camera moves, relative to the chosen size")
      ->capture_default_str()
      ->check(CLI::Range(0.05f, 1.0f));
}

int serveLive(const LiveArguments& args, ShutdownSignals& signals, const Scene& scene, LiveRenderFunction render,
              const LiveStart& start) {
  const auto& [size, mode, layout, schedule, sparse, renderFeedback] = start;
  const FrameSize first = parseSize(size);
  LiveOptions options{
      .bind = args.bind, .port = *args.port, .saveDirectory = args.saveDirectory, .movingScale = args.movingScale};
  options.frameSizes = {{first.width, first.height}};
  for (const auto& s : {std::pair{640u, 480u}, std::pair{1280u, 960u}, std::pair{1920u, 1440u}})
    if (s != options.frameSizes.front()) options.frameSizes.push_back(s);
  options.mode = mode;
  options.layout = layout;
  options.schedule = schedule;
  options.ownerOverlay = layout != kSingleProcess;
  options.sparse = sparse;
  options.renderFeedback = renderFeedback;
  options.log = [](const std::string& line) { fmt::print(stderr, "sortboth-viewer: {}\n", line); };
  LiveViewer viewer(scene, std::move(render), options);
  // The handler uses `viewer`: it goes before the viewer does, also when run() throws.
  struct ForgetHandler {
    ShutdownSignals& signals;
    ~ForgetHandler() { signals.onSignal({}); }
  } forget{signals};
  signals.onSignal([&](int signal) {
    fmt::print(stderr, "sortboth-viewer: signal {}: ending the live session (again to force)\n", signal);
    viewer.stop();
  });
  fmt::print("sortboth-viewer: live at {} (pid {})\n", viewer.url(), getpid());
  std::fflush(stdout);
  viewer.run();
  fmt::print("sortboth-viewer: live session ended after {} frames\n", viewer.framesRendered());
  return 0;
}

}  // namespace sb::cli
