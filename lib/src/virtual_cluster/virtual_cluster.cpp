// The virtual-cluster executor: one frame of the sort-both pipeline for N virtual nodes,
// run by the same role classes as sb::ClusterRenderer (ClientRole at the client,
// HeadRole at the heads, the node role's render request and compositing job) with the
// same feedback rules; only the network between them is simulated. Timeline
// node 0 is the client and display; virtual node j is timeline node j + 1.
#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <optional>

#include "pipeline/assignments.hpp"
#include "pipeline/client_role.hpp"
#include "pipeline/display_tiles.hpp"
#include "pipeline/head_role.hpp"
#include "pipeline/node_role.hpp"
#include "sortboth/error.hpp"
#include "sortboth/renderer.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "virtual_cluster/timeline.hpp"
#include "virtual_cluster/tracing_transport.hpp"
#include "support/stopwatch.hpp"

namespace sb {
namespace {

using Clock = std::chrono::steady_clock;
using detail::msSince;

constexpr const char* kTileReceived = "tile-received";
constexpr const char* kSubmitted = "submitted";  // the client's end of phase 1: the nodes have their tiles
constexpr uint32_t kPipelinedFrames = 8;         // back-to-back copies replayed for fps and latency

// The steady state of back-to-back copies of one frame: the second half, once the
// pipeline has filled.
VirtualFrame::Pipelined pipelinedTiming(const Timeline& frame, uint32_t depth, const NetworkModel& network,
                                        const ClusterLayout& layout) {
  const Timeline::Result run = frame.pipelined(kPipelinedFrames, depth, kSubmitted).run(network, [&](int a, int b) {
    return linkClassBetween(layout, a, b);
  });
  auto at = [&](const char* what, uint32_t i) { return run.marks[0].at(what + std::to_string(i)); };
  const uint32_t from = kPipelinedFrames / 2, last = kPipelinedFrames - 1, counted = last - from + 1;
  VirtualFrame::Pipelined out{.periodMs = (at("done#", last) - at("done#", from - 1)) / counted};
  for (uint32_t i = from; i <= last; ++i) out.latencyMs += (at("done#", i) - at("submit#", i)) / counted;
  return out;
}

}  // namespace

void VirtualFrame::retime(const NetworkModel& other) {
  if (!timeline) throw Error(ErrorCode::InvalidArgument, "virtual frame: no timeline recorded");
  VirtualFrame& f = *this;
  f.network = other;
  const Timeline::Result result = timeline->run(other, [&](int a, int b) { return linkClassBetween(layout, a, b); });
  f.frameMs = result.endMs();
  f.bytesIntra = result.bytes[0];
  f.bytesInter = result.bytes[1];
  f.serverMs = 0;
  for (uint32_t k = 0; k < layout.clusters(); ++k) {
    const uint32_t first = layout.firstNode(k);
    const double received = result.marks[first + 1].at(kTileReceived);
    double finished = received;
    for (uint32_t j = 0; j < layout.sizes[k]; ++j)
      finished = std::max(finished, result.marks[first + j + 1].at(kStripsFinished));
    f.serverMs = std::max(f.serverMs, finished - received);
  }
  f.nodeCompositeMs.assign(layout.nodes(), 0);
  f.compositeMsMax = 0;
  for (uint32_t j = 0; j < layout.nodes(); ++j) {
    const auto& work = result.computeMs[j + 1];
    if (const auto c = work.find("composite"); c != work.end()) f.nodeCompositeMs[j] = c->second;
    f.compositeMsMax = std::max(f.compositeMsMax, f.nodeCompositeMs[j]);
  }
  f.depth1 = pipelinedTiming(*timeline, 1, other, layout);
  f.depth2 = pipelinedTiming(*timeline, 2, other, layout);
}

LinkClass linkClassBetween(const ClusterLayout& layout, int a, int b) {
  if (a == 0 || b == 0) return LinkClass::BetweenClusters;
  return layout.clusterOf(uint32_t(a - 1)) == layout.clusterOf(uint32_t(b - 1)) ? LinkClass::InsideCluster
                                                                                : LinkClass::BetweenClusters;
}

VirtualFrame VirtualFrame::timedOn(const NetworkModel& other) const {
  VirtualFrame f = *this;
  f.retime(other);
  return f;
}

struct VirtualCluster::Impl {
  VirtualClusterConfig config;
  ClusterLayout layout;  // after forMode
  const Scene& scene;
  std::optional<Renderer> ownRenderer;
  Renderer& renderer;
  std::unique_ptr<CompositingSchedule> schedule;
  std::optional<detail::ClientRole> client;
  std::vector<detail::HeadRole> heads;  // per cluster
  std::vector<uint64_t> nodeMemory;     // MODELLED scene + buffer bytes per node

