// ClusterRenderer: sets up the communicators of a layout, then drives one frame at a
// time: rank 0 sends every render rank the frame command (camera and size), runs the
// client role and assembles the tiles; render ranks run the head and node roles.
// docs/architecture.md follows one frame through this file.
#include "pipeline/assignments.hpp"
#include "sortboth/cluster_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <new>
#include <utility>

#include "composite/merger_choice.hpp"
#include "pipeline/client_role.hpp"
#include "pipeline/display_tiles.hpp"
#include "pipeline/frame_messages.hpp"
#include "pipeline/head_role.hpp"
#include "pipeline/node_role.hpp"
#include "pipeline/owner_overlay.hpp"
#include "sortboth/error.hpp"
#include "sortboth/memory_budget.hpp"
#include "sortboth/renderer.hpp"
#include "sortboth/vulkan_device.hpp"
#include "support/stopwatch.hpp"

namespace sb {
namespace {

using Clock = std::chrono::steady_clock;
using detail::msSince;

// The same checks on every rank, so an impossible configuration fails everywhere alike.
std::vector<float> checkedCapability(const ClusterConfig& config, const ClusterLayout& layout, int worldSize) {
  // Summed wide: ClusterLayout::sizes is a public field, not only what parse() accepts.
  uint64_t sum = 0;
  for (uint32_t n : layout.sizes) {
    if (n == 0) throw Error(ErrorCode::InvalidArgument, "a cluster of the layout has no nodes");
    sum += n;
  }
  if (sum == 0) throw Error(ErrorCode::InvalidArgument, "the layout has no render nodes");
  if (sum + 1 != uint64_t(worldSize)) {
    throw Error(ErrorCode::InvalidArgument, "layout " + config.layout.text() + " needs " + std::to_string(sum + 1) +
                                                " ranks (1 client + " + std::to_string(sum) +
                                                " render nodes), the transport has " + std::to_string(worldSize));
  }
  const auto nodes = static_cast<uint32_t>(sum);
  std::vector<float> capability = config.capability.empty() ? std::vector<float>(nodes, 1.0f) : config.capability;
  if (capability.size() != nodes) {
    throw Error(ErrorCode::InvalidArgument, std::to_string(capability.size()) + " capabilities for " +
                                                std::to_string(nodes) + " render nodes (one per node)");
  }
  for (float c : capability)
    if (!(c > 0) || !std::isfinite(c))
      throw Error(ErrorCode::InvalidArgument, "node capabilities must be positive and finite");
  const CompositeJob job{.mode = usesDepthCompositing(config.mode) ? CompositeMode::Depth : CompositeMode::Over,
                         .sparse = config.sparse,
                         .balanceRows = config.balanceRows};
  checkScheduleCanRun(config.schedule, job);
  if (!(config.rankTimeoutSeconds >= 0))
    throw Error(ErrorCode::InvalidArgument, "the rank timeout must be 0 (none) or positive seconds");
  if (config.pipelineDepth < 1 || config.pipelineDepth > 2) {
    throw Error(ErrorCode::InvalidArgument,
                "the pipeline depth must be 1 or 2, got " + std::to_string(config.pipelineDepth));
  }
  if (const std::string why = placementRefusal(config.mode, config.data); !why.empty())
    throw Error(ErrorCode::InvalidArgument, why);
  if (config.responseFeedback && !config.renderFeedback)
    throw Error(ErrorCode::InvalidArgument, "response feedback is part of render feedback: turn that on too");
  if (config.responseFeedback && config.pipelineDepth != 1) {
    throw Error(ErrorCode::InvalidArgument,
                "response feedback needs pipeline depth 1: with 2, a tile waits for rank 0 to collect it, and its "
                "arrival says nothing");
  }
  return capability;
}

// With distributed data: the groups each node of cluster k owns.
std::vector<GroupRange> clusterOwners(const Scene& scene, const ClusterLayout& layout,
                                      const std::vector<float>& capability, uint32_t k) {
  const uint32_t first = layout.firstNode(k);
  return ownedGroupRuns(scene.groups,
                        std::vector<float>(capability.begin() + first, capability.begin() + first + layout.sizes[k]));
}

void checkDistributable(const Scene& scene) {
  for (const DrawGroup& g : scene.groups) {
    if (g.translucent) {
      throw Error(ErrorCode::InvalidArgument,
                  "distributed data needs an opaque scene: depth compositing keeps only the nearest fragment, and " +
                      scene.name + " has translucent groups (use --data replicated)");
    }
  }
}

void checkSlab(const DepthSlab& slab) {
  if (std::isnan(slab.front) || std::isnan(slab.back) || slab.front > slab.back) {
    throw Error(ErrorCode::Transport, "slab assignment: the depth slab is not an interval");
  }
}

}  // namespace

GroupRange groupsToHold(const Scene& metadata, const ClusterConfig& config, int worldRank, int worldSize) {
  const ClusterLayout layout = config.layout.forMode(config.mode);
  const std::vector<float> capability = checkedCapability(config, layout, worldSize);
  const GroupRange all{0, uint32_t(metadata.groups.size())};
  if (config.data == DataPlacement::Replicated) return all;
  if (worldRank == 0) return {0, 0};
  if (worldRank < 0 || worldRank >= worldSize) throw Error(ErrorCode::InvalidArgument, "groupsToHold: no such rank");
  const auto node = uint32_t(worldRank - 1);
  const uint32_t k = layout.clusterOf(node);
  return clusterOwners(metadata, layout, capability, k)[node - layout.firstNode(k)];
}

struct ClusterRenderer::Impl {
  Transport& world;
  const Scene& scene;
  ClusterConfig config;
  ClusterLayout layout;
  std::vector<float> capability;
  std::unique_ptr<Transport> cluster;  // this render rank's cluster (head = rank 0)
  std::unique_ptr<Transport> heads;    // rank 0 and the heads (head of cluster k = rank k + 1)
  std::optional<VulkanDevice> ownDevice;
  VulkanDevice* device = nullptr;
  uint32_t frame = 0;
  bool closed = false, failed = false;
  std::pair<uint32_t, uint32_t> checkedSize{0, 0};  // the last frame size found to fit in memory

