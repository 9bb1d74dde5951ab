#include "viewer_options.hpp"

#include "common/cli_main.hpp"

namespace sb::cli {

void addViewerOptions(CLI::App& app, ViewerOptions& o) {
  addModelOptions(app, o.model);
  addLiveOptions(app, o.live);
  app.add_option("--layout", o.layout,
                 "KxN (K clusters of N nodes), a,b,c (uneven clusters) or auto (the planner); world size = nodes + 1");
  app.add_option("--network", o.network, "--layout auto: network preset the planner assumes (2004, modern)")
      ->capture_default_str();
  app.add_flag(
      "--ping-pong", o.pingPong,
      "Measure this transport's latency and bandwidth between ranks 0 and 1 (for the virtual cluster) and exit");
  app.add_option("--calibration", o.calibration, "--layout auto: performance model from sortboth-bench plan --save");
  app.add_option("--capability,--weights", o.capability,
                 "Node capabilities c1,c2,... (one per render node, relative speeds)");
  app.add_option("--render-feedback", o.renderFeedback,
                 "Balance by measured render times: the client's DPBP learns a screen cost map, heads learn slab "
                 "shares (on/off)")
      ->capture_default_str();
  app.add_option(
         "--response-feedback", o.responseFeedback,
         "With --render-feedback, also balance the clusters by when their tiles arrive at rank 0: a cluster behind "
         "a slow or late link gets less of the frame (needs --pipeline-depth 1) (on/off)")
      ->capture_default_str();
  app.add_option("--sparse", o.sparse,
                 "Send layer pieces inside clusters in the active-pixel encoding: empty pixels are not sent (on/off)")
      ->capture_default_str();
  app.add_option(
         "--balanced-strips", o.balancedStrips,
         "With --sparse, ilca / direct-send: strips split where the nodes' active pixels are equal, not into equal "
         "rows (one extra exchange of per-row counts first, which waits for every node's render) (on/off)")
      ->capture_default_str();
  app.add_option("--display-compression", o.displayCompression,
                 "How heads send tiles to rank 0: lz4 or zstd (active-pixel runs, compressed) or none (raw RGBA8)")
      ->capture_default_str();
  app.add_option("--dpbp-device", o.dpbpDevice,
                 "Where rank 0 runs DPBP: cpu, gpu (Vulkan compute) or auto (times both on the first frames)")
      ->capture_default_str();
  app.add_option("--composite-device", o.compositeDevice,
                 "Where the nodes merge layers: cpu, gpu (Vulkan compute) or auto (times both on the first frames)")
      ->capture_default_str();
  app.add_option(
         "--pipeline-depth", o.pipelineDepth,
         "Frames in flight: 1, or 2 (rank 0 partitions the next frame while the nodes finish this one: more fps, "
         "about the same latency); --serve renders at 1, the lowest latency")
      ->capture_default_str()
      ->check(CLI::Range(1, 2));
  app.add_option(
         "--data", o.data,
         "Where the model lives: replicated (every rank holds it) or distributed (each render node of a cluster holds "
         "its share, rank 0 the metadata; needs sort-both-depth or sort-last-depth and an opaque model)")
      ->capture_default_str()
      ->check(CLI::IsMember({"replicated", "distributed"}));
  app.add_option("--mode", o.mode, "sort-both, sort-first, sort-last, sort-last-depth or sort-both-depth")
      ->capture_default_str();
  app.add_option("--schedule", o.schedule, "Compositing schedule inside clusters")->capture_default_str();
  app.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  app.add_option("--frames", o.frames, "Frames of the orbit")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--out", o.out, "Output pattern (EXR) with one %d, frames numbered from 0")->capture_default_str();
  app.add_option("--stats", o.stats, "One JSON line per frame (rank 0; fields in docs/architecture.md)");
  app.add_option("--rank-timeout", o.rankTimeout,
                 "Seconds a rank waits for a peer inside a frame before it ends the job naming that rank (0 = forever)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--trace-messages", o.traceMessages,
      "Record each rank's CPU work and messages to PREFIX.<rank>.jsonl, for sortboth-bench replay (docs/netlab.md)");
  app.add_flag("--resume", o.resume,
               "Skip frames whose files already exist (an interrupted run goes on where it stopped)");
  app.add_flag("--overlay", o.overlay,
               "Also write <frame>_overlay.png: which cluster (tile, dim colour) and node (slab) made each pixel");
  app.add_option("--camera", o.camera,
                 "orbit, gltf[:N] (the model's camera N) or a JSON key-frame file "
                 "{\"keyframes\":[{\"frame\",\"azimuth\",\"elevation\",\"distance\"}]}")
      ->capture_default_str();
}

void refuseUnusedViewerOptions(const CLI::App& app, const ViewerOptions& o) {
  if (o.live.port && o.pipelineDepth != 1)
    throw Error(ErrorCode::InvalidArgument,
                "--serve renders one frame at a time, the lowest latency: leave out --pipeline-depth");
  if (o.live.port) {
    refuseGiven(app, {"--frames", "--out", "--stats", "--resume", "--camera", "--overlay"},
                "the batch sequence's options do not apply to --serve (the page drives the camera and the overlay, "
                "renders one frame at a time, and its Save writes to --save-dir)");
  }
  if (o.overlay && o.layout.empty())
    throw Error(ErrorCode::InvalidArgument,
                "--overlay shows which cluster and node made each pixel: it needs --layout");
}

SequenceOptions sequenceOptions(const ViewerOptions& o) {
  return {.size = o.size, .out = o.out, .stats = o.stats, .frames = o.frames, .resume = o.resume, .overlay = o.overlay};
}

}  // namespace sb::cli
