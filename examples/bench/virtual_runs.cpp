// Shared set-up of the virtual-cluster benchmarks.
#include "bench/virtual_runs.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/arguments.hpp"
#include "common/camera_path.hpp"
#include "sortboth/error.hpp"
#include "sortboth/renderer.hpp"
#include "sortboth/vulkan_device.hpp"

namespace sb::bench {

void addVirtualOptions(CLI::App& c, VirtualOptions& o) {
  cli::addModelOptions(c, o.model);
  c.add_option("--size", o.size, "Frame size WxH")->capture_default_str();
  c.add_option("--network", o.network, "Network preset(s): 2004, modern, or a comma list")->capture_default_str();
  c.add_option("--frames", o.frames, "Frames of the orbit per configuration (medians are reported)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c.add_option("--schedule", o.schedule, "Compositing schedule inside clusters")->capture_default_str();
  c.add_option("--sparse", o.sparse, "Active-pixel encoding of layer pieces inside clusters (on/off)")
      ->capture_default_str();
  c.add_option("--display-compression", o.displayCompression,
               "Tiles to the display: none (raw RGBA8), lz4 or zstd (active-pixel runs compressed, the heads' and "
               "display's CPU time charged)")
      ->capture_default_str();
  c.add_option("--balanced-strips", o.balancedStrips,
               "With --sparse: compositing strips split where the layers' active pixels are equal, not into equal rows "
               "(on/off)")
      ->capture_default_str();
  c.add_option("--pieces", o.pieces, "DPBP: cut each group box into PxP pieces sharing its weight (1 = whole groups)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  c.add_option("--cost-cells", o.costCells,
               "DPBP: weigh groups by their cost cells' boxes instead of pieces of the group box (on/off)")
      ->capture_default_str();
  c.add_option("--cost-k", o.costK, "DPBP cost model k (triangles + k * pixels; see sortboth-bench calibrate)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c.add_option("--render-repeats", o.renderRepeats,
               "Time each node's render this many times, the fastest counts (filters interference)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  c.add_option("--render-feedback", o.renderFeedback,
               "DPBP learns a screen cost map from each frame's measured render times (on/off)")
      ->capture_default_str();
  c.add_option("--warmup-frames", o.warmupFrames,
               "Untimed frames before each timed one, 1 degree of orbit apart and leading up to it (the coherent "
               "history of an interactive session: warm-started DPBP and --render-feedback learn from it)")
      ->capture_default_str()
      ->check(CLI::Range(0, 16));
  c.add_option("--json", o.json, "Write one JSON line per result to FILE");
  c.add_option("--intra-gbps", o.intraGbps, "Custom intra-cluster bandwidth (Gbit/s)");
  c.add_option("--intra-latency-us", o.intraLatencyUs, "Custom intra-cluster latency (us)");
  c.add_option("--inter-gbps", o.interGbps, "Custom bandwidth between clusters and to the display (Gbit/s)");
  c.add_option("--inter-latency-us", o.interLatencyUs, "Custom latency between clusters and to the display (us)");
}

NetworkModel withOverrides(NetworkModel n, double intraGbps, double intraLatencyUs, double interGbps,
                           double interLatencyUs) {
  // A bandwidth > 0 and a latency >= 0 replace the preset's; each one marks the name.
  const auto apply = [&n](LinkModel& link, double gbps, double latencyUs) {
    if (gbps > 0) {
      link.bitsPerSecond = gbps * 1e9;
      n.name += "+custom";
    }
    if (latencyUs >= 0) {
      link.latencyMs = latencyUs * 1e-3;
      n.name += "+custom";
    }
  };
  apply(n.intra, intraGbps, intraLatencyUs);
  apply(n.inter, interGbps, interLatencyUs);
  return n;
}

std::vector<NetworkModel> networks(const VirtualOptions& o) {
  std::vector<NetworkModel> out;
  std::stringstream list(o.network);
  for (std::string name; std::getline(list, name, ',');) {
    out.push_back(
        withOverrides(NetworkModel::preset(name), o.intraGbps, o.intraLatencyUs, o.interGbps, o.interLatencyUs));
  }
  if (out.empty()) throw Error(ErrorCode::InvalidArgument, "--network needs at least one preset");
  return out;
}

struct VirtualBench::Vulkan {
  VulkanDevice device;
  Renderer renderer;
  Vulkan(const Scene& scene) : renderer(device, scene) {}
};

VirtualBench::VirtualBench(const VirtualOptions& o) : options_(o) {
  // One lavapipe thread: every virtual node is timed as one CPU thread (issue 7).
  setenv("LP_NUM_THREADS", "0", 0);
  networks(o);  // bad presets fail before the long load
  const cli::FrameSize size = cli::parseSize(o.size);
  width_ = size.width;
  height_ = size.height;
  scene_ = cli::loadScene(o.model);
  const cli::CameraPath path = cli::CameraPath::parse("orbit");
  for (uint32_t f = 0; f < o.frames; ++f)
    cameras_.push_back(path.at(scene_, f, std::max(o.frames, 8u), float(width_) / float(height_)));
  vulkan_ = std::make_unique<Vulkan>(scene_);
  // Warm-up before anything is timed: pipeline creation and first-touch memory.
  vulkan_->renderer.render(cameras_[0], {.frameWidth = width_, .frameHeight = height_});
  vulkan_->renderer.render(cameras_[0], {.frameWidth = width_,
                                         .frameHeight = height_,
                                         .tile = Rect{0, 0, 1, 1},
                                         .slab = DepthSlab{0.5f, 0.6f}});  // the culled-index path
  std::fprintf(stderr, "simulate: %llu triangles, %zu groups, %ux%u, LP_NUM_THREADS=%s; every time below is MODELLED\n",
               static_cast<unsigned long long>(scene_.triangleCount()), scene_.groups.size(), width_, height_,
               std::getenv("LP_NUM_THREADS"));
}

VirtualBench::~VirtualBench() = default;

Renderer& VirtualBench::renderer() { return vulkan_->renderer; }

const std::vector<double>& VirtualBench::singleNodeMs() {
  if (single_.empty()) {
    VirtualCluster one(vulkan_->renderer, scene_,
                       {.mode = PipelineMode::SortFirst,
                        .layout = ClusterLayout::parse("1x1"),
                        .width = width_,
                        .height = height_,
                        .renderRepeats = options_.renderRepeats});
    for (const Camera& c : cameras_) single_.push_back(one.singleNodeMs(c));
  }
  return single_;
}

std::vector<VirtualFrame> VirtualBench::run(PipelineMode mode, const ClusterLayout& layout,
                                            const std::vector<float>& capability, uint32_t width, uint32_t height,
                                            DataPlacement data) {
  VirtualClusterConfig config{.mode = mode,
                              .layout = layout,
                              .capability = capability,
                              .schedule = options_.schedule,
                              .sparse = options_.sparse,
                              .network = networks(options_)[0],
                              .width = width ? width : width_,
                              .height = height ? height : height_,
                              .partition = pipelinePartitionOptions()};
  config.partition.cost.k = options_.costK;
  config.partition.subBoxesPerAxis = options_.pieces;
  config.partition.costCells = options_.costCells;
  config.renderRepeats = options_.renderRepeats;
  config.renderFeedback = options_.renderFeedback;
  config.balanceRows = options_.balancedStrips;
  config.displayCompression = parseDisplayCompression(options_.displayCompression);
  config.data = data;
  VirtualCluster cluster(vulkan_->renderer, scene_, config);
  std::vector<VirtualFrame> frames;
  const float aspect = float(config.width) / float(config.height);
  const cli::CameraPath path = cli::CameraPath::parse("orbit");
  for (uint32_t f = 0; f < cameras_.size(); ++f) {
    const uint32_t orbitFrames = std::max(options_.frames, 8u);
    const Camera camera = width ? path.at(scene_, f, orbitFrames, aspect) : cameras_[f];
    for (uint32_t w = options_.warmupFrames; w > 0; --w) {
      cluster.renderFrame(path.at(scene_, f, orbitFrames, aspect, -float(w) * kWarmupStepDegrees));
    }
    frames.push_back(cluster.renderFrame(camera));
    frames.back().referenceMs = cluster.singleNodeMs(camera);  // timed next to the frame: this machine drifts
  }
  return frames;
}

std::vector<uint32_t> divisors(uint32_t n) {
  std::vector<uint32_t> d;
  for (uint32_t k = 1; k <= n; ++k)
    if (n % k == 0) d.push_back(k);
  return d;
}

JsonLines::JsonLines(const std::string& path) {
  if (path.empty()) return;
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  out_.open(p);
  if (!out_) throw Error(ErrorCode::Io, "cannot write " + path);
}

void JsonLines::write(const std::string& line) {
  if (out_.is_open()) out_ << line << "\n" << std::flush;
}

void showProgress(const std::string& what, size_t done, size_t total) {
  std::fprintf(stderr, "\r%-60s %zu/%zu   ", what.c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace sb::bench
