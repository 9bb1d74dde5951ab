#pragma once
// sb::ClusterRenderer: the sort-both frame pipeline as an object a host app drives frame
// by frame. Every rank of a Transport constructs one; rank 0 (client and display) asks
// for frames with any camera and size, the render ranks serve them until rank 0 closes.
// The steps of a frame and the files that do them: docs/architecture.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sortboth/camera.hpp"
#include "sortboth/compute_device.hpp"
#include "sortboth/frame_stats.hpp"
#include "sortboth/image.hpp"
#include "sortboth/pipeline.hpp"
#include "sortboth/scene.hpp"
#include "sortboth/transport.hpp"

namespace sb {

class VulkanDevice;

/// How the render nodes divide the work; the same on every rank.
struct ClusterConfig {
  PipelineMode mode = PipelineMode::SortBoth;
  ClusterLayout layout;           ///< of the world's render nodes (the mode's forMode is applied)
  std::vector<float> capability;  ///< per render node (> 0); empty = all 1
  std::string schedule = "ilca";  ///< compositing schedule inside clusters (scheduleRegistry())
  bool sparse = true;             ///< layer pieces in the active-pixel encoding
  bool balanceRows = false;       ///< strips split by active pixels (needs sparse and a schedule that can)
  /// Balance by measured render times: rank 0 learns a ScreenCostMap for DPBP, the heads
  /// learn SlabShares (docs/partitioning.md). Images do not change.
  bool renderFeedback = true;
  /// With render feedback, also weigh the clusters by their response times (a tile's
  /// arrival at rank 0 after its assignment), so that a cluster behind a slow or late link
  /// gets less of the frame (ResponseShares). Needs pipeline depth 1. Images do not change.
  bool responseFeedback = false;
  /// How heads send finished tiles to rank 0 (the active-pixel runs, compressed; or raw).
  DisplayCompression displayCompression = DisplayCompression::Lz4;
  ComputeDevice dpbpDevice = ComputeDevice::Auto;       ///< where rank 0 runs DPBP
  ComputeDevice compositeDevice = ComputeDevice::Auto;  ///< where the nodes merge layers
  /// Inside a frame, a rank that waits longer than this for a peer gives up with
  /// sb::Error(Transport) naming it (a stopped or stuck rank); 0 = wait forever. Render
  /// ranks waiting between frames for rank 0's next camera wait forever, without spinning.
  double rankTimeoutSeconds = 60;
  /// Frames in flight at once (1 or 2). With 2, rank 0 partitions frame f+1 (from the
  /// feedback of frame f-1) while the nodes still render, composite and send frame f:
  /// more frames per second, each taking about as long (submitFrame / collectFrame).
  uint32_t pipelineDepth = 1;
  /// Where the model lives (docs/data-distribution.md). Distributed: inside each cluster
  /// every group has one owner, which alone holds its triangles; rank 0 and the heads use
  /// the groups' metadata. Needs a depth mode and an opaque scene.
  DataPlacement data = DataPlacement::Replicated;
};

/// What rank 0 asks for.
struct FrameRequest {
  uint32_t width = 1280, height = 960;  ///< at most kMaxFrameSide each
  bool overlay = false;                 ///< also return which cluster (tile) and node (slab) made each pixel
  /// This frame only, instead of ClusterConfig's (a live viewer's toggles); images do not change.
  std::optional<bool> sparse, renderFeedback;
};

/// The groups rank `worldRank` must hold under config, from the scene's metadata: all
/// when replicated; with distributed data none on rank 0, and its own run on a render
/// node (ownedGroupRuns). A loader takes it as ModelOptions::hold. Throws
/// sb::Error(InvalidArgument) for an impossible configuration, as the constructor does.
GroupRange groupsToHold(const Scene& metadata, const ClusterConfig& config, int worldRank, int worldSize);

/// The largest frame side a ClusterRenderer accepts.
inline constexpr uint32_t kMaxFrameSide = 16384;

/// One finished frame at rank 0.
struct ClusterFrame {
  Image image;                   ///< premultiplied RGBA8, alpha 0 where nothing was drawn
  std::optional<Image> overlay;  ///< when asked: each pixel in its node's colour, empty pixels in the cluster's
  FrameStats stats;
};

/// The distributed renderer. Collective: every rank of `world` constructs it with the same
/// scene (or, with distributed data, the same metadata and its groupsToHold share) and
/// config; world size = render nodes + 1. Construction throws
/// sb::Error(InvalidArgument) on an impossible configuration, on every rank alike.
/// A failure inside a frame on any rank reaches every rank as an sb::Error (the failing
/// rank's own, or ErrorCode::Transport naming it); the object cannot render after that.
class ClusterRenderer {
 public:
  /// Render ranks create their own Vulkan device unless `device` is given; rank 0 uses
  /// one only for DPBP on the GPU (created when the config asks and none is given).
  ClusterRenderer(Transport& world, const Scene& scene, ClusterConfig config, VulkanDevice* device = nullptr);
  /// On rank 0 closes the render ranks' serve loops (see close()); never throws.
  ~ClusterRenderer();
  ClusterRenderer(const ClusterRenderer&) = delete;
  ClusterRenderer& operator=(const ClusterRenderer&) = delete;

  /// True on rank 0, which calls renderFrame; the others call serve.
  bool isClient() const;
  /// The layout the mode runs (after ClusterLayout::forMode).
  const ClusterLayout& layout() const;
  /// Rank 0: one frame of this camera at this size (both may change on every call), at
  /// any pipeline depth; no frame may be in flight. Throws sb::Error(InvalidArgument) for an
  /// empty or too large frame, one smaller than the number of tiles, or a non-finite camera,
  /// before any rank starts on it.
  ClusterFrame renderFrame(const Camera& camera, const FrameRequest& request);
  /// Rank 0, pipelined: starts a frame (checked as renderFrame) and returns once the nodes
  /// have their tiles. At most ClusterConfig::pipelineDepth frames may be in flight.
  void submitFrame(const Camera& camera, const FrameRequest& request);
  /// Rank 0: waits for the oldest frame in flight and returns it; its stats' frameMs runs
  /// from its submitFrame (the latency). Throws sb::Error(InvalidArgument) when none is in flight.
  ClusterFrame collectFrame();
  /// Rank 0: frames submitted and not yet collected.
  uint32_t framesInFlight() const;
  /// Render ranks: serves frames until rank 0 closes. Waiting ranks do not spin.
  void serve();
  /// Rank 0: collects (and drops) any frames in flight, then ends the render ranks' serve
  /// loops; later frames throw. Idempotent.
  void close();
  /// Rank 0: where DPBP runs now ("cpu", "gpu", or "auto" while the first frames time both).
  const char* dpbpDevice() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sb
