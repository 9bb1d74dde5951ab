#pragma once
// Sort-last compositing over a Transport: every rank holds one layer of the same tile;
// a schedule (one file each in lib/src/composite/, chosen by name) combines them so that
// each rank ends with a finished strip of rows, and a gather assembles the image at one
// rank. Over mode (ILCA, premultiplied, back to front) only ever combines contiguous
// runs of layers in depth order; depth mode keeps the nearest fragment.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sortboth/image.hpp"
#include "sortboth/transport.hpp"

namespace sb {

/// How layers combine.
enum class CompositeMode {
  Over,   ///< premultiplied over, back to front (4 or 8 bytes per pixel)
  Depth,  ///< nearest depth wins, ties to the nearer position (colour + 32-bit depth)
};

/// Merges whole layers of one size in depth order: what a schedule calls to combine the
/// pieces it holds when the job names one (CompositeJob::merger).
class LayerMerger {
 public:
  virtual ~LayerMerger() = default;
  /// Layers front first; over back to front, or nearest depth (ties keep the front).
  virtual Image merge(const std::vector<Image>& frontToBack, CompositeMode mode) = 0;
};

/// One rank's part of a composite.
struct CompositeJob {
  const Image* layer = nullptr;     ///< this rank's layer; all ranks the same size and format
  std::vector<int> rankAtPosition;  ///< depth order: rankAtPosition[0] is the nearest layer; empty = rank order
  CompositeMode mode = CompositeMode::Over;
  int gatherRank = 0;   ///< where the full image is assembled; -1 = no gather
  bool sparse = false;  ///< active-pixel encoding of pieces: runs of empty pixels are not sent
  /// Split the strips where the ranks' summed active pixels are equal instead of into
  /// equal rows, so no rank receives most of the geometry's pixels. Needs sparse pieces
  /// (dense pieces cost their rows) and a schedule that can (ScheduleCapabilities); it
  /// costs one exchange of per-band counts first, which waits for every rank's layer
  /// (docs/compositing.md).
  bool balanceRows = false;
  /// Where this rank merges layers: null = the C++ kernels (with a sparse fast path), else
  /// this merger, e.g. a GpuLayerCompositor (identical results for RGBA8; docs/exactness.md).
  LayerMerger* merger = nullptr;
};

/// What a rank ends with.
struct CompositeResult {
  uint32_t firstRow = 0;       ///< the rows this rank owns: [firstRow, firstRow + strip.height())
  std::optional<Image> strip;  ///< finished rows (empty when the rank owns none)
  std::optional<Image> image;  ///< the whole tile, at the gather rank
  double compositeMs = 0;      ///< the schedule itself
  double gatherMs = 0;
};

/// What CompositingSchedule::run notes on the transport when this rank's strip is finished.
inline constexpr const char* kStripsFinished = "strips-finished";

/// What a compositing schedule can do; a job asking for anything else is refused.
struct ScheduleCapabilities {
  bool sparsePieces = true;   ///< CompositeJob::sparse
  bool balancedRows = false;  ///< CompositeJob::balanceRows
  bool depthMode = true;      ///< CompositeMode::Depth
};

/// One row of the schedule registry.
struct ScheduleInfo {
  std::string name;
  ScheduleCapabilities capabilities;
};

/// A compositing schedule.
class CompositingSchedule {
 public:
  virtual ~CompositingSchedule() = default;
  virtual const char* name() const = 0;
  /// What it can do (from the registry).
  ScheduleCapabilities capabilities() const;
  /// Runs on every rank of transport with its job; throws sb::Error(InvalidArgument) on bad
  /// input or a job the schedule cannot do.
  CompositeResult run(Transport& transport, const CompositeJob& job);

 protected:
  /// The schedule: finished rows of this rank (position numbering is in `order`).
  virtual CompositeResult compose(Transport& transport, const CompositeJob& job,
                                  const std::vector<int>& rankAtPosition) = 0;
};

/// "serial", "direct-send", "ilca", "binary-swap", "ring", "radix-k" (default k-vector).
std::unique_ptr<CompositingSchedule> makeSchedule(const std::string& name);
/// radix-k with an explicit k-vector (its product must equal the rank count).
std::unique_ptr<CompositingSchedule> makeRadixKSchedule(const std::vector<uint32_t>& k);
std::vector<std::string> scheduleNames();
/// The registry: every schedule with its capabilities, in the order of scheduleNames().
const std::vector<ScheduleInfo>& scheduleRegistry();
/// Throws sb::Error(InvalidArgument) naming the schedule when it cannot do what the job
/// asks (run() calls it; callers may check a configuration before any frame).
void checkScheduleCanRun(const std::string& schedule, const CompositeJob& job);

/// Rows [first, end) of strip s of n over `height` rows (strips differ by at most one row).
std::pair<uint32_t, uint32_t> stripRows(uint32_t height, uint32_t strips, uint32_t s);

class VulkanDevice;

/// The compositing kernels on Vulkan compute: n layers (front first) in one dispatch,
/// over (RGBA8 exact to the C++ reference, RGBA16F within 1 ulp of half) or depth.
class GpuLayerCompositor final : public LayerMerger {
 public:
  explicit GpuLayerCompositor(VulkanDevice& device);
  ~GpuLayerCompositor() override;
  GpuLayerCompositor(GpuLayerCompositor&&) noexcept;
  GpuLayerCompositor& operator=(GpuLayerCompositor&&) noexcept;

  /// Composites equally sized layers; throws sb::Error(InvalidArgument) on mismatches.
  Image composite(const std::vector<Image>& layersFrontToBack, CompositeMode mode);
  Image merge(const std::vector<Image>& frontToBack, CompositeMode mode) override {
    return composite(frontToBack, mode);
  }
  /// Device time of the last dispatch (timestamps), upload and readback excluded.
  double lastKernelMs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The C++ reference every schedule is tested against: all layers in depth order
/// (front first) composited sequentially back to front, or by depth.
Image compositeReference(const std::vector<Image>& layersFrontToBack, CompositeMode mode);

}  // namespace sb
