// sortboth-viewer: the sort-both frame pipeline over MPI into an EXR sequence. Rank 0
// walks a camera path and asks sb::ClusterRenderer for each frame (frame_sequence.hpp);
// the render ranks serve frames until it is done. Without --layout (one process) it renders the
// reference frames itself. With --serve a browser drives the camera (live_mode.hpp).
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "common/arguments.hpp"
#include "common/camera_path.hpp"
#include "common/cli_main.hpp"
#include "common/frame_sequence_report.hpp"
#include "common/model_arguments.hpp"
#include "frame_sequence.hpp"
#include "live_mode.hpp"
#include "sortboth/cluster_renderer.hpp"
#include "sortboth/message_trace.hpp"
#include "sortboth/mpi_transport.hpp"
#include "sortboth/performance_model.hpp"
#include "sortboth/sortboth.hpp"

namespace {

using sb::cli::FrameSource;
using sb::cli::RunSummary;

struct Options {
  sb::cli::ModelArguments model;
  sb::cli::LiveArguments live;
  std::string layout, capability, mode = "sort-both", schedule = "ilca", size = "1280x960";
  uint32_t frames = 8, pipelineDepth = 1;
  double rankTimeout = 60;
  std::string out = "out/frame_%04d.exr", stats, camera = "orbit", network = "modern", calibration;
  std::string dpbpDevice = "auto", compositeDevice = "auto", displayCompression = "lz4", data = "replicated", traceMessages;
  bool overlay = false, pingPong = false, renderFeedback = true, responseFeedback = false, sparse = true, balancedStrips = false,
       resume = false;
};

sb::cli::SequenceOptions sequenceOptions(const Options& o) {
  return {.size = o.size, .out = o.out, .stats = o.stats, .frames = o.frames, .resume = o.resume, .overlay = o.overlay};
}

// --ping-pong: this transport's speed between ranks 0 and 1, for the virtual cluster.
int pingPong(sb::Transport& world) {
  const sb::LinkSpeed link = sb::measureLinkSpeed(world);
  if (world.rank() == 0)
    fmt::print("{}\n", nlohmann::json{{"latency_us", link.latencyUs}, {"gbps", link.gbps}, {"ranks", world.size()}}.dump());
  return 0;
}

// --layout, or the planner's choice of K for the world's render nodes (--layout auto).
sb::ClusterLayout chooseLayout(const Options& o, int worldSize, uint64_t triangles, bool print) {
  if (o.layout != "auto") return sb::ClusterLayout::parse(o.layout);
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  const sb::PerformanceModel model = o.calibration.empty() ? sb::defaultLavapipeModel() : sb::loadPerformanceModel(o.calibration);
  const auto nodes = static_cast<uint32_t>(std::max(worldSize - 1, 1));
  const sb::ClusterLayout layout =
      sb::planLayout(model, nodes, size.width, size.height, triangles, sb::NetworkModel::preset(o.network)).layout();
  if (print) {
    fmt::print("sortboth-viewer: --layout auto chose {} for {} render nodes (network {}, model {})\n", layout.text(), nodes, o.network,
               o.calibration.empty() ? "built-in lavapipe" : o.calibration);
  }
  return layout;
}

// --trace-messages PREFIX: each rank's steps to PREFIX.<rank>.jsonl, once it is done.
void writeTrace(sb::RecordingTransport* recorder, const std::string& prefix) {
  if (recorder) sb::writeRankTrace(recorder->trace(), prefix + "." + std::to_string(recorder->trace().rank) + ".jsonl");
}

int run(sb::MpiSession& mpi, sb::ShutdownSignals& signals, const Options& o) {
  std::unique_ptr<sb::Transport> world = mpi.world();
  if (o.pingPong) return pingPong(*world);
  sb::RecordingTransport* recorder = nullptr;
  if (!o.traceMessages.empty()) {
    // The folder now, on every rank alike: a bad prefix fails before any work, not after the run.
    const std::filesystem::path folder = std::filesystem::path(o.traceMessages).parent_path();
    std::error_code error;
    if (!folder.empty() && (std::filesystem::create_directories(folder, error), !std::filesystem::is_directory(folder)))
      throw sb::Error(sb::ErrorCode::Io, "--trace-messages: cannot make the folder " + folder.string() +
                                             (error ? " (" + error.message() + ")" : std::string()));
    auto recording = std::make_unique<sb::RecordingTransport>(std::move(world));
    recorder = recording.get();
    world = std::move(recording);
  }
  const int rank = world->rank();
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  sb::cli::frameFileName(o.out, 0);  // a bad pattern fails before any work, on every rank
  if (o.layout.empty() && world->size() > 1)
    throw sb::Error(sb::ErrorCode::InvalidArgument, "several ranks need --layout KxN (or --layout auto)");
  if (o.live.port && o.pipelineDepth != 1)
    throw sb::Error(sb::ErrorCode::InvalidArgument, "--serve renders one frame at a time, the lowest latency: leave out --pipeline-depth");
  const sb::cli::CameraPath path = sb::cli::CameraPath::parse(o.camera);
  sb::ClusterConfig config{.mode = sb::parsePipelineMode(o.mode),
                           .schedule = o.schedule,
                           .sparse = o.sparse,
                           .balanceRows = o.balancedStrips,
                           .renderFeedback = o.renderFeedback,
                           .responseFeedback = o.responseFeedback,
                           .displayCompression = sb::parseDisplayCompression(o.displayCompression),
                           .dpbpDevice = sb::parseComputeDevice(o.dpbpDevice),
                           .compositeDevice = sb::parseComputeDevice(o.compositeDevice),
                           .rankTimeoutSeconds = o.rankTimeout,
                           .pipelineDepth = o.pipelineDepth,
                           .data = sb::parseDataPlacement(o.data)};
  if (!o.capability.empty()) config.capability = sb::cli::parseCapabilityList(o.capability);
  const bool distributed = config.data == sb::DataPlacement::Distributed;
  if (distributed && o.layout.empty())
    throw sb::Error(sb::ErrorCode::InvalidArgument, "--data distributed spreads the model over render ranks: it needs --layout");

  // The scene on every rank (with --data distributed: its share, chosen from the
  // metadata once grouping is done); a failure anywhere stops everyone together.
  std::optional<sb::Scene> scene;
  std::string loadError;
  sb::ErrorCode loadCode = sb::ErrorCode::Load;  // kept: a scene too large for memory is a bad argument (exit 2)
  const auto share = [&](const sb::Scene& metadata) {
    config.layout = chooseLayout(o, world->size(), metadata.modelTriangleCount(), rank == 0);
    return sb::groupsToHold(metadata, config, rank, world->size());
  };
  try {
    scene = sb::cli::loadScene(o.model, distributed ? sb::GroupsToHold(share) : sb::GroupsToHold());
  } catch (const sb::Error& e) {
    loadError = e.what(), loadCode = e.code();
  } catch (const std::exception& e) {
    loadError = e.what();
  }
  if (!mpi.allSucceeded(loadError.empty())) {
    throw sb::Error(loadCode, loadError.empty() ? "another rank failed to load the model" : loadError);
  }
  path.at(*scene, 0, o.frames, float(size.width) / float(size.height));  // a bad gltf:N fails here, on every rank alike

  const auto serveLive = [&](sb::LiveRenderFunction render, const std::string& layout) {
    return sb::cli::serveLive(o.live, signals, *scene, std::move(render), {o.size, o.mode, layout, o.schedule, o.sparse, o.renderFeedback});
  };
  if (o.layout.empty()) {  // one process: the reference frames
    sb::VulkanDevice device;
    sb::Renderer renderer(device, *scene);
    const auto renderOne = [&](const sb::Camera& camera, const sb::FrameRequest& r) {
      sb::ClusterFrame frame{.image = renderer.render(camera, {.frameWidth = r.width, .frameHeight = r.height})};
      frame.stats.width = r.width, frame.stats.height = r.height;
      return frame;
    };
    if (o.live.port) return serveLive(renderOne, sb::cli::kSingleProcess);
    std::optional<sb::ClusterFrame> rendered;
    const FrameSource source{.submit = [&](const sb::Camera& c, const sb::FrameRequest& r) { rendered = renderOne(c, r); },
                             .collect = [&] { return std::move(*std::exchange(rendered, std::nullopt)); }};
    const RunSummary run = renderSequence(sequenceOptions(o), path, *scene, source);
    fmt::print("sortboth-viewer: {} frames (single process) -> {}\n", o.frames, sb::cli::frameFileName(o.out, 0));
    sb::cli::printFrameSummary(run.frameMs, run.intervalMs);
    if (run.skipped > 0) fmt::print("sortboth-viewer: --resume skipped {} frames already on disk\n", run.skipped);
    return 0;
  }

  if (!distributed) config.layout = chooseLayout(o, world->size(), scene->triangleCount(), rank == 0);
  sb::ClusterRenderer cluster(*world, *scene, config);
  if (!cluster.isClient()) {
    cluster.serve();
    writeTrace(recorder, o.traceMessages);
    return 0;
  }
  const auto renderOnCluster = [&](const sb::Camera& c, const sb::FrameRequest& r) { return cluster.renderFrame(c, r); };
  if (o.live.port) return serveLive(renderOnCluster, cluster.layout().text());
  const FrameSource source{.submit = [&](const sb::Camera& c, const sb::FrameRequest& r) { cluster.submitFrame(c, r); },
                           .collect = [&] { return cluster.collectFrame(); },
                           .depth = o.pipelineDepth};
  const RunSummary run = renderSequence(sequenceOptions(o), path, *scene, source);
  if (recorder) cluster.close(), writeTrace(recorder, o.traceMessages);  // the close messages are part of the run
  const sb::ClusterLayout& layout = cluster.layout();
  fmt::print("sortboth-viewer: {} frames, mode {}, layout {} ({} clusters, {} nodes), data {}, DPBP on {}, compositing on {} -> {}\n",
             o.frames, o.mode, layout.text(), layout.clusters(), layout.nodes(), o.data, cluster.dpbpDevice(),
             sb::cli::compositeDevices(run.last), sb::cli::frameFileName(o.out, 0));
  sb::cli::printMemorySummary(run.last);  // before the table: scripts read its last line
  sb::cli::printFrameSummary(run.frameMs, run.intervalMs);
  if (run.skipped > 0) fmt::print("sortboth-viewer: --resume skipped {} frames already on disk\n", run.skipped);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sb::ShutdownSignals signals;  // before MPI starts threads: they inherit the blocked signals
  sb::MpiSession mpi(argc, argv);
  CLI::App app{"sortboth-viewer: sort-both distributed rendering over MPI into an EXR sequence"};
  Options o;
  sb::cli::addModelOptions(app, o.model);
  sb::cli::addLiveOptions(app, o.live);
  app.add_option("--layout", o.layout,
                 "KxN (K clusters of N nodes), a,b,c (uneven clusters) or auto (the planner); world size = nodes + 1");
  app.add_option("--network", o.network, "--layout auto: network preset the planner assumes (2004, modern)")->capture_default_str();
  app.add_flag("--ping-pong", o.pingPong,
               "Measure this transport's latency and bandwidth between ranks 0 and 1 (for the virtual cluster) and exit");
  app.add_option("--calibration", o.calibration, "--layout auto: performance model from sortboth-bench plan --save");
  app.add_option("--capability,--weights", o.capability, "Node capabilities c1,c2,... (one per render node, relative speeds)");
  app.add_option("--render-feedback", o.renderFeedback,
                 "Balance by measured render times: the client's DPBP learns a screen cost map, heads learn slab shares (on/off)")
      ->capture_default_str();
  app.add_option("--response-feedback", o.responseFeedback,
                 "With --render-feedback, also balance the clusters by when their tiles arrive at rank 0: a cluster behind "
                 "a slow or late link gets less of the frame (needs --pipeline-depth 1) (on/off)")
      ->capture_default_str();
  app.add_option("--sparse", o.sparse, "Send layer pieces inside clusters in the active-pixel encoding: empty pixels are not sent (on/off)")
      ->capture_default_str();
  app.add_option("--balanced-strips", o.balancedStrips,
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
  app.add_option("--pipeline-depth", o.pipelineDepth,
                 "Frames in flight: 1, or 2 (rank 0 partitions the next frame while the nodes finish this one: more fps, "
                 "about the same latency); --serve renders at 1, the lowest latency")
      ->capture_default_str()
      ->check(CLI::Range(1, 2));
  app.add_option("--data", o.data,
                 "Where the model lives: replicated (every rank holds it) or distributed (each render node of a cluster holds "
                 "its share, rank 0 the metadata; needs sort-both-depth or sort-last-depth and an opaque model)")
      ->capture_default_str()
      ->check(CLI::IsMember({"replicated", "distributed"}));
  app.add_option("--mode", o.mode, "sort-both, sort-first, sort-last, sort-last-depth or sort-both-depth")->capture_default_str();
  app.add_option("--schedule", o.schedule, "Compositing schedule inside clusters")->capture_default_str();
  app.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  app.add_option("--frames", o.frames, "Frames of the orbit")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--out", o.out, "Output pattern (EXR) with one %d, frames numbered from 0")->capture_default_str();
  app.add_option("--stats", o.stats, "One JSON line per frame (rank 0; fields in docs/architecture.md)");
  app.add_option("--rank-timeout", o.rankTimeout,
                 "Seconds a rank waits for a peer inside a frame before it ends the job naming that rank (0 = forever)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--trace-messages", o.traceMessages,
                 "Record each rank's CPU work and messages to PREFIX.<rank>.jsonl, for sortboth-bench replay (docs/netlab.md)");
  app.add_flag("--resume", o.resume, "Skip frames whose files already exist (an interrupted run goes on where it stopped)");
  app.add_flag("--overlay", o.overlay, "Also write <frame>_overlay.png: which cluster (tile, dim colour) and node (slab) made each pixel");
  app.add_option("--camera", o.camera,
                 "orbit, gltf[:N] (the model's camera N) or a JSON key-frame file "
                 "{\"keyframes\":[{\"frame\",\"azimuth\",\"elevation\",\"distance\"}]}")
      ->capture_default_str();
  app.footer("Example: mpirun -np 5 sortboth-viewer --layout 2x2 --frames 8 --out out/frame_%04d.exr");
  return sb::cli::runTool(
      "sortboth-viewer", app, argc, argv, [&] { return run(mpi, signals, o); }, [&] { mpi.abort(1); });
}