  // Rank 0.
  std::optional<detail::ClientRole> client;
  struct InFlight {  // a submitted frame whose tiles rank 0 has not collected yet
    uint32_t frame = 0;
    FrameRequest request;
    Partition partition;
    Clock::time_point start;
    std::vector<Clock::time_point> assigned;  // per cluster: its tile assignment sent
    uint64_t bytesClientToHeads = 0;
  };
  std::deque<InFlight> inFlight;  // oldest first
  // Render ranks.
  uint32_t node = 0, myCluster = 0;
  std::optional<Renderer> renderer;
  std::unique_ptr<CompositingSchedule> schedule;
  std::optional<detail::HeadRole> head;
  std::optional<detail::NodeRole> nodeRole;
  std::optional<detail::MergerChoice> merger;

  Impl(Transport& w, const Scene& s, ClusterConfig c, VulkanDevice* given)
      : world(w), scene(s), config(std::move(c)), layout(config.layout.forMode(config.mode)), device(given) {
    capability = checkedCapability(config, layout, world.size());
    std::vector<int> clientAndHeads{0};
    for (uint32_t k = 0; k < layout.clusters(); ++k) {
      std::vector<int> members;
      for (uint32_t j = 0; j < layout.sizes[k]; ++j) members.push_back(int(layout.firstNode(k) + j + 1));
      if (auto comm = world.subgroup(members)) {
        cluster = std::move(comm);
        myCluster = k;
      }
      clientAndHeads.push_back(int(layout.firstNode(k) + 1));
    }
    heads = world.subgroup(clientAndHeads);
    world.setReceiveTimeout(config.rankTimeoutSeconds);
    guarded([&] { checkSameMetadata(); });
    // Past the fingerprint every rank agrees on the groups, translucency included, so all
    // refuse alike (InvalidArgument, nothing announced), as for the configuration above.
    if (config.data == DataPlacement::Distributed) checkDistributable(scene);
    guarded([&] { world.rank() == 0 ? setUpClient() : setUpNode(); });
  }