  Impl(VulkanDevice& device, const Scene& s, VirtualClusterConfig c)
      : config(std::move(c)), scene(s), ownRenderer(std::in_place, device, s), renderer(*ownRenderer) {
    check();
  }
  Impl(Renderer& shared, const Scene& s, VirtualClusterConfig c) : config(std::move(c)), scene(s), renderer(shared) {
    check();
  }

  void check() {
    layout = config.layout.forMode(config.mode);
    const uint32_t n = layout.nodes();
    if (n == 0) throw Error(ErrorCode::InvalidArgument, "virtual cluster: the layout has no nodes");
    if (n > 256) throw Error(ErrorCode::InvalidArgument, "virtual cluster: at most 256 virtual nodes");
    checkScheduleCanRun(config.schedule,
                        {.mode = usesDepthCompositing(config.mode) ? CompositeMode::Depth : CompositeMode::Over,
                         .sparse = config.sparse,
                         .balanceRows = config.balanceRows});
    if (config.capability.empty()) config.capability.assign(n, 1.0f);
    if (config.capability.size() != n) {
      throw Error(ErrorCode::InvalidArgument, "virtual cluster: " + std::to_string(config.capability.size()) +
                                                  " capabilities for " + std::to_string(n) + " nodes");
    }
    for (float w : config.capability)
      if (!(w > 0)) throw Error(ErrorCode::InvalidArgument, "virtual cluster: capabilities must be positive");
    if (config.width == 0 || config.height == 0 || uint64_t{config.width} * config.height < layout.clusters()) {
      throw Error(ErrorCode::InvalidArgument, "virtual cluster: the frame is smaller than the number of tiles");
    }
    if (scene.heldGroups)
      throw Error(ErrorCode::InvalidArgument,
                  "virtual cluster: the scene must hold every group (one process renders all)");
    if (const std::string why = placementRefusal(config.mode, config.data); !why.empty())
      throw Error(ErrorCode::InvalidArgument, "virtual cluster: " + why);
    schedule = makeSchedule(config.schedule);
    client.emplace(scene, layout, config.capability, config.renderFeedback, ComputeDevice::Cpu, nullptr,
                   config.partition);
    const uint64_t whole = heldMemoryBytes(scene, {0, uint32_t(scene.groups.size())});
    for (uint32_t k = 0; k < layout.clusters(); ++k) {
      const auto first = config.capability.begin() + layout.firstNode(k);
      const std::vector<float> capability(first, first + layout.sizes[k]);
      std::vector<GroupRange> owners;
      if (config.data == DataPlacement::Distributed) owners = ownedGroupRuns(scene.groups, capability);
      for (uint32_t j = 0; j < layout.sizes[k]; ++j)
        nodeMemory.push_back(owners.empty() ? whole : heldMemoryBytes(scene, owners[j]));
      heads.emplace_back(capability, config.mode, config.renderFeedback, std::move(owners));
    }
  }

