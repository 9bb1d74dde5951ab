#pragma once
// What `sortboth-bench simulate` and `plan` share: the virtual-cluster options, the
// networks, running one configuration over the frames of an orbit, and result files.
#include <CLI/CLI.hpp>

#include <fstream>
#include <string>
#include <vector>

#include "bench/child_runs.hpp"  // median
#include "common/model_arguments.hpp"
#include "sortboth/performance_model.hpp"
#include "sortboth/virtual_cluster.hpp"

namespace sb::bench {

struct VirtualOptions {
  cli::ModelArguments model;
  std::string size = "1280x960";
  std::string network = "2004";
  uint32_t frames = 3;
  std::string schedule = "ilca";
  bool sparse = true;                                            ///< the viewer's defaults: sparse pieces, LZ4 tiles
  std::string displayCompression = "lz4";                        ///< how heads send tiles to the display
  bool balancedStrips = false;                                   ///< VirtualClusterConfig::balanceRows
  uint32_t pieces = pipelinePartitionOptions().subBoxesPerAxis;  ///< DPBP pieces per axis of a group box
  bool costCells = pipelinePartitionOptions().costCells;         ///< PartitionOptions::costCells
  bool renderFeedback = true;                                    ///< VirtualClusterConfig::renderFeedback
  uint32_t warmupFrames = 2;   ///< untimed frames before each timed one (kWarmupStepDegrees apart)
  uint32_t renderRepeats = 2;  ///< fastest of this many renders per node (VirtualClusterConfig::renderRepeats)
  double costK = 0;            ///< DPBP's cost model: triangles + k * pixels (0 = the dissertation's primitive balance)
  std::string json;
  // Custom link values (override the preset where given).
  double intraGbps = 0, intraLatencyUs = -1, interGbps = 0, interLatencyUs = -1;
};

/// Orbit step between the untimed frames that lead up to a timed one.
constexpr float kWarmupStepDegrees = 1.0f;

/// Registers the shared options on a subcommand.
void addVirtualOptions(CLI::App& command, VirtualOptions& o);

/// The networks named by --network (comma list of presets) with the custom overrides.
std::vector<NetworkModel> networks(const VirtualOptions& o);

/// A network with the custom bandwidths (> 0, Gbit/s) and latencies (>= 0, us) applied.
NetworkModel withOverrides(NetworkModel n, double intraGbps, double intraLatencyUs, double interGbps,
                           double interLatencyUs);

/// The scene, the cameras of the orbit and one renderer, set up once per run.
class VirtualBench {
 public:
  explicit VirtualBench(const VirtualOptions& o);
  ~VirtualBench();
  const Scene& scene() const { return scene_; }
  const std::vector<Camera>& cameras() const { return cameras_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  /// The single-node render time of each frame (measured, ms).
  const std::vector<double>& singleNodeMs();
  /// Runs one configuration on every frame (network = the first of networks()).
  std::vector<VirtualFrame> run(PipelineMode mode, const ClusterLayout& layout,
                                const std::vector<float>& capability = {}, uint32_t width = 0, uint32_t height = 0,
                                DataPlacement data = DataPlacement::Replicated);
  Renderer& renderer();

 private:
  const VirtualOptions& options_;
  Scene scene_;
  std::vector<Camera> cameras_;
  uint32_t width_, height_;
  std::vector<double> single_;
  struct Vulkan;
  std::unique_ptr<Vulkan> vulkan_;
};

/// Median over frames of a frame's field.
template <class F>
double medianOf(const std::vector<VirtualFrame>& frames, F field) {
  std::vector<double> v;
  for (const VirtualFrame& f : frames) v.push_back(double(field(f)));
  return median(v);
}

/// Divisors of n, ascending.
std::vector<uint32_t> divisors(uint32_t n);

/// A JSON-lines file that may be absent (empty path).
class JsonLines {
 public:
  explicit JsonLines(const std::string& path);
  void write(const std::string& line);

 private:
  std::ofstream out_;
};

/// Progress on stderr: "\r<what> i/n".
void showProgress(const std::string& what, size_t done, size_t total);

}  // namespace sb::bench