  // Every rank must have grouped the same model alike (a stale copy of the file on one
  // node, other load options): rank 0's fingerprint goes to every render rank.
  void checkSameMetadata() {
    const uint64_t mine = metadataFingerprint(scene);
    if (world.rank() == 0) {
      for (int r = 1; r < world.size(); ++r)
        world.send(r, detail::tags::kMetadata, {reinterpret_cast<const uint8_t*>(&mine), sizeof mine});
      return;
    }
    uint64_t theirs = 0;
    world.recv(0, detail::tags::kMetadata, {reinterpret_cast<uint8_t*>(&theirs), sizeof theirs});
    if (theirs != mine) {
      throw Error(ErrorCode::InvalidArgument,
                  "rank " + std::to_string(world.rank()) + "'s scene " + scene.name +
                      " is not rank 0's: its groups, cells or boxes differ (another file, or other "
                      "load options?)");
    }
  }

  void setUpClient() {
    if (config.dpbpDevice != ComputeDevice::Cpu && !device) {
      try {
        device = &ownDevice.emplace();
      } catch (const Error& e) {
        if (config.dpbpDevice == ComputeDevice::Gpu) throw;  // asked for explicitly
      }
    }
    client.emplace(scene, layout, capability, config.renderFeedback, config.dpbpDevice, device,
                   pipelinePartitionOptions(), config.responseFeedback);
  }

  void setUpNode() {
    node = uint32_t(world.rank() - 1);
    if (config.data == DataPlacement::Replicated && scene.heldGroups) {
      throw Error(ErrorCode::InvalidArgument,
                  "rank " + std::to_string(world.rank()) +
                      " holds only some groups of its scene: replicated data needs all of them on every "
                      "render rank (or use --data distributed)");
    }
    std::vector<GroupRange> owners;
    if (config.data == DataPlacement::Distributed) {
      owners = clusterOwners(scene, layout, capability, myCluster);
      const GroupRange mine = owners[node - layout.firstNode(myCluster)];
      for (uint32_t g = mine.first; g < mine.end(); ++g) {
        if (!scene.holdsGroup(g)) {
          throw Error(ErrorCode::InvalidArgument, "rank " + std::to_string(world.rank()) + " owns groups " +
                                                      std::to_string(mine.first) + ".." +
                                                      std::to_string(mine.end() - 1) + " but its scene lacks group " +
                                                      std::to_string(g) + " (load it with sb::groupsToHold)");
        }
      }
    }
    if (!device) device = &ownDevice.emplace();
    renderer.emplace(*device, scene);
    schedule = makeSchedule(config.schedule);
    const uint32_t first = layout.firstNode(myCluster);
    if (cluster->rank() == 0) {
      head.emplace(std::vector<float>(capability.begin() + first, capability.begin() + first + layout.sizes[myCluster]),
                   config.mode, config.renderFeedback, std::move(owners));
    }
    nodeRole.emplace(*renderer, *schedule, config.mode, config.sparse, config.balanceRows, node);
    merger.emplace(config.compositeDevice, device);
  }

  // Runs fn; a failure is announced to every rank before it leaves this rank.
  template <typename Fn>
  auto guarded(Fn fn) -> decltype(fn()) {
    try {
      return fn();
    } catch (const Error& e) {
      fail(e.what());
      throw;
    } catch (const std::bad_alloc&) {
      const std::string what =
          "rank " + std::to_string(world.rank()) + " ran out of memory in frame " + std::to_string(frame);
      fail(what);
      throw Error(ErrorCode::OutOfMemory, what);
    } catch (const std::exception& e) {
      fail(e.what());
      throw Error(ErrorCode::Internal, e.what());  // not an sb::Error: nothing sortboth expected
    }
  }

  void fail(const std::string& what) {
    failed = true;
    world.announceFailure(what);
  }

  void setFrameIds(uint32_t id) {
    world.setFrameId(id);
    if (cluster) cluster->setFrameId(id);
    if (heads) heads->setFrameId(id);
  }

  ClusterFrame renderFrame(const Camera& camera, const FrameRequest& request) {
    if (world.rank() == 0 && !inFlight.empty()) {
      throw Error(ErrorCode::InvalidArgument,
                  "renderFrame: " + std::to_string(inFlight.size()) + " frames are in flight; collect them first");
    }
    submitFrame(camera, request);
    return collectFrame();
  }

