#pragma once
// What one distributed frame cost: the per-stage times and byte counters that the viewer,
// the benches and the tests all read, and the one JSON form they all write
// (field names in docs/architecture.md, "Frame stats").
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sortboth/compute_device.hpp"
#include "sortboth/partition.hpp"

namespace sb {

/// One render node's part of a frame, as it reports it to rank 0.
struct NodeFrameStats {
  double renderMs = 0;     ///< its render, measured on the node
  double compositeMs = 0;  ///< its schedule plus the gather
  uint64_t trianglesDrawn = 0;
  uint64_t bytesInCluster = 0;                         ///< sent to cluster peers while compositing
  uint64_t bytesHeadToNodes = 0;                       ///< slab assignments sent (heads only)
  double tileEncodeMs = 0;                             ///< its finished tile made a display message (heads only)
  ComputeDevice compositeDevice = ComputeDevice::Cpu;  ///< where it merged (Auto: still timing both)
  uint64_t sceneBytes = 0;                             ///< the scene it holds in memory (Scene::memoryBytes)
  uint64_t sceneBufferBytes = 0;                       ///< its renderer's device buffers of the scene
  uint64_t peakRssBytes = 0;                           ///< its process's peak resident memory so far (0: unknown)
};

/// One frame at rank 0.
struct FrameStats {
  uint32_t frame = 0;  ///< 1 for the first frame of a ClusterRenderer
  uint32_t width = 0, height = 0;
  double frameMs =
      0;  ///< end to end (submitFrame to collectFrame when pipelined): partition, render, composite, display
  PartitionMetrics partition;  ///< of the clusters' tiles
  std::string partitioner;     ///< the DPBP that ran ("dpbp", "dpbp-gpu"; "dpbp-auto" while timing both)
  std::vector<NodeFrameStats> nodes;
  uint64_t bytesClientToHeads = 0, bytesHeadsToNodes = 0, bytesInsideClusters = 0, bytesToDisplay = 0;
  double displayDecodeMs = 0;  ///< rank 0 unpacking the tiles' display messages
  /// Per cluster: its tile assignment sent to its tile received at rank 0 (pipelined, a
  /// frame's tiles may wait for collectFrame, and that is counted too).
  std::vector<double> clusterResponseMs;
  uint64_t clientSceneBytes = 0;    ///< the scene rank 0 holds (metadata only with distributed data)
  uint64_t clientPeakRssBytes = 0;  ///< rank 0's peak resident memory so far
};

/// Measured render imbalance of one frame: (slowest - fastest) * n / sum of the nodes'
/// render times (0 for fewer than two nodes or no time).
double renderTimeImbalance(std::span<const double> nodeRenderMs);

/// The partition's metrics under the names every tool writes: partition_ms, overlap,
/// overlap_predicted, imbalance, imbalance_cost, triangles_in_frame, list_bytes (a JSON object).
std::string partitionMetricsJson(const PartitionMetrics& metrics);
/// One frame as one line of JSON (no newline): frame, width, height, frame_ms, the
/// partition's fields, partitioner, node_render_ms, node_composite_ms, node_triangles,
/// node_composite_device, node_tile_encode_ms, bytes_client_to_heads, bytes_heads_to_nodes,
/// bytes_inside_clusters, bytes_to_display, display_decode_ms, cluster_response_ms, node_scene_bytes,
/// node_scene_buffer_bytes, node_peak_rss_bytes, client_scene_bytes, client_peak_rss_bytes.
std::string frameStatsJson(const FrameStats& stats);

}  // namespace sb
