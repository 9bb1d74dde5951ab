// The JSON form of frame stats: one set of field names for the viewer, the benches and
// the tests.
#include "sortboth/frame_stats.hpp"
#include "support/statistics.hpp"

#include <numeric>
#include <algorithm>
#include <nlohmann/json.hpp>

namespace sb {
namespace {

nlohmann::json metricsObject(const PartitionMetrics& m) {
  return {{"partition_ms", m.partitionMs},
          {"overlap", m.overlapMeasured},
          {"overlap_predicted", m.overlapPredicted},
          {"imbalance", m.imbalanceTriangles},
          {"imbalance_cost", m.imbalanceCost},
          {"triangles_in_frame", m.trianglesInFrame},
          {"list_bytes", m.listBytes}};
}

}  // namespace

double renderTimeImbalance(std::span<const double> nodeRenderMs) { return detail::loadImbalance(nodeRenderMs); }

std::string partitionMetricsJson(const PartitionMetrics& metrics) { return metricsObject(metrics).dump(); }

std::string frameStatsJson(const FrameStats& s) {
  nlohmann::json line{{"frame", s.frame}, {"width", s.width}, {"height", s.height}, {"frame_ms", s.frameMs}};
  line.update(metricsObject(s.partition));
  line["partitioner"] = s.partitioner;
  nlohmann::json render = nlohmann::json::array(), composite = nlohmann::json::array(),
                 triangles = nlohmann::json::array(), devices = nlohmann::json::array(),
                 encode = nlohmann::json::array(), scene = nlohmann::json::array(), buffers = nlohmann::json::array(),
                 rss = nlohmann::json::array();
  for (const NodeFrameStats& n : s.nodes) {
    render.push_back(n.renderMs);
    composite.push_back(n.compositeMs);
    triangles.push_back(n.trianglesDrawn);
    devices.push_back(computeDeviceName(n.compositeDevice));
    encode.push_back(n.tileEncodeMs);
    scene.push_back(n.sceneBytes);
    buffers.push_back(n.sceneBufferBytes);
    rss.push_back(n.peakRssBytes);
  }
  line.update({{"node_render_ms", render},
               {"node_composite_ms", composite},
               {"node_triangles", triangles},
               {"node_composite_device", devices},
               {"node_tile_encode_ms", encode},
               {"bytes_client_to_heads", s.bytesClientToHeads},
               {"bytes_heads_to_nodes", s.bytesHeadsToNodes},
               {"bytes_inside_clusters", s.bytesInsideClusters},
               {"bytes_to_display", s.bytesToDisplay},
               {"display_decode_ms", s.displayDecodeMs},
               {"cluster_response_ms", s.clusterResponseMs},
               {"node_scene_bytes", scene},
               {"node_scene_buffer_bytes", buffers},
               {"node_peak_rss_bytes", rss},
               {"client_scene_bytes", s.clientSceneBytes},
               {"client_peak_rss_bytes", s.clientPeakRssBytes}});
  return line.dump();
}

}  // namespace sb
