#pragma once
// The batch viewer's loop at rank 0: cameras along a path go in, frames come out and are
// written (EXR, atomically, on a writer thread), with --resume, --stats and progress. The
// same loop serves one process and the cluster, at any pipeline depth.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/camera_path.hpp"
#include "sortboth/cluster_renderer.hpp"

namespace sb::cli {

/// Where rank 0's frames come from: submit a camera, collect the oldest frame submitted;
/// up to `depth` frames in flight.
struct FrameSource {
  std::function<void(const Camera&, const FrameRequest&)> submit;
  std::function<ClusterFrame()> collect;
  uint32_t depth = 1;
};

/// What the loop reads of the viewer's options.
struct SequenceOptions {
  std::string size, out, stats;  ///< WxH, the frame pattern with one %d, the --stats file (may be empty)
  uint32_t frames = 0;
  bool resume = false, overlay = false;
};

/// What a run leaves for its summary.
struct RunSummary {
  std::vector<double> frameMs;     ///< each frame's latency: camera given to frame collected
  std::vector<double> intervalMs;  ///< between consecutive collected frames (throughput)
  uint32_t skipped = 0;            ///< --resume: frames already on disk
  FrameStats last;
};

/// Renders the path's frames through source and writes them; returns their timings.
RunSummary renderSequence(const SequenceOptions& o, const CameraPath& path, const Scene& scene,
                          const FrameSource& source);

}  // namespace sb::cli