  void submitFrame(const Camera& camera, const FrameRequest& request) {
    if (world.rank() != 0)
      throw Error(ErrorCode::InvalidArgument, "frames are asked for on rank 0; render ranks call serve()");
    if (failed) throw Error(ErrorCode::Transport, "the cluster renderer failed in an earlier frame");
    if (closed) throw Error(ErrorCode::InvalidArgument, "the cluster renderer is closed");
    if (inFlight.size() >= config.pipelineDepth) {
      throw Error(ErrorCode::InvalidArgument, "submitFrame: " + std::to_string(inFlight.size()) +
                                                  " frames are in flight, the pipeline depth; collectFrame first");
    }
    const uint32_t w = request.width, h = request.height;
    if (w == 0 || h == 0 || w > kMaxFrameSide || h > kMaxFrameSide) {
      throw Error(ErrorCode::InvalidArgument, "a frame must be 1 to " + std::to_string(kMaxFrameSide) +
                                                  " pixels on each side, got " + std::to_string(w) + "x" +
                                                  std::to_string(h));
    }
    if (checkedSize != std::pair{w, h}) {  // reads /proc: once per size
      checkFrameFits(w, h);
      checkedSize = {w, h};
    }
    if (uint64_t{w} * h < layout.clusters()) {
      throw Error(ErrorCode::InvalidArgument, "a " + std::to_string(w) + "x" + std::to_string(h) +
                                                  " frame is too small for " + std::to_string(layout.clusters()) +
                                                  " tiles");
    }
    if (!detail::isFinite(camera)) throw Error(ErrorCode::InvalidArgument, "the camera has a value that is not finite");
    if (request.sparse && *request.sparse != config.sparse) {
      checkScheduleCanRun(config.schedule,
                          {.mode = usesDepthCompositing(config.mode) ? CompositeMode::Depth : CompositeMode::Over,
                           .sparse = *request.sparse,
                           .balanceRows = config.balanceRows && *request.sparse});
    }
    guarded([&] { clientSubmit(camera, request); });
  }

  ClusterFrame collectFrame() {
    if (world.rank() != 0)
      throw Error(ErrorCode::InvalidArgument, "frames are collected on rank 0; render ranks call serve()");
    if (failed) throw Error(ErrorCode::Transport, "the cluster renderer failed in an earlier frame");
    if (inFlight.empty())
      throw Error(ErrorCode::InvalidArgument, "collectFrame: no frame is in flight (submitFrame first)");
    return guarded([&] { return clientCollect(); });
  }

  // Phase 1: the frame command to every render rank, DPBP, the tiles to the heads. The
  // partition learns from every frame collected so far (f-1 when f is still in flight).
  void clientSubmit(const Camera& camera, const FrameRequest& request) {
    InFlight f{.frame = ++frame, .request = request, .start = Clock::now()};
    setFrameIds(f.frame);
    const uint32_t w = request.width, h = request.height;
    const bool feedback = request.renderFeedback.value_or(config.renderFeedback);
    const detail::FrameCommand command{.frame = f.frame,
                                       .width = w,
                                       .height = h,
                                       .overlay = request.overlay,
                                       .sparse = request.sparse.value_or(config.sparse),
                                       .renderFeedback = feedback,
                                       .camera = camera};
    client->setFeedback(feedback);
    const std::vector<uint8_t> commandBytes = command.encode();
    for (int r = 1; r < world.size(); ++r) world.send(r, detail::tags::kFrameCommand, commandBytes);
    f.partition = client->partition(camera, w, h);
    for (uint32_t k = 0; k < layout.clusters(); ++k) {
      const std::vector<uint8_t> message = detail::ClientRole::assignment(f.partition, k).encode();
      f.assigned.push_back(Clock::now());
      heads->send(int(k + 1), detail::tags::kTileAssignment, message);
      f.bytesClientToHeads += message.size();
    }
    inFlight.push_back(std::move(f));
  }

