// sortboth-viewer: the sort-both frame pipeline over MPI. Rank 0 is client and display:
// it partitions each frame with DPBP over the clusters' capacities and sends each cluster
// head its tile and group list. The head splits them into depth slabs and sends each node
// its slab; nodes render and composite with a schedule over the cluster's communicator;
// the head returns the finished tile and rank 0 writes the frame.
// Without --layout (one process) it renders the reference frames itself.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "common/arguments.hpp"
#include "common/camera_path.hpp"
#include "common/cli_main.hpp"
#include "common/model_arguments.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/mpi_transport.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/performance_model.hpp"
#include "sortboth/screen_cost_map.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/slab_shares.hpp"
#include "sortboth/sortboth.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kAssignTag = 10;
constexpr int kSlabTag = 15;
constexpr int kTileTag = 20;
constexpr int kOverlayTag = 30;
constexpr int kNodeStatsTag = 40;
constexpr int kRenderTimeTag = 45;  // node -> its head: this frame's render ms (slab shares)

// What a render node reports to rank 0 after each frame.
struct NodeStats {
  double renderMs = 0;
  double compositeMs = 0;
  uint64_t trianglesDrawn = 0;
  uint64_t bytesInCluster = 0;  // sent to cluster peers while compositing this frame
  uint64_t bytesHeadToNodes = 0;  // slab assignments (heads only)
};

struct Options {
  sb::cli::ModelArguments model;
  std::string layout;
  std::string weights;
  std::string mode = "sort-both";
  std::string schedule = "ilca";
  std::string size = "1280x960";
  uint32_t frames = 8;
  std::string out = "out/frame_%04d.exr";
  std::string stats;
  std::string camera = "orbit";
  bool overlay = false;
  std::string network = "modern";
  bool pingPong = false;
  std::string calibration;
  bool renderFeedback = true;
  bool sparse = true;
  bool balancedStrips = false;
};

// A distinct colour per index (golden-ratio hues), for the overlay.
glm::vec3 falseColour(uint32_t i) {
  const float h = std::fmod(0.13f + 0.618034f * float(i), 1.0f) * 6.0f;
  const float x = 1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f);
  const glm::vec3 rgb = h < 1 ? glm::vec3(1, x, 0) : h < 2 ? glm::vec3(x, 1, 0) : h < 3 ? glm::vec3(0, 1, x)
                        : h < 4 ? glm::vec3(0, x, 1) : h < 5 ? glm::vec3(x, 0, 1) : glm::vec3(1, 0, x);
  return 0.25f + 0.75f * rgb;
}

// The layer's footprint in node `i`'s colour: composited like the layers themselves, the
// front-most covering node wins, which is the node that produced the visible pixel.
sb::Image ownerLayer(const sb::Image& layer, uint32_t node) {
  sb::Image ids(layer.width(), layer.height());
  const glm::vec3 c = falseColour(node);
  for (uint32_t y = 0; y < layer.height(); ++y)
    for (uint32_t x = 0; x < layer.width(); ++x)
      if (layer.pixel(x, y)[3] > 0) ids.setPixelValue(x, y, glm::vec4(c, 1.0f));
  return ids;
}

std::string overlayPath(const std::string& framePath) {
  std::filesystem::path p(framePath);
  return (p.parent_path() / (p.stem().string() + "_overlay.png")).string();
}

std::string framePath(const std::string& pattern, uint32_t frame) {
  char buffer[4096];
  std::snprintf(buffer, sizeof buffer, pattern.c_str(), frame);
  return buffer;
}

sb::Camera frameCamera(const sb::cli::CameraPath& path, const sb::Scene& scene, uint32_t frame, uint32_t frames,
                       const sb::cli::FrameSize& size) {
  return path.at(scene, frame, frames, float(size.width) / float(size.height));
}

double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// The end-of-run summary on rank 0: first frame (shader compilation, first-touch memory)
// apart from the steady state.
void printSummary(const std::vector<double>& frameMs) {
  if (frameMs.empty()) return;
  std::vector<double> rest(frameMs.begin() + 1, frameMs.end());
  std::sort(rest.begin(), rest.end());
  const double median = rest.empty() ? frameMs[0] : rest[rest.size() / 2];
  fmt::print("{:<8} {:>14} {:>16} {:>14} {:>8}\n", "frames", "first frame ms", "median frame ms", "max frame ms", "fps");
  fmt::print("{:<8} {:>14.1f} {:>16.1f} {:>14.1f} {:>8.2f}\n", frameMs.size(), frameMs[0], median,
             rest.empty() ? frameMs[0] : rest.back(), 1000.0 / median);
}

