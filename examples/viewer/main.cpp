// sortboth-viewer: the sort-both frame pipeline over MPI into an EXR sequence. Rank 0
// walks a camera path and asks sb::ClusterRenderer for each frame (frame_sequence.hpp);
// the render ranks serve frames until it is done. Without --layout (one process) it renders the
// reference frames itself. With --serve a browser drives the camera (live_mode.hpp).
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "common/arguments.hpp"
#include "common/camera_path.hpp"
#include "common/cli_main.hpp"
#include "common/frame_sequence_report.hpp"
#include "frame_sequence.hpp"
#include "live_mode.hpp"
#include "sortboth/cluster_renderer.hpp"
#include "sortboth/message_trace.hpp"
#include "sortboth/mpi_transport.hpp"
#include "sortboth/performance_model.hpp"
#include "sortboth/sortboth.hpp"
#include "viewer_options.hpp"

namespace {

using sb::cli::FrameSource;
using sb::cli::RunSummary;
using sb::cli::ViewerOptions;

// --ping-pong: this transport's speed between ranks 0 and 1, for the virtual cluster.
int pingPong(sb::Transport& world) {
  const sb::LinkSpeed link = sb::measureLinkSpeed(world);
  if (world.rank() == 0)
    fmt::print("{}\n",
               nlohmann::json{{"latency_us", link.latencyUs}, {"gbps", link.gbps}, {"ranks", world.size()}}.dump());
  return 0;
}

// --layout, or the planner's choice of K for the world's render nodes (--layout auto).
sb::ClusterLayout chooseLayout(const ViewerOptions& o, int worldSize, uint64_t triangles, bool print) {
  if (o.layout != "auto") return sb::ClusterLayout::parse(o.layout);
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  const sb::PerformanceModel model =
      o.calibration.empty() ? sb::defaultLavapipeModel() : sb::loadPerformanceModel(o.calibration);
  const auto nodes = static_cast<uint32_t>(std::max(worldSize - 1, 1));
  const sb::ClusterLayout layout =
      sb::planLayout(model, nodes, size.width, size.height, triangles, sb::NetworkModel::preset(o.network)).layout();
  if (print) {
    fmt::print("sortboth-viewer: --layout auto chose {} for {} render nodes (network {}, model {})\n", layout.text(),
               nodes, o.network, o.calibration.empty() ? "built-in lavapipe" : o.calibration);
  }
  return layout;
}

// --trace-messages PREFIX: rank traffic recorded, the folder made now, on every rank alike
// (a bad prefix fails before any work, not after the run).
sb::RecordingTransport* recordMessages(std::unique_ptr<sb::Transport>& world, const std::string& prefix) {
  if (prefix.empty()) return nullptr;
  const std::filesystem::path folder = std::filesystem::path(prefix).parent_path();
  std::error_code error;
  if (!folder.empty()) std::filesystem::create_directories(folder, error);
  if (!folder.empty() && !std::filesystem::is_directory(folder))
    throw sb::Error(sb::ErrorCode::Io, "--trace-messages: cannot make the folder " + folder.string() +
                                           (error ? " (" + error.message() + ")" : std::string()));
  auto recording = std::make_unique<sb::RecordingTransport>(std::move(world));
  sb::RecordingTransport* recorder = recording.get();
  world = std::move(recording);
  return recorder;
}

// Each rank's steps to PREFIX.<rank>.jsonl, once it is done.
void writeTrace(sb::RecordingTransport* recorder, const std::string& prefix) {
  if (recorder) sb::writeRankTrace(recorder->trace(), prefix + "." + std::to_string(recorder->rank()) + ".jsonl");
}

sb::ClusterConfig clusterConfig(const ViewerOptions& o) {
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
  return config;
}

// The scene on every rank (with --data distributed: its share, chosen from the metadata
// once grouping is done, which also fixes config.layout); a failure anywhere stops
// everyone together.
sb::Scene loadOnEveryRank(sb::MpiSession& mpi, const sb::Transport& world, const ViewerOptions& o,
                          sb::ClusterConfig& config) {
  const bool distributed = config.data == sb::DataPlacement::Distributed;
  std::optional<sb::Scene> scene;
  std::string loadError;
  sb::ErrorCode loadCode = sb::ErrorCode::Load;  // kept: a scene too large for memory is a bad argument (exit 2)
  const auto share = [&](const sb::Scene& metadata) {
    config.layout = chooseLayout(o, world.size(), metadata.modelTriangleCount(), world.rank() == 0);
    return sb::groupsToHold(metadata, config, world.rank(), world.size());
  };
  try {
    scene = sb::cli::loadScene(o.model, distributed ? sb::GroupsToHold(share) : sb::GroupsToHold());
  } catch (const sb::Error& e) {
    loadError = e.what();
    loadCode = e.code();
  } catch (const std::exception& e) {
    loadError = e.what();
  }
  if (!mpi.allSucceeded(loadError.empty())) {
    throw sb::Error(loadCode, loadError.empty() ? "another rank failed to load the model" : loadError);
  }
  return std::move(*scene);
}

sb::cli::LiveStart liveStart(const ViewerOptions& o, const std::string& layout) {
  return {o.size, o.mode, layout, o.schedule, o.sparse, o.renderFeedback};
}

// One process: the reference frames.
int runSingleProcess(sb::ShutdownSignals& signals, const ViewerOptions& o, const sb::Scene& scene,
                     const sb::cli::CameraPath& path) {
  sb::VulkanDevice device;
  sb::Renderer renderer(device, scene);
  const auto renderOne = [&](const sb::Camera& camera, const sb::FrameRequest& r) {
    sb::ClusterFrame frame{.image = renderer.render(camera, {.frameWidth = r.width, .frameHeight = r.height})};
    frame.stats.width = r.width;
    frame.stats.height = r.height;
    return frame;
  };
  if (o.live.port) return sb::cli::serveLive(o.live, signals, scene, renderOne, liveStart(o, sb::cli::kSingleProcess));
  std::optional<sb::ClusterFrame> rendered;
  const FrameSource source{
      .submit = [&](const sb::Camera& c, const sb::FrameRequest& r) { rendered = renderOne(c, r); },
      .collect = [&] { return std::move(*std::exchange(rendered, std::nullopt)); }};
  const RunSummary run = renderSequence(sb::cli::sequenceOptions(o), path, scene, source);
  fmt::print("sortboth-viewer: {} frames (single process) -> {}\n", o.frames, sb::cli::frameFileName(o.out, 0));
  sb::cli::printFrameSummary(run.frameMs, run.intervalMs);
  if (run.skipped > 0) fmt::print("sortboth-viewer: --resume skipped {} frames already on disk\n", run.skipped);
  return 0;
}

// Rank 0 of a cluster run: the sequence (or the live page) through sb::ClusterRenderer.
int runClient(sb::ShutdownSignals& signals, const ViewerOptions& o, const sb::Scene& scene,
              const sb::cli::CameraPath& path, sb::ClusterRenderer& cluster, sb::RecordingTransport* recorder) {
  if (o.live.port) {
    const auto render = [&](const sb::Camera& c, const sb::FrameRequest& r) { return cluster.renderFrame(c, r); };
    const int status = sb::cli::serveLive(o.live, signals, scene, render, liveStart(o, cluster.layout().text()));
    if (recorder) {
      cluster.close();
      writeTrace(recorder, o.traceMessages);
    }
    return status;
  }
  const FrameSource source{.submit = [&](const sb::Camera& c, const sb::FrameRequest& r) { cluster.submitFrame(c, r); },
                           .collect = [&] { return cluster.collectFrame(); },
                           .depth = o.pipelineDepth};
  const RunSummary run = renderSequence(sb::cli::sequenceOptions(o), path, scene, source);
  if (recorder) {  // the close messages are part of the run
    cluster.close();
    writeTrace(recorder, o.traceMessages);
  }
  const sb::ClusterLayout& layout = cluster.layout();
  fmt::print(
      "sortboth-viewer: {} frames, mode {}, layout {} ({} clusters, {} nodes), data {}, DPBP on {}, compositing on {} "
      "-> {}\n",
      o.frames, o.mode, layout.text(), layout.clusters(), layout.nodes(), o.data, cluster.dpbpDevice(),
      sb::cli::compositeDevices(run.last), sb::cli::frameFileName(o.out, 0));
  sb::cli::printMemorySummary(run.last);  // before the table: scripts read its last line
  sb::cli::printFrameSummary(run.frameMs, run.intervalMs);
  if (run.skipped > 0) fmt::print("sortboth-viewer: --resume skipped {} frames already on disk\n", run.skipped);
  return 0;
}

int run(sb::MpiSession& mpi, sb::ShutdownSignals& signals, const ViewerOptions& o) {
  std::unique_ptr<sb::Transport> world = mpi.world();
  if (o.pingPong) return pingPong(*world);
  sb::RecordingTransport* recorder = recordMessages(world, o.traceMessages);
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  sb::cli::frameFileName(o.out, 0);  // a bad pattern fails before any work, on every rank
  if (o.layout.empty() && world->size() > 1)
    throw sb::Error(sb::ErrorCode::InvalidArgument, "several ranks need --layout KxN (or --layout auto)");
  const sb::cli::CameraPath path = sb::cli::CameraPath::parse(o.camera);
  sb::ClusterConfig config = clusterConfig(o);
  const bool distributed = config.data == sb::DataPlacement::Distributed;
  if (distributed && o.layout.empty())
    throw sb::Error(sb::ErrorCode::InvalidArgument,
                    "--data distributed spreads the model over render ranks: it needs --layout");
  const sb::Scene scene = loadOnEveryRank(mpi, *world, o, config);
  path.at(scene, 0, o.frames, float(size.width) / float(size.height));  // a bad gltf:N fails here, on every rank alike
  if (o.layout.empty()) return runSingleProcess(signals, o, scene, path);

  if (!distributed) config.layout = chooseLayout(o, world->size(), scene.triangleCount(), world->rank() == 0);
  sb::ClusterRenderer cluster(*world, scene, config);
  if (cluster.isClient()) return runClient(signals, o, scene, path, cluster, recorder);
  cluster.serve();
  writeTrace(recorder, o.traceMessages);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sb::ShutdownSignals signals;  // before MPI starts threads: they inherit the blocked signals
  sb::MpiSession mpi(argc, argv);
  CLI::App app{"sortboth-viewer: sort-both distributed rendering over MPI into an EXR sequence"};
  ViewerOptions o;
  sb::cli::addViewerOptions(app, o);
  app.footer("Example: mpirun -np 5 sortboth-viewer --layout 2x2 --frames 8 --out out/frame_%04d.exr");
  return sb::cli::runTool(
      "sortboth-viewer", app, argc, argv,
      [&] {
        sb::cli::refuseUnusedViewerOptions(app, o);
        return run(mpi, signals, o);
      },
      [&] { mpi.abort(1); });
}