  // Phase 3 of the oldest frame in flight: its tiles into place as they arrive, the nodes'
  // reports.
  ClusterFrame clientCollect() {
    const InFlight f = std::move(inFlight.front());
    inFlight.pop_front();
    setFrameIds(f.frame);
    const uint32_t w = f.request.width, h = f.request.height;
    const Partition& partition = f.partition;
    ClusterFrame out;
    FrameStats& stats = out.stats;
    stats.bytesClientToHeads = f.bytesClientToHeads;
    out.image = Image(w, h);
    if (f.request.overlay) out.overlay.emplace(w, h);
    stats.clusterResponseMs.assign(layout.clusters(), 0.0);
    std::vector<int> waiting;  // heads in the heads' group
    for (uint32_t k = 0; k < layout.clusters(); ++k) waiting.push_back(int(k + 1));
    while (!waiting.empty()) {
      const int from = heads->waitForFirst(waiting, detail::tags::kTile);
      waiting.erase(std::find(waiting.begin(), waiting.end(), from));
      const uint32_t k = uint32_t(from - 1);
      const Rect tile = partition.nodes[k].rects[0];
      Image piece(tile.width, tile.height);
      if (config.displayCompression == DisplayCompression::None) {  // straight into place, no copy
        heads->recv(from, detail::tags::kTile, piece.bytes());
        stats.clusterResponseMs[k] = msSince(f.assigned[k]);
        stats.bytesToDisplay += piece.bytes().size();
      } else {
        const std::vector<uint8_t> message = heads->recvMessage(from, detail::tags::kTile);
        stats.clusterResponseMs[k] = msSince(f.assigned[k]);
        const auto decodeStart = Clock::now();
        detail::decodeDisplayTile(message, config.displayCompression, piece);
        stats.displayDecodeMs += msSince(decodeStart);
        stats.bytesToDisplay += message.size();
      }
      pasteTile(out.image, piece, tile.x, tile.y);
      if (f.request.overlay) {
        heads->recv(from, detail::tags::kOverlay, piece.bytes());
        detail::decorateOwnerTile(piece, k);
        pasteTile(*out.overlay, piece, tile.x, tile.y);
      }
    }
    std::vector<double> renderMs;
    for (uint32_t j = 0; j < layout.nodes(); ++j) {
      stats.nodes.push_back(detail::decodeNodeReport(world.recvMessage(int(j + 1), detail::tags::kNodeReport)));
      renderMs.push_back(stats.nodes.back().renderMs);
      stats.bytesInsideClusters += stats.nodes.back().bytesInCluster;
      stats.bytesHeadsToNodes += stats.nodes.back().bytesHeadToNodes;
    }
    client->learn(partition, renderMs, stats.clusterResponseMs);
    stats.frame = f.frame;
    stats.width = w;
    stats.height = h;
    stats.partition = partition.metrics;
    stats.partitioner = client->partitionerName();
    stats.clientSceneBytes = scene.memoryBytes();
    stats.clientPeakRssBytes = peakResidentBytes();
    stats.frameMs = msSince(f.start);
    return out;
  }

  void serve() {
    if (world.rank() == 0)
      throw Error(ErrorCode::InvalidArgument, "serve runs on render ranks; rank 0 calls renderFrame()");
    if (failed) throw Error(ErrorCode::Transport, "the cluster renderer failed in an earlier frame");
    guarded([&] {
      while (true) {
        world.setFrameId(0);         // the command says which frame comes next
        world.setReceiveTimeout(0);  // rank 0 may take any time to choose its next camera
        const detail::FrameCommand command =
            detail::FrameCommand::decode(world.recvMessage(0, detail::tags::kFrameCommand));
        world.setReceiveTimeout(config.rankTimeoutSeconds);
        if (command.kind == detail::FrameCommand::Kind::Close) return;
        if (command.frame <= frame)
          throw Error(ErrorCode::Transport,
                      "frame command " + std::to_string(command.frame) + " after frame " + std::to_string(frame));
        frame = command.frame;
        nodeFrame(command);
      }
    });
  }

