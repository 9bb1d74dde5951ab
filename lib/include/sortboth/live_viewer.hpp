#pragma once
// sb::LiveViewer: drive a renderer from a browser. It serves one page and one WebSocket
// (both refuse requests without the token), renders the newest camera the page sends,
// streams JPEG frames while the camera moves and one lossless PNG once it is still, and
// renders nothing while nothing changes. The delivery rules: docs/live-viewer.md.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/cluster_renderer.hpp"
#include "sortboth/scene.hpp"

namespace sb {

struct LiveOptions {
  std::string bind = "127.0.0.1";                ///< other interfaces only when asked for
  uint16_t port = 8080;                          ///< 0: any free port (url() says which)
  std::string token;                             ///< empty: a random 128-bit one
  std::filesystem::path saveDirectory = "live";  ///< where the page's Save writes EXR files
  /// The frame sizes the page offers; it starts at the first.
  std::vector<std::pair<uint32_t, uint32_t>> frameSizes{{1280, 960}};
  int jpegQuality = 70;                       ///< 1..100, frames while the camera moves
  double stillAfterSeconds = 0.15;            ///< no input for this long: one lossless frame
  float movingScale = 0.75f;                  ///< frame sides while the camera moves, relative (0, 1]
  uint32_t maxFramesInFlight = 2;             ///< sent to the driving page and not yet shown there
  OrbitView startView;                        ///< and where the page's reset key returns
  bool ownerOverlay = true;                   ///< whether the renderer fills ClusterFrame::overlay (the page's toggle)
  bool sparse = true, renderFeedback = true;  ///< the page's toggles at the start
  std::string mode, layout, schedule;         ///< shown on the page
  std::function<void(const std::string&)> log;  ///< one line per event; default stderr
};

/// Renders one frame: sb::ClusterRenderer::renderFrame, or a single Renderer.
using LiveRenderFunction = std::function<ClusterFrame(const Camera&, const FrameRequest&)>;

class LiveViewer {
 public:
  /// Listens at once; throws sb::Error(InvalidArgument) on bad options, sb::Error(Io)
  /// when the address cannot be bound.
  LiveViewer(const Scene& scene, LiveRenderFunction render, LiveOptions options);
  ~LiveViewer();
  LiveViewer(const LiveViewer&) = delete;
  LiveViewer& operator=(const LiveViewer&) = delete;

  /// http://ADDR:PORT/?token=T
  std::string url() const;
  /// Serves until stop(); a render failure ends it with that sb::Error.
  void run();
  /// Thread-safe: run() returns after the frame in progress.
  void stop();
  /// Frames rendered so far (saves included).
  uint64_t framesRendered() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
