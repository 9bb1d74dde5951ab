#pragma once
// The virtual cluster: N virtual nodes in K clusters inside one process. Partitioning,
// rendering and compositing run for real (renders one node at a time, each timed;
// compositing on one thread per node, each timed in thread CPU time); only the network
// is simulated. Every transfer is charged to a link-class model and every step is placed
// on a virtual timeline, whose critical path is the frame time. Every number it
// produces is MODELLED, not measured on a cluster.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/composite.hpp"
#include "sortboth/image.hpp"
#include "sortboth/partition.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/scene.hpp"

namespace sb {

class VulkanDevice;
class Renderer;

/// One class of link: time(bytes) = latency + bytes / bandwidth.
struct LinkModel {
  double bitsPerSecond = 1e9;
  double latencyMs = 0.05;
  /// Messages larger than this go by a rendezvous, as MPI's large messages do: a request
  /// and a clear-to-send cross the link before the data, two more latencies. 0: off (the
  /// presets; OpenMPI's TCP transport switches at 65,536 bytes; docs/netlab.md).
  uint64_t rendezvousBytes = 0;
  /// The latency one message of this size pays.
  double latencyOf(uint64_t bytes) const {
    return rendezvousBytes != 0 && bytes > rendezvousBytes ? 3 * latencyMs : latencyMs;
  }
  double transferMs(uint64_t bytes) const { return latencyOf(bytes) + serialMs(bytes); }
  /// The part of a transfer that occupies the sender's and receiver's links.
  double serialMs(uint64_t bytes) const { return double(bytes) * 8.0 / bitsPerSecond * 1e3; }
};

enum class LinkClass { InsideCluster, BetweenClusters };

/// The link between world ranks a and b: inside a cluster when both are nodes of one
/// cluster of layout (node j is rank j + 1), else between clusters (rank 0 included).
LinkClass linkClassBetween(const ClusterLayout& layout, int a, int b);

/// The network of a virtual cluster. Inside a cluster: `intra`; between clusters and
/// between the client/display and any node: `inter`.
struct NetworkModel {
  std::string name = "custom";
  LinkModel intra;
  LinkModel inter;
  /// "2004" (1 Gbit/s, 50 us inside; 100 Mbit/s, 1 ms between) or "modern" (25 Gbit/s,
  /// 5 us; 1 Gbit/s, 0.5 ms); throws sb::Error(InvalidArgument) on other names.
  static NetworkModel preset(const std::string& name);
  const LinkModel& link(LinkClass c) const { return c == LinkClass::InsideCluster ? intra : inter; }
};

class Timeline;  // the recorded work and messages of a frame (lib/src/virtual_cluster/timeline.hpp)

/// How a virtual cluster is set up.
struct VirtualClusterConfig {
  PipelineMode mode = PipelineMode::SortBoth;
  ClusterLayout layout;           ///< of the N nodes (forMode applied by the executor)
  std::vector<float> capability;  ///< per node (> 0, empty = all 1): its relative speed, which
                                  ///< the partitions follow; a node of capability c renders in measured / c ms
  std::string schedule = "ilca";
  bool sparse = true;        ///< active-pixel pieces inside clusters (as ClusterConfig)
  bool balanceRows = false;  ///< CompositeJob::balanceRows: strips split by active pixels
  NetworkModel network = NetworkModel::preset("2004");
  uint32_t width = 1280, height = 960;
  PartitionOptions partition = pipelinePartitionOptions();  ///< DPBP tunables (cost model k, pieces, feedback passes)
  /// Each node's render (and the single-node reference) is timed this many times and the
  /// fastest counts: the frame waits for its slowest node, so one render slowed by another
  /// process on a shared machine would otherwise set the whole frame's time.
  uint32_t renderRepeats = 1;
  /// Learn from each frame's measured render times (what a real client and cluster heads
  /// learn from the times their nodes report): a ScreenCostMap for the next frame's DPBP
  /// and, per cluster, SlabShares for the next split of its tile.
  bool renderFeedback = true;
  /// How heads send tiles to the display; the heads' encoding and the display's decoding
  /// are charged as measured CPU time (the viewer's default, Lz4).
  DisplayCompression displayCompression = DisplayCompression::Lz4;
  /// Where the model lives (as ClusterConfig::data): distributed splits each tile by the
  /// groups' owners, and the nodes' modelled memory is their share.
  DataPlacement data = DataPlacement::Replicated;
};

/// One modelled frame. Times are on the virtual timeline, in ms from the frame's start.
struct VirtualFrame {
  Image image;                       ///< the assembled frame (real pixels)
  double clientMs = 0;               ///< phase 1: projection and DPBP at the client
  double serverMs = 0;               ///< phase 2: from the first head getting its tile to the last strip finished
  double frameMs = 0;                ///< end to end, display assembly included
  double renderMsMax = 0;            ///< slowest node's (capability-scaled) render
  double compositeMsMax = 0;         ///< slowest node's compositing work (CPU time, no waiting)
  std::vector<double> nodeRenderMs;  ///< capability-scaled
  std::vector<uint64_t> nodeTriangles;
  uint64_t bytesClientToHeads = 0, bytesHeadsToNodes = 0;
  uint64_t bytesInsideClusters = 0;  ///< layer pieces exchanged among a cluster's nodes
  uint64_t bytesGatherToHeads = 0;   ///< finished strips sent to the head (which forwards the tile)
  uint64_t bytesToDisplay = 0;
  uint64_t bytesIntra = 0, bytesInter = 0;  ///< by link class
  /// The dissertation's accounting (Fig. 6.10): every layer leaves its node once, to peers
  /// and (finished) towards the display; our extra hop through the head is not counted.
  uint64_t pixelBytes() const { return bytesInsideClusters + bytesToDisplay; }
  PartitionMetrics partition;           ///< of the tiles
  double imbalanceRenderTime = 0;       ///< (max - min) * N / sum of node render times
  double tilePixels = 0;                ///< mean tile area (pixels)
  std::vector<double> nodeCompositeMs;  ///< compositing work per node (CPU time)
  /// MODELLED per node: the scene it would hold plus its device buffers (the whole model,
  /// or with distributed data its owned share and the metadata).
  std::vector<uint64_t> nodeMemoryBytes;
  NetworkModel network;  ///< what the times above were modelled with
  /// Back-to-back frames of this camera, replayed from this frame's timeline (the steady
  /// state of 8 frames) at ClusterConfig::pipelineDepth 1 and 2: the interval between
  /// finished frames, and a frame's latency from camera given to frame complete.
  struct Pipelined {
    double periodMs = 0, latencyMs = 0;
    double fps() const { return periodMs > 0 ? 1000.0 / periodMs : 0; }
  };
  Pipelined depth1, depth2;
  /// The single-node render of the same camera, measured next to this frame by whoever
  /// asked (0 = not measured): speedups from it are immune to the machine's drift.
  double referenceMs = 0;

  /// The recorded work and messages; timedOn() replays them on another network.
  std::shared_ptr<const Timeline> timeline;
  ClusterLayout layout;
  /// This frame with every modelled time and byte count recomputed for network.
  VirtualFrame timedOn(const NetworkModel& other) const;
  /// The same in place (no copy of the image).
  void retime(const NetworkModel& other);
};

/// The executor. Owns one renderer for the scene; virtual nodes take turns on it.
class VirtualCluster {
 public:
  /// Throws sb::Error(InvalidArgument) for an impossible configuration.
  VirtualCluster(VulkanDevice& device, const Scene& scene, VirtualClusterConfig config);
  /// Shares a renderer of scene (many configurations over one upload).
  VirtualCluster(Renderer& renderer, const Scene& scene, VirtualClusterConfig config);
  ~VirtualCluster();
  VirtualCluster(VirtualCluster&&) noexcept;
  VirtualCluster& operator=(VirtualCluster&&) noexcept;

  const VirtualClusterConfig& config() const;
  /// Runs one frame of the pipeline.
  VirtualFrame renderFrame(const Camera& camera);
  /// The single-node reference: the whole frame rendered by one node (ms, measured).
  double singleNodeMs(const Camera& camera, Image* image = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