  void nodeFrame(const detail::FrameCommand& command) {
    setFrameIds(command.frame);
    const uint32_t w = command.width, h = command.height;
    const bool isHead = cluster->rank() == 0;
    const uint32_t n = layout.sizes[myCluster];
    nodeRole->setSparse(command.sparse);
    if (isHead) head->setFeedback(command.renderFeedback);
    SlabAssignment mine;
    uint64_t headBytes = 0;
    if (isHead) {
      const TileAssignment tile = TileAssignment::decode(heads->recvMessage(0, detail::tags::kTileAssignment));
      detail::checkTileInFrame(tile.tile, w, h, "tile assignment");
      detail::checkGroupIds(tile.groups, scene.groups.size(), "tile assignment");
      std::vector<SlabAssignment> split = head->split(scene, command.camera, w, h, tile);
      for (uint32_t j = 1; j < n; ++j) {
        const std::vector<uint8_t> message = split[j].encode();
        cluster->send(int(j), detail::tags::kSlabAssignment, message);
        headBytes += message.size();
      }
      mine = std::move(split[0]);
    } else {
      mine = SlabAssignment::decode(cluster->recvMessage(0, detail::tags::kSlabAssignment));
      detail::checkTileInFrame(mine.tile, w, h, "slab assignment");
      detail::checkGroupIds(mine.groups, scene.groups.size(), "slab assignment");
      checkSlab(mine.slab);
    }
    const ComputeDevice mergedOn = merger->chosen();
    detail::NodeOutput out = nodeRole->run(*cluster, command.camera, w, h, mine, command.overlay, merger->forFrame());
    merger->endFrame();
    out.report.bytesHeadToNodes = headBytes;
    out.report.compositeDevice = mergedOn;
    out.report.sceneBytes = scene.memoryBytes();
    out.report.sceneBufferBytes = renderer->sceneBufferBytes();
    out.report.peakRssBytes = peakResidentBytes();
    if (isHead) {
      if (config.displayCompression == DisplayCompression::None) {
        heads->send(0, detail::tags::kTile, out.tile->bytes());
      } else {
        const auto encodeStart = Clock::now();
        std::vector<uint8_t> message = detail::encodeDisplayTile(*out.tile, config.displayCompression);
        out.report.tileEncodeMs = msSince(encodeStart);
        heads->sendOwned(0, detail::tags::kTile, std::move(message));
      }
      if (command.overlay) heads->send(0, detail::tags::kOverlay, out.overlay->bytes());
    }
    if (command.renderFeedback && n > 1) {  // the head learns its nodes' slab shares
      if (isHead) {
        std::vector<double> times{out.report.renderMs};
        std::vector<uint64_t> triangles{out.report.trianglesDrawn};
        for (uint32_t j = 1; j < n; ++j) {
          const NodeFrameStats r = detail::decodeNodeReport(cluster->recvMessage(int(j), detail::tags::kSlabReport));
          times.push_back(r.renderMs);
          triangles.push_back(r.trianglesDrawn);
        }
        head->learn(times, triangles);
      } else {
        cluster->send(0, detail::tags::kSlabReport, detail::encodeNodeReport(out.report));
      }
    }
    world.send(0, detail::tags::kNodeReport, detail::encodeNodeReport(out.report));
  }

  void close() {
    if (world.rank() != 0 || closed) return;
    while (!inFlight.empty() && !failed) collectFrame();  // the heads' tiles are owed to rank 0
    closed = true;
    if (failed) return;  // the render ranks have left their loops already
    const std::vector<uint8_t> bytes = detail::FrameCommand{.kind = detail::FrameCommand::Kind::Close}.encode();
    for (int r = 1; r < world.size(); ++r) world.send(r, detail::tags::kFrameCommand, bytes);
  }
};

ClusterRenderer::ClusterRenderer(Transport& world, const Scene& scene, ClusterConfig config, VulkanDevice* device)
    : impl_(std::make_unique<Impl>(world, scene, std::move(config), device)) {}

ClusterRenderer::~ClusterRenderer() {
  try {
    impl_->close();
  } catch (...) {  // a destructor must not throw; the render ranks then see the transport end
  }
}

bool ClusterRenderer::isClient() const { return impl_->world.rank() == 0; }
const ClusterLayout& ClusterRenderer::layout() const { return impl_->layout; }
ClusterFrame ClusterRenderer::renderFrame(const Camera& camera, const FrameRequest& request) {
  return impl_->renderFrame(camera, request);
}
void ClusterRenderer::submitFrame(const Camera& camera, const FrameRequest& request) {
  impl_->submitFrame(camera, request);
}
ClusterFrame ClusterRenderer::collectFrame() { return impl_->collectFrame(); }
uint32_t ClusterRenderer::framesInFlight() const { return uint32_t(impl_->inFlight.size()); }
void ClusterRenderer::serve() { impl_->serve(); }
void ClusterRenderer::close() { impl_->close(); }

const char* ClusterRenderer::dpbpDevice() const {
  if (!impl_->client) return "none";
  const std::string name = impl_->client->partitionerName();
  return name == "dpbp-gpu" ? "gpu" : name == "dpbp" ? "cpu" : "auto";
}

}  // namespace sb
