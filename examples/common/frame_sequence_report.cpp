#include "common/frame_sequence_report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sortboth/error.hpp"

namespace sb::cli {

void printProgress(uint32_t done, uint32_t total, std::chrono::steady_clock::time_point start) {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double fps = done / std::max(seconds, 1e-9);
  std::fprintf(stderr, "\rframe %u/%u  %.2f fps  ETA %.0f s   ", done, total, fps,
               (total - done) / std::max(fps, 1e-9));
  if (done == total) std::fprintf(stderr, "\n");
}

void printFrameSummary(const std::vector<double>& frameMs, const std::vector<double>& intervalMs) {
  if (frameMs.empty()) return;
  const auto medianAfterFirst = [](const std::vector<double>& ms) {
    std::vector<double> rest(ms.begin() + 1, ms.end());
    std::sort(rest.begin(), rest.end());
    return rest.empty() ? ms[0] : rest[rest.size() / 2];
  };
  const double median = medianAfterFirst(frameMs);
  const double maxMs = frameMs.size() > 1 ? *std::max_element(frameMs.begin() + 1, frameMs.end()) : frameMs[0];
  // Throughput from the intervals between finished frames when frames overlap (pipelined).
  const double interval = intervalMs.size() > 1 ? medianAfterFirst(intervalMs) : median;
  fmt::print("{:<8} {:>14} {:>16} {:>14} {:>8}\n", "frames", "first frame ms", "median frame ms", "max frame ms",
             "fps");
  fmt::print("{:<8} {:>14.1f} {:>16.1f} {:>14.1f} {:>8.2f}\n", frameMs.size(), frameMs[0], median, maxMs,
             1000.0 / interval);
}

void printMemorySummary(const FrameStats& stats) {
  if (stats.nodes.empty()) return;
  uint64_t scene = 0, buffers = 0, rss = 0;
  for (const NodeFrameStats& n : stats.nodes) {
    scene = std::max(scene, n.sceneBytes);
    buffers = std::max(buffers, n.sceneBufferBytes);
    rss = std::max(rss, n.peakRssBytes);
  }
  const auto mb = [](uint64_t bytes) { return double(bytes) / 1e6; };
  fmt::print(
      "memory: rank 0 scene {:.1f} MB, peak RSS {:.1f} MB; largest render rank: scene {:.1f} MB + buffers {:.1f} MB, "
      "peak RSS {:.1f} MB\n",
      mb(stats.clientSceneBytes), mb(stats.clientPeakRssBytes), mb(scene), mb(buffers), mb(rss));
}

std::ofstream openStatsFile(const std::string& path, bool append) {
  std::ofstream stats;
  if (path.empty()) return stats;
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  stats.open(p, append ? std::ios::app : std::ios::trunc);
  if (!stats) throw Error(ErrorCode::Io, "cannot write the stats file " + path);
  return stats;
}

std::string compositeDevices(const FrameStats& stats) {
  std::string all;
  for (const NodeFrameStats& n : stats.nodes) {
    const std::string d = computeDeviceName(n.compositeDevice);
    if (all.find(d) == std::string::npos) all += (all.empty() ? "" : "+") + d;
  }
  return all.empty() ? "none" : all;
}

}  // namespace sb::cli