  // The fastest of config.renderRepeats renders (the images are identical).
  double timedRender(const Camera& camera, const RenderRequest& request, Image& image) {
    double fastest = std::numeric_limits<double>::max();
    for (uint32_t r = 0; r < std::max(1u, config.renderRepeats); ++r) {
      image = renderer.render(camera, request);
      fastest = std::min(fastest, renderer.lastStats().totalMs);
    }
    return fastest;
  }

  // Renders the cluster's layers one node at a time and composites them on one thread per
  // node, recording everything on the timeline. Returns the finished tile.
  Image runCluster(uint32_t k, const Camera& camera, const TileAssignment& tile, Timeline& timeline,
                   VirtualFrame& frame) {
    const uint32_t first = layout.firstNode(k), n = layout.sizes[k];
    const int head = int(first) + 1;
    const auto splitStart = Clock::now();
    const std::vector<SlabAssignment> split = heads[k].split(scene, camera, config.width, config.height, tile);
    timeline.compute(head, msSince(splitStart), "split");
    for (uint32_t j = 1; j < n; ++j) {
      const uint64_t bytes = split[j].encode().size();
      timeline.receive(head + int(j), timeline.send(head, head + int(j), bytes));
      frame.bytesHeadsToNodes += bytes;
    }

    std::vector<Image> layers(n);
    for (uint32_t j = 0; j < n; ++j) {
      const RenderRequest request = detail::slabRenderRequest(config.width, config.height, split[j], config.mode);
      const double ms = timedRender(camera, request, layers[j]) / double(config.capability[first + j]);
      timeline.compute(head + int(j), ms, "render");
      frame.nodeRenderMs[first + j] = ms;
      frame.nodeTriangles[first + j] = renderer.lastStats().trianglesDrawn;
    }
    heads[k].learn({frame.nodeRenderMs.begin() + first, frame.nodeRenderMs.begin() + first + n},
                   {frame.nodeTriangles.begin() + first, frame.nodeTriangles.begin() + first + n});
    if (n == 1) {
      timeline.mark(head, kStripsFinished);
      return std::move(layers[0]);
    }

    auto nodeOfRank = std::make_shared<std::vector<int>>(n);
    std::iota(nodeOfRank->begin(), nodeOfRank->end(), head);
    std::vector<int> everyone(n);
    std::iota(everyone.begin(), everyone.end(), 0);
    Image tileImage;
    std::vector<uint64_t> exchange(n), gather(n);
    runInProcess(int(n), [&](Transport& world) {
      detail::TracingTransport traced(world.subgroup(everyone), timeline, nodeOfRank, "composite");
      const CompositeJob job = detail::layerCompositeJob(layers[size_t(world.rank())], config.mode, config.sparse,
                                                         config.balanceRows, nullptr);
      CompositeResult result = schedule->run(traced, job);
      traced.flush();
      exchange[size_t(world.rank())] = traced.exchangeBytes();
      gather[size_t(world.rank())] = traced.gatherBytes();
      if (world.rank() == 0) tileImage = std::move(*result.image);
    });
    frame.bytesInsideClusters += std::accumulate(exchange.begin(), exchange.end(), uint64_t{0});
    frame.bytesGatherToHeads += std::accumulate(gather.begin(), gather.end(), uint64_t{0});
    return tileImage;
  }
};

VirtualCluster::VirtualCluster(VulkanDevice& device, const Scene& scene, VirtualClusterConfig config)
    : impl_(std::make_unique<Impl>(device, scene, std::move(config))) {}
VirtualCluster::VirtualCluster(Renderer& renderer, const Scene& scene, VirtualClusterConfig config)
    : impl_(std::make_unique<Impl>(renderer, scene, std::move(config))) {}
VirtualCluster::~VirtualCluster() = default;
VirtualCluster::VirtualCluster(VirtualCluster&&) noexcept = default;
VirtualCluster& VirtualCluster::operator=(VirtualCluster&&) noexcept = default;

const VirtualClusterConfig& VirtualCluster::config() const { return impl_->config; }

VirtualFrame VirtualCluster::renderFrame(const Camera& camera) {
  Impl& s = *impl_;
  const ClusterLayout& layout = s.layout;
  const uint32_t clusters = layout.clusters(), nodes = layout.nodes();
  VirtualFrame frame;
  frame.nodeRenderMs.assign(nodes, 0);
  frame.nodeTriangles.assign(nodes, 0);
  frame.nodeMemoryBytes = impl_->nodeMemory;
  const auto recorded = std::make_shared<Timeline>(int(nodes) + 1);
  Timeline& timeline = *recorded;

  // Phase 1 at the client: DPBP over the clusters' capacities.
  const auto partitionStart = Clock::now();
  const Partition partition = s.client->partition(camera, s.config.width, s.config.height);
  frame.clientMs = msSince(partitionStart);
  frame.partition = partition.metrics;
  timeline.compute(0, frame.clientMs, "partition");
  std::vector<TileAssignment> tiles;
  for (uint32_t k = 0; k < clusters; ++k) {
    tiles.push_back(detail::ClientRole::assignment(partition, k));
    const int head = int(layout.firstNode(k)) + 1;
    const uint64_t bytes = tiles.back().encode().size();
    timeline.receive(head, timeline.send(0, head, bytes));
    timeline.mark(head, kTileReceived);
    frame.bytesClientToHeads += bytes;
  }
  timeline.mark(0, kSubmitted);

  // Phase 2 in every cluster, then phase 3: tiles to the display.
  frame.image = Image(s.config.width, s.config.height);
  std::vector<uint64_t> toDisplay;
  double pasteMs = 0;
  for (uint32_t k = 0; k < clusters; ++k) {
    Image tile = s.runCluster(k, camera, tiles[k], timeline, frame);
    const int head = int(layout.firstNode(k)) + 1;
    tile.clearDepth();  // the display assembles colour only
    const DisplayCompression codec = s.config.displayCompression;
    uint64_t bytes = tile.bytes().size();
    if (codec != DisplayCompression::None) {  // the same messages as the MPI pipeline, timed where they are made
      const auto encodeStart = Clock::now();
      const std::vector<uint8_t> message = detail::encodeDisplayTile(tile, codec);
      timeline.compute(head, msSince(encodeStart), "tile-encode");
      bytes = message.size();
      const auto decodeStart = Clock::now();
      Image decoded(tile.width(), tile.height());
      detail::decodeDisplayTile(message, codec, decoded);
      pasteMs += msSince(decodeStart);
      tile = std::move(decoded);
    }
    timeline.receive(0, timeline.send(head, 0, bytes));
    frame.bytesToDisplay += bytes;
    const auto pasteStart = Clock::now();
    pasteTile(frame.image, tile, tiles[k].tile.x, tiles[k].tile.y);
    pasteMs += msSince(pasteStart);
  }
  timeline.compute(0, pasteMs, "display");

  s.client->learn(partition, frame.nodeRenderMs);

  double tileArea = 0;
  for (const TileAssignment& t : tiles) tileArea += double(t.tile.width) * t.tile.height;
  frame.tilePixels = tileArea / clusters;
  frame.renderMsMax = *std::max_element(frame.nodeRenderMs.begin(), frame.nodeRenderMs.end());
  frame.imbalanceRenderTime = renderTimeImbalance(frame.nodeRenderMs);
  frame.layout = layout;
  frame.timeline = recorded;
  frame.retime(s.config.network);
  return frame;
}

double VirtualCluster::singleNodeMs(const Camera& camera, Image* image) {
  Impl& s = *impl_;
  Image full;
  const double ms = s.timedRender(camera, {.frameWidth = s.config.width, .frameHeight = s.config.height}, full);
  if (image) *image = std::move(full);
  return ms;
}

}  // namespace sb