void writeStats(std::ofstream& stats, uint32_t frame, double frameMs, const sb::PartitionMetrics* m,
                const std::vector<NodeStats>& nodes = {}, uint64_t clientBytes = 0, uint64_t displayBytes = 0) {
  if (!stats) return;
  nlohmann::json line{{"frame", frame}, {"frame_ms", frameMs}};
  if (m) line.update({{"partition_ms", m->partitionMs}, {"overlap", m->overlapMeasured}, {"imbalance", m->imbalanceTriangles}});
  if (!nodes.empty()) {
    nlohmann::json render = nlohmann::json::array(), composite = nlohmann::json::array(), triangles = nlohmann::json::array();
    uint64_t intra = 0, assignments = 0;
    for (const NodeStats& n : nodes) {
      render.push_back(n.renderMs), composite.push_back(n.compositeMs), triangles.push_back(n.trianglesDrawn);
      intra += n.bytesInCluster, assignments += n.bytesHeadToNodes;
    }
    line.update({{"node_render_ms", render}, {"node_composite_ms", composite}, {"node_triangles", triangles},
                 {"bytes_client_to_heads", clientBytes}, {"bytes_heads_to_nodes", assignments}, {"bytes_inside_clusters", intra},
                 {"bytes_to_display", displayBytes}});
  }
  stats << line.dump() << "\n";
}

// The --stats file (its folder created); an unwritable path is an error, not silence.
std::ofstream openStats(const std::string& path) {
  std::ofstream stats;
  if (path.empty()) return stats;
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  stats.open(p);
  if (!stats) throw sb::Error(sb::ErrorCode::Io, "cannot write the stats file " + path);
  return stats;
}

// Writes frames on a thread of its own, so EXR encoding (tens of ms at 1280x960) overlaps
// the next frame instead of adding to it. At most two frames wait; the first write error
// is rethrown by push() or finish().
class FrameWriter {
 public:
  FrameWriter() : thread_([this] { loop(); }) {}
  ~FrameWriter() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  void push(std::string path, sb::Image image) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < 2 || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.emplace_back(std::move(path), std::move(image));
    changed_.notify_all();
  }
  void finish() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (true) {
      changed_.wait(lock, [&] { return done_ || !queue_.empty(); });
      if (queue_.empty()) return;
      auto [path, image] = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      try {
        if (std::filesystem::path(path).has_parent_path()) std::filesystem::create_directories(std::filesystem::path(path).parent_path());
        sb::writeImage(path, image);
      } catch (...) {
        lock.lock();
        error_ = std::current_exception();
        busy_ = false;
        changed_.notify_all();
        continue;
      }
      lock.lock();
      busy_ = false;
      changed_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<std::string, sb::Image>> queue_;
  bool done_ = false, busy_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

void progress(uint32_t done, uint32_t total, Clock::time_point start) {
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  const double fps = done / std::max(s, 1e-9);
  std::fprintf(stderr, "\rframe %u/%u  %.2f fps  ETA %.0f s   ", done, total, fps, (total - done) / std::max(fps, 1e-9));
  if (done == total) std::fprintf(stderr, "\n");
}

int runSingle(const Options& o, const sb::cli::CameraPath& path, const sb::Scene& scene, const sb::cli::FrameSize& size) {
  sb::VulkanDevice device;
  sb::Renderer renderer(device, scene);
  std::ofstream stats = openStats(o.stats);
  const auto start = Clock::now();
  std::vector<double> frameMs;
  FrameWriter writer;
  for (uint32_t f = 0; f < o.frames; ++f) {
    const auto frameStart = Clock::now();
    const sb::Image frame = renderer.render(frameCamera(path, scene, f, o.frames, size), {.frameWidth = size.width, .frameHeight = size.height});
    writer.push(framePath(o.out, f), frame);
    frameMs.push_back(msSince(frameStart));
    writeStats(stats, f, frameMs.back(), nullptr);
    progress(f + 1, o.frames, start);
  }
  writer.finish();
  fmt::print("sortboth-viewer: {} frames (single process) -> {}\n", o.frames, framePath(o.out, 0));
  printSummary(frameMs);
  return 0;
}

// Calibrates the virtual cluster's network against this transport: rank 0 and 1 bounce
// small and large messages; prints {"latency_us", "gbps"} (one way).
int pingPong(sb::Transport& world) {
  if (world.size() < 2) throw sb::Error(sb::ErrorCode::InvalidArgument, "--ping-pong needs at least 2 ranks");
  auto roundTripMs = [&](size_t bytes, int repeats) {
    std::vector<uint8_t> buffer(bytes, 1);
    const auto start = Clock::now();
    for (int i = 0; i < repeats; ++i) {
      if (world.rank() == 0) world.send(1, 50, buffer), world.recv(1, 51, buffer);
      if (world.rank() == 1) world.recv(0, 50, buffer), world.send(0, 51, buffer);
    }
    return msSince(start) / repeats;
  };
  roundTripMs(8, 20);  // warm-up
  const double small = roundTripMs(8, 500) / 2, large = roundTripMs(4 << 20, 20) / 2;
  if (world.rank() == 0) {
    const double gbps = double(4 << 20) * 8 / ((large - small) * 1e-3) / 1e9;
    fmt::print("{}\n", nlohmann::json{{"latency_us", small * 1e3}, {"gbps", gbps}, {"ranks", world.size()}}.dump());
  }
  return 0;
}

int run(sb::MpiSession& mpi, const Options& o) {
  std::unique_ptr<sb::Transport> world = mpi.world();
  if (o.pingPong) return pingPong(*world);
  const int rank = world->rank(), worldSize = world->size();
  const sb::cli::FrameSize size = sb::cli::parseSize(o.size);
  const sb::PipelineMode mode = sb::parsePipelineMode(o.mode);
  if (std::string(o.out).find('%') == std::string::npos) throw sb::Error(sb::ErrorCode::InvalidArgument, "--out needs a %d-style frame number, e.g. out/frame_%04d.exr");
  if (o.balancedStrips && !o.sparse) {
    throw sb::Error(sb::ErrorCode::InvalidArgument, "--balanced-strips on needs --sparse on (dense pieces cost their rows)");
  }
  if (o.layout.empty() && worldSize > 1) throw sb::Error(sb::ErrorCode::InvalidArgument, "several ranks need --layout KxN (or --layout auto)");
  const sb::cli::CameraPath path = sb::cli::CameraPath::parse(o.camera);

  // The scene on every rank; a failure anywhere stops everyone together.
  std::optional<sb::Scene> scene;
  std::string loadError;
  try {
    scene = sb::cli::loadScene(o.model);
  } catch (const std::exception& e) {
    loadError = e.what();
  }
  if (!mpi.allSucceeded(!loadError.empty() ? false : true)) {
    throw sb::Error(sb::ErrorCode::Load, loadError.empty() ? "another rank failed to load the model" : loadError);
  }
  frameCamera(path, *scene, 0, o.frames, size);  // a bad gltf:N fails here, on every rank alike
  if (o.layout.empty()) return runSingle(o, path, *scene, size);

  // Clusters by mode: sort-first = one node per cluster, sort-last = one cluster.
  sb::ClusterLayout requested;
  if (o.layout == "auto") {  // the planner: the K that minimises the modelled server time
    const sb::PerformanceModel model = o.calibration.empty() ? sb::defaultLavapipeModel() : sb::loadPerformanceModel(o.calibration);
    const auto nodes = static_cast<uint32_t>(std::max(worldSize - 1, 1));
    const sb::LayoutPlan plan = sb::planLayout(model, nodes, size.width, size.height, scene->triangleCount(), sb::NetworkModel::preset(o.network));
    requested = plan.layout();
    if (rank == 0) fmt::print("sortboth-viewer: --layout auto chose {} for {} render nodes (network {}, model {})\n", requested.text(), nodes,
                              o.network, o.calibration.empty() ? "built-in lavapipe" : o.calibration);
  } else {
    requested = sb::ClusterLayout::parse(o.layout);
  }
  const sb::ClusterLayout layout = requested.forMode(mode);
  const std::vector<uint32_t>& clusters = layout.sizes;
  const uint32_t nodes = layout.nodes();
  if (static_cast<uint32_t>(worldSize) != nodes + 1) {
    throw sb::Error(sb::ErrorCode::InvalidArgument, fmt::format("layout {} needs {} ranks (1 client + {} render nodes), mpirun started {}",
                                                                o.layout, nodes + 1, nodes, worldSize));
  }
  std::vector<float> weights(nodes, 1.0f);
  if (!o.weights.empty()) {
    weights = sb::cli::parseWeightList(o.weights);
    if (weights.size() != nodes) throw sb::Error(sb::ErrorCode::InvalidArgument, fmt::format("--weights needs {} values", nodes));
  }
  // World rank of node j is j + 1; cluster k holds nodes [first[k], first[k] + clusters[k]).
  std::vector<uint32_t> first(clusters.size(), 0);
  for (uint32_t k = 0; k < layout.clusters(); ++k) first[k] = layout.firstNode(k);
  std::vector<std::unique_ptr<sb::Transport>> clusterComms;
  int myCluster = -1;
  for (size_t k = 0; k < clusters.size(); ++k) {
    std::vector<int> members;
    for (uint32_t j = 0; j < clusters[k]; ++j) members.push_back(int(first[k] + j + 1));
    auto comm = world->subgroup(members);
    if (comm) myCluster = int(k);
    clusterComms.push_back(std::move(comm));
  }
  // The client and the cluster heads: tile assignments go down it and tiles come back up
  // (head of cluster k is rank k + 1 in it); per-node stats use the world.
  std::vector<int> clientAndHeads{0};
  for (uint32_t k = 0; k < layout.clusters(); ++k) clientAndHeads.push_back(int(first[k] + 1));
  const std::unique_ptr<sb::Transport> heads = world->subgroup(clientAndHeads);
  std::ofstream stats = rank == 0 ? openStats(o.stats) : std::ofstream();

  if (rank == 0) {
    auto dpbp = sb::makePartitioner("dpbp");
    std::vector<float> capacity;
    for (size_t k = 0; k < clusters.size(); ++k)
      capacity.push_back(std::accumulate(weights.begin() + first[k], weights.begin() + first[k] + clusters[k], 0.0f));
    // Learnt from the times the nodes report (--render-feedback): the next frame's tiles.
    sb::ScreenCostMap costMap(size.width, size.height);
    const auto start = Clock::now();
    std::vector<double> frameMs;
    FrameWriter writer;
    for (uint32_t f = 0; f < o.frames; ++f) {
      const auto frameStart = Clock::now();
      sb::setMpiFrameId(*world, f + 1);
      sb::setMpiFrameId(*heads, f + 1);
      const sb::Camera camera = frameCamera(path, *scene, f, o.frames, size);
      sb::PartitionRequest request{.frameWidth = size.width, .frameHeight = size.height, .camera = &camera, .scene = &*scene,
                                   .weights = capacity, .options = sb::pipelinePartitionOptions(),
                                   .costMap = o.renderFeedback ? &costMap : nullptr};
      const sb::Partition partition = dpbp->partition(request);
      uint64_t clientBytes = 0, displayBytes = 0;
      for (size_t k = 0; k < clusters.size(); ++k) {
        const sb::NodeWork& work = partition.nodes[k];
        const std::vector<uint8_t> message = sb::TileAssignment{work.rects[0], work.groups}.encode();
        heads->send(int(k + 1), kAssignTag, message);
        clientBytes += message.size();  // to the head only
      }
      sb::Image frame(size.width, size.height), overlay(size.width, size.height);
      for (size_t k = 0; k < clusters.size(); ++k) {
        const sb::Rect tile = partition.nodes[k].rects[0];
        sb::Image piece(tile.width, tile.height);
        heads->recv(int(k + 1), kTileTag, piece.bytes());
        displayBytes += piece.bytes().size();
        sb::pasteTile(frame, piece, tile.x, tile.y);
        if (o.overlay) {  // node colour where geometry is, the cluster's colour (dimmed) elsewhere
          sb::Image owners(tile.width, tile.height);
          heads->recv(int(k + 1), kOverlayTag, owners.bytes());
          const glm::vec3 cluster = falseColour(uint32_t(k) + 101) * 0.35f;
          for (uint32_t y = 0; y < tile.height; ++y)
            for (uint32_t x = 0; x < tile.width; ++x) {
              const bool border = x == 0 || y == 0;
              const glm::vec4 v = owners.pixelValue(x, y);
              owners.setPixelValue(x, y, border ? glm::vec4(1) : v.a > 0 ? v : glm::vec4(cluster, 1.0f));
            }
          sb::pasteTile(overlay, owners, tile.x, tile.y);
        }
      }
      const std::string path = framePath(o.out, f);
      if (o.overlay) writer.push(overlayPath(path), std::move(overlay));
      writer.push(path, std::move(frame));
      std::vector<NodeStats> nodeStats(nodes);
      for (uint32_t j = 0; j < nodes; ++j) {
        world->recv(int(j + 1), kNodeStatsTag, {reinterpret_cast<uint8_t*>(&nodeStats[j]), sizeof(NodeStats)});
      }
      if (o.renderFeedback) {
        // Each cluster's render work at reference speed against the cost DPBP gave it.
        std::vector<double> work(clusters.size(), 0.0);
        for (uint32_t j = 0; j < nodes; ++j) work[layout.clusterOf(j)] += nodeStats[j].renderMs * weights[j];
        costMap.learn(partition, work);
      }
      frameMs.push_back(msSince(frameStart));
      writeStats(stats, f, frameMs.back(), &partition.metrics, nodeStats, clientBytes, displayBytes);
      progress(f + 1, o.frames, start);
    }
    writer.finish();
    fmt::print("sortboth-viewer: {} frames, mode {}, layout {} ({} clusters, {} nodes) -> {}\n", o.frames, o.mode, o.layout,
               clusters.size(), nodes, framePath(o.out, 0));
    printSummary(frameMs);
    return 0;
  }

  // A render node.
  sb::Transport& cluster = *clusterComms[size_t(myCluster)];
  const uint32_t index = static_cast<uint32_t>(cluster.rank());
  std::vector<float> clusterWeights(weights.begin() + first[size_t(myCluster)],
                                    weights.begin() + first[size_t(myCluster)] + clusters[size_t(myCluster)]);
  sb::VulkanDevice device;
  sb::Renderer renderer(device, *scene);
  auto schedule = sb::makeSchedule(o.schedule);
  const bool depthMode = sb::usesDepthCompositing(mode);
  // The head learns its nodes' slab shares from the render times they send it (--render-feedback).
  sb::SlabShares slabShares(static_cast<uint32_t>(clusterWeights.size()));
  const bool learnShares = o.renderFeedback && clusterWeights.size() > 1;
  for (uint32_t f = 0; f < o.frames; ++f) {
    sb::setMpiFrameId(*world, f + 1);
    if (heads) sb::setMpiFrameId(*heads, f + 1);
    const sb::Camera camera = frameCamera(path, *scene, f, o.frames, size);
    // Phase 2: the head gets (tile, groups) from the client, splits them into slabs (or an
    // object split in depth mode) and sends every node its (tile, front, back, groups).
    uint64_t headBytes = 0;
    sb::SlabAssignment mine;
    if (index == 0) {
      const sb::TileAssignment tile = sb::TileAssignment::decode(heads->recvMessage(0, kAssignTag));
      std::vector<sb::SlabAssignment> split = sb::splitTile(*scene, camera, size.width, size.height, tile,
                                                            learnShares ? slabShares.weights(clusterWeights) : clusterWeights, mode);
      for (uint32_t j = 1; j < split.size(); ++j) {
        const std::vector<uint8_t> message = split[j].encode();
        cluster.send(int(j), kSlabTag, message);
        headBytes += message.size();
      }
      mine = std::move(split[0]);
    } else {
      mine = sb::SlabAssignment::decode(cluster.recvMessage(0, kSlabTag));
    }
    sb::RenderRequest request{.frameWidth = size.width, .frameHeight = size.height, .tile = mine.tile, .slab = mine.slab,
                              .groups = std::move(mine.groups)};
    request.readDepth = depthMode;
    const sb::Image layer = renderer.render(camera, request);
    NodeStats report{.renderMs = renderer.lastStats().totalMs, .trianglesDrawn = renderer.lastStats().trianglesDrawn,
                   .bytesHeadToNodes = headBytes};
    const uint64_t sentBefore = cluster.counters().sentBy(cluster.worldRank(cluster.rank()));
    sb::CompositeJob job{.layer = &layer, .mode = depthMode ? sb::CompositeMode::Depth : sb::CompositeMode::Over, .gatherRank = 0,
                         .sparse = o.sparse, .balanceRows = o.balancedStrips};
    sb::CompositeResult result = schedule->run(cluster, job);
    report.compositeMs = result.compositeMs + result.gatherMs;
    report.bytesInCluster = cluster.counters().sentBy(cluster.worldRank(cluster.rank())) - sentBefore;
    if (index == 0) heads->send(0, kTileTag, result.image->bytes());
    if (learnShares) {
      const double time = report.trianglesDrawn > 0 ? report.renderMs : 0.0;  // an empty slab teaches nothing
      if (index == 0) {
        std::vector<double> times(clusterWeights.size(), 0.0);
        times[0] = time;
        for (uint32_t j = 1; j < times.size(); ++j) cluster.recv(int(j), kRenderTimeTag, {reinterpret_cast<uint8_t*>(&times[j]), sizeof(double)});
        slabShares.learn(times);
      } else {
        cluster.send(0, kRenderTimeTag, {reinterpret_cast<const uint8_t*>(&time), sizeof(double)});
      }
    }
    if (o.overlay) {  // the same schedule over the owner layers tells which node made each pixel
      sb::Image ids = ownerLayer(layer, first[size_t(myCluster)] + index);
      if (depthMode) ids.depth() = layer.depth();
      const sb::CompositeJob idJob{.layer = &ids, .mode = job.mode, .gatherRank = 0};
      sb::CompositeResult owners = schedule->run(cluster, idJob);
      if (index == 0) heads->send(0, kOverlayTag, owners.image->bytes());
    }
    world->send(0, kNodeStatsTag, {reinterpret_cast<const uint8_t*>(&report), sizeof report});
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sb::MpiSession mpi(argc, argv);
  CLI::App app{"sortboth-viewer: sort-both distributed rendering over MPI into an EXR sequence"};
  Options o;
  sb::cli::addModelOptions(app, o.model);
  app.add_option("--layout", o.layout, "KxN (K clusters of N nodes), a,b,c (uneven clusters) or auto (the planner); world size = nodes + 1");
  app.add_option("--network", o.network, "--layout auto: network preset the planner assumes (2004, modern)")->capture_default_str();
  app.add_flag("--ping-pong", o.pingPong, "Measure this transport's latency and bandwidth between ranks 0 and 1 (for the virtual cluster) and exit");
  app.add_option("--calibration", o.calibration, "--layout auto: performance model from sortboth-bench plan --save");
  app.add_option("--weights", o.weights, "Node capabilities w1,w2,... (one per render node)");
  app.add_option("--render-feedback", o.renderFeedback,
                 "Balance by measured render times: the client's DPBP learns a screen cost map, heads learn slab shares (on/off)")
      ->capture_default_str();
  app.add_option("--sparse", o.sparse,
                 "Send layer pieces inside clusters in the active-pixel encoding: empty pixels are not sent (on/off)")
      ->capture_default_str();
  app.add_option("--balanced-strips", o.balancedStrips,
                 "With --sparse, ilca / direct-send: strips split where the nodes' active pixels are equal, not into equal "
                 "rows (one extra exchange of per-row counts first, which waits for every node's render) (on/off)")
      ->capture_default_str();
  app.add_option("--mode", o.mode, "sort-both, sort-first, sort-last, sort-last-depth or sort-both-depth")->capture_default_str();
  app.add_option("--schedule", o.schedule, "Compositing schedule inside clusters")->capture_default_str();
  app.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  app.add_option("--frames", o.frames, "Frames of the orbit")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--out", o.out, "Output pattern (EXR), frames numbered from 0")->capture_default_str();
  app.add_option("--stats", o.stats, "One JSON line per frame (rank 0)");
  app.add_flag("--overlay", o.overlay, "Also write <frame>_overlay.png: which cluster (tile, dim colour) and node (slab) made each pixel");
  app.add_option("--camera", o.camera, "orbit, gltf[:N] (the model's camera N) or a JSON key-frame file "
                                       "{\"keyframes\":[{\"frame\",\"azimuth\",\"elevation\",\"distance\"}]}")
      ->capture_default_str();
  app.footer("Example: mpirun -np 5 sortboth-viewer --layout 2x2 --frames 8 --out out/frame_%04d.exr");
  return sb::cli::runTool("sortboth-viewer", app, argc, argv, [&] { return run(mpi, o); }, [&] { mpi.abort(1); });
}
