// dpbp-gpu: DPBP on Vulkan compute. All regions of one recursion level are processed
// by one dispatch per kernel (setup -> histogram -> scan + cut -> assign). After the
// last level, the leaves' loads are summed and the feedback kernel corrects every split
// ratio for the next pass, so all passes of a frame are recorded into one command buffer
// (one submit per frame unless the passes' archive would pass 1 GiB, then a few; pair
// counts stay on the GPU and drive indirect dispatches).
// Each pass's regions and pairs are copied aside; the host then replays the feedback loop
// of the C++ DPBP over them (which passes it keeps, and the cut search). Both consume the
// same host-projected intervals and use the same integer cut and correction rules, so
// tiles and lists are identical. Coarse units are not refined here (refinement needs the
// scene tree on the GPU).
#include <algorithm>
#include <cstring>
#include <string>

#include "dpbp_assign.comp.spv.h"
#include "dpbp_cut.comp.spv.h"
#include "dpbp_feedback.comp.spv.h"
#include "dpbp_histogram.comp.spv.h"
#include "dpbp_indirect.comp.spv.h"
#include "dpbp_loads.comp.spv.h"
#include "dpbp_setup.comp.spv.h"
#include "partition/bisection.hpp"
#include "partition/dpbp.hpp"
#include "sortboth/error.hpp"
#include "sortboth/vulkan_device.hpp"
#include "vk/command_submission.hpp"
#include "vk/compute_kernel.hpp"
#include "vk/memory.hpp"

namespace sb::detail {
namespace {

// Mirrors shaders/dpbp_interface.glsl.
struct GpuInterval {
  uint32_t x0, x1, y0, y1, weight;
};
struct GpuSlot {
  uint32_t kind, parent, side, child0, child1, leftLeaves, rightLeaves, leftWeight, rightWeight, axis, firstLeaf,
      target, gain;
  int32_t lastSign;
  uint32_t pad[2];
};
struct GpuRegion {
  uint32_t x, y, w, h, alongX, length, minCut, maxCut, proportional, cut, pad[2];
};
struct GpuCounters {
  uint32_t pairCount[16];
  uint32_t failed;
  uint32_t overflow;
};
struct DpbpPush {
  uint32_t level, slotCount, maxSlots, maxLength, capacity, inputIsA, frameWidth, frameHeight, firstPass;
};
constexpr uint32_t kBindings = 10;

// The rate tree laid out level by level: finished leaves are carried down as kind 0.
struct LevelTable {
  std::vector<std::vector<GpuSlot>> levels;
  std::vector<std::vector<uint32_t>> treeNodes;  // rate-tree node of each slot
};

// Slots for the first pass: every node cuts its longer side (axis 0) until the feedback
// kernel fixes the axes that pass took.
LevelTable buildLevels(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios) {
  LevelTable t;
  t.levels.push_back({});
  t.treeNodes.push_back({0});
  while (true) {
    const auto& nodes = t.treeNodes.back();
    bool anySplit = false;
    std::vector<GpuSlot> slots;
    std::vector<uint32_t> next;
    for (uint32_t n : nodes) {
      const RateTreeNode& node = tree[n];
      GpuSlot s{};
      s.firstLeaf = node.firstLeaf;
      if (node.leafCount > 1) {
        anySplit = true;
        s.kind = 1;
        s.child0 = static_cast<uint32_t>(next.size());
        s.child1 = s.child0 + 1;
        s.leftLeaves = tree[static_cast<size_t>(node.children[0])].leafCount;
        s.rightLeaves = tree[static_cast<size_t>(node.children[1])].leafCount;
        s.leftWeight = static_cast<uint32_t>(ratios[n]);
        s.rightWeight = static_cast<uint32_t>(kRatioScale - s.leftWeight);
        s.axis = static_cast<uint32_t>(CutAxis::LongerSide);
        s.target = static_cast<uint32_t>(quantizedLeftWeight(tree, node));
        s.gain = FeedbackState{}.gain;
        s.lastSign = FeedbackState{}.lastSign;
        next.push_back(static_cast<uint32_t>(node.children[0]));
        next.push_back(static_cast<uint32_t>(node.children[1]));
      } else {
        s.kind = 0;
        s.child0 = s.child1 = static_cast<uint32_t>(next.size());
        next.push_back(n);
      }
      slots.push_back(s);
    }
    // Parent links were written when the previous level was laid out; keep them.
    for (size_t i = 0; i < slots.size() && i < t.levels.back().size(); ++i) {
      slots[i].parent = t.levels.back()[i].parent;
      slots[i].side = t.levels.back()[i].side;
    }
    t.levels.back() = slots;
    if (!anySplit) break;
    // Parents of the next level's slots.
    std::vector<GpuSlot> child(next.size());
    for (uint32_t p = 0; p < slots.size(); ++p) {
      child[slots[p].child0].parent = p;
      child[slots[p].child0].side = 0;
      if (slots[p].kind == 1) {
        child[slots[p].child1].parent = p;
        child[slots[p].child1].side = 1;
      }
    }
    t.levels.push_back(child);
    t.treeNodes.push_back(next);
  }
  return t;
}

// The buffers the passes of one submission leave behind, one slice per pass.
struct PassArchive {
  HostBuffer pairs, regions, slots, counters;
};

class DpbpGpuPartitioner final : public ListingPartitioner {
 public:
  DpbpGpuPartitioner(VulkanDevice& device, uint64_t archiveBytes, uint64_t pairCapacity)
      : device_(device.impl()), archiveBytes_(archiveBytes), capacity_(pairCapacity) {
    if (!device_.int64Atomics) {
      throw Error(ErrorCode::Vulkan,
                  "dpbp-gpu needs shaderInt64 and shaderBufferInt64Atomics, which '" + device_.name + "' lacks");
    }
    translateVulkanErrors("creating the DPBP kernels", [&] {
      setup_.emplace(device_, dpbp_setup_comp_spv, kBindings, sizeof(DpbpPush));
      histogram_.emplace(device_, dpbp_histogram_comp_spv, kBindings, sizeof(DpbpPush));
      cut_.emplace(device_, dpbp_cut_comp_spv, kBindings, sizeof(DpbpPush));
      assign_.emplace(device_, dpbp_assign_comp_spv, kBindings, sizeof(DpbpPush));
      indirect_.emplace(device_, dpbp_indirect_comp_spv, kBindings, sizeof(DpbpPush));
      loads_.emplace(device_, dpbp_loads_comp_spv, kBindings, sizeof(DpbpPush));
      feedback_.emplace(device_, dpbp_feedback_comp_spv, kBindings, sizeof(DpbpPush));
      submission_.emplace(device_);
    });
  }

  const char* name() const override { return "dpbp-gpu"; }
  const std::vector<std::vector<uint32_t>>& nodeItems() const override { return items_; }
  const std::vector<ScreenInterval>& workingIntervals() const override { return intervals_; }

 protected:
  std::vector<std::vector<Rect>> regions(const PartitionRequest& request,
                                         const std::vector<ScreenInterval>& intervals) override {
    if (request.options.coarseLevels > 0 && request.options.refineDepth > 0) {
      throw Error(ErrorCode::InvalidArgument,
                  "dpbp-gpu does not refine coarse units: use coarse levels 0 or refine depth 0");
    }
    intervals_ = intervals;
    const std::vector<RateTreeNode> tree = buildPartitionRateTree(request.capability);
    const auto n = static_cast<uint32_t>(request.capability.size());
    items_.assign(n, {});
    capacity_ =
        std::clamp<uint64_t>(intervals.size() * 4, capacity_, UINT32_MAX);  // the first guess; overflow doubles it
    if (n == 1 || intervals.empty()) {
      // Nothing to count on the device: the cuts are the proportional ones (as on the CPU).
      return cpuFallback(request, intervals);
    }
    // The passes run on the GPU in one submission (in chunks only when their archive would
    // pass archiveBytes_), submitted when the C++ DPBP's feedback loop, replayed on the
    // host, first asks for one of them.
    const uint32_t passes = request.options.feedbackPasses + 1;
    const LevelTable table = buildLevels(tree, firstPassRatios(tree, request, warm_));
    while (true) {
      const auto chunk = static_cast<uint32_t>(std::clamp<uint64_t>(archiveBytes_ / (capacity_ * 8), 1, passes));
      uint32_t next = 0, chunkStart = 0, chunkEnd = 0;
      try {
        PassResult best = runFeedbackPasses(
            tree, request,
            [&](const SplitRatios& ratios, const CutAxes& axes) {
              if (next >= chunkEnd) {
                chunkStart = next;
                chunkEnd = std::min(passes, next + chunk);
                const bool fitted = translateVulkanErrors("running dpbp-gpu", [&] {
                  return runPasses(request, table, intervals, chunkStart, chunkEnd - chunkStart, passes, capacity_);
                });
                if (!fitted) throw CapacityExceeded{};
              }
              return archivedPass(request, tree, table, next++ - chunkStart, ratios, axes);
            },
            warm_);
        items_ = std::move(best.items);
        return std::move(best.rects);
      } catch (const CapacityExceeded&) {
        // A level produced more pairs than fit: the whole frame again with room (the
        // warm start is only updated by a loop that finished).
        if (capacity_ * 2 > UINT32_MAX) {
          throw Error(ErrorCode::InvalidArgument, "dpbp-gpu: the frame needs more than 2^32 unit-tile pairs");
        }
        capacity_ *= 2;
      }
    }
  }

 private:
  // n = 1 or nothing on screen: no counting to do on the device; the C++ DPBP on the same
  // intervals gives the identical answer without projecting the frame again.
  std::vector<std::vector<Rect>> cpuFallback(const PartitionRequest& request,
                                             const std::vector<ScreenInterval>& intervals) {
    IntervalPartition cpu = dpbpOnIntervals(request, intervals, warm_);
    items_ = std::move(cpu.items);
    return std::move(cpu.rects);
  }

  void ensure(HostBuffer& buffer, vk::DeviceSize bytes) {
    if (buffer.size >= bytes) return;
    buffer.buffer = nullptr;
    buffer = createHostBuffer(device_, bytes,
                              vk::BufferUsageFlagBits::eStorageBuffer | vk::BufferUsageFlagBits::eTransferDst |
                                  vk::BufferUsageFlagBits::eTransferSrc | vk::BufferUsageFlagBits::eIndirectBuffer);
  }

  // Thrown from the replay when a pass ran out of pair capacity (rare; the frame restarts).
  struct CapacityExceeded {};
  // Records and submits passes [firstPass, firstPass + count) of totalPasses into archive
  // slices 0..count-1; the slot table carries the feedback from one call to the next.
  // False when some level of a pass that can reach the host ran out of pair capacity.
  bool runPasses(const PartitionRequest& request, const LevelTable& table, const std::vector<ScreenInterval>& intervals,
                 uint32_t firstPass, uint32_t count, uint32_t totalPasses, uint64_t capacity) {
    const PassSizes sizes = passSizes(request, table, intervals, capacity);
    prepareBuffers(sizes, count);
    uploadInputs(sizes, table, intervals, firstPass);
    const vk::raii::CommandBuffer& cmd = submission_->begin();
    for (uint32_t slice = 0; slice < count; ++slice)
      recordPass(cmd, sizes, request, table, firstPass + slice, slice, totalPasses);
    barrier(cmd, Stage::eComputeShader | Stage::eCopy, Access::eShaderWrite | Access::eTransferWrite, Stage::eHost,
            Access::eHostRead);
    submission_->submitAndWait();
    const auto* archived = static_cast<const GpuCounters*>(archive_.counters.mapped);
    for (uint32_t slice = 0; slice < count; ++slice) {
      if (archived[slice].failed) break;  // passes after a failed one never reach the host
      if (archived[slice].overflow) return false;
    }
    return true;
  }

  using Stage = vk::PipelineStageFlagBits2;
  using Access = vk::AccessFlagBits2;

  // What one call's passes need: the tree's levels (the last holds only leaves), the
  // slots per level, the longest frame side, the intervals, and the buffers' sizes.
  struct PassSizes {
    uint32_t levels, maxSlots, maxLength, intervals;
    uint64_t capacity;
    vk::DeviceSize pairBytes, slotBytes, regionBytes, histogramBytes;
  };

  static PassSizes passSizes(const PartitionRequest& request, const LevelTable& table,
                             const std::vector<ScreenInterval>& intervals, uint64_t capacity) {
    const auto levels = static_cast<uint32_t>(table.levels.size());
    if (levels > 16) throw Error(ErrorCode::InvalidArgument, "dpbp-gpu supports up to 2^15 nodes");
    const auto maxSlots = static_cast<uint32_t>(request.capability.size());
    const uint32_t maxLength = std::max(request.frameWidth, request.frameHeight);
    return {levels,
            maxSlots,
            maxLength,
            static_cast<uint32_t>(intervals.size()),
            capacity,
            capacity * 8,
            uint64_t{levels} * maxSlots * sizeof(GpuSlot),
            uint64_t{levels} * maxSlots * sizeof(GpuRegion),
            uint64_t{maxSlots} * maxLength * sizeof(uint64_t)};
  }

  void prepareBuffers(const PassSizes& z, uint32_t count) {
    ensure(buffers_[0], z.intervals * sizeof(GpuInterval));
    ensure(buffers_[1], z.pairBytes);
    ensure(buffers_[2], z.pairBytes);
    ensure(buffers_[3], sizeof(GpuCounters));
    ensure(buffers_[4], z.slotBytes);
    ensure(buffers_[5], z.regionBytes);
    ensure(buffers_[6], z.histogramBytes);
    ensure(buffers_[7], z.histogramBytes);
    ensure(buffers_[8], 16 * 16);
    ensure(buffers_[9], uint64_t{z.maxSlots} * sizeof(uint64_t));
    ensure(firstPairs_, uint64_t{z.intervals} * 8);
    ensure(firstCounters_, sizeof(GpuCounters));
    ensure(archive_.pairs, count * z.pairBytes);
    ensure(archive_.regions, count * z.regionBytes);
    ensure(archive_.slots, count * z.slotBytes);
    ensure(archive_.counters, count * sizeof(GpuCounters));
    std::vector<vk::Buffer> handles;
    for (const HostBuffer& b : buffers_) handles.push_back(*b.buffer);
    for (ComputeKernel* k : {&*setup_, &*histogram_, &*cut_, &*assign_, &*indirect_, &*loads_, &*feedback_})
      k->bindBuffers(handles);
  }

  // The intervals, the first level's pairs and counters; on the first call, the slot table
  // (later calls go on from the ratios the last feedback wrote).
  void uploadInputs(const PassSizes& z, const LevelTable& table, const std::vector<ScreenInterval>& intervals,
                    uint32_t firstPass) {
    auto* gpuIntervals = static_cast<GpuInterval*>(buffers_[0].mapped);
    auto* pairs = static_cast<uint32_t*>(firstPairs_.mapped);
    for (uint32_t i = 0; i < z.intervals; ++i) {
      const ScreenInterval& s = intervals[i];
      gpuIntervals[i] = {s.x0, s.x1, s.y0, s.y1, s.weight};
      pairs[2 * i] = i;
      pairs[2 * i + 1] = 0;
    }
    auto* counters = static_cast<GpuCounters*>(firstCounters_.mapped);
    std::memset(counters, 0, sizeof(GpuCounters));
    counters->pairCount[0] = z.intervals;
    if (firstPass == 0) {
      auto* slots = static_cast<GpuSlot*>(buffers_[4].mapped);
      std::memset(slots, 0, z.slotBytes);
      for (uint32_t l = 0; l < z.levels; ++l)
        for (uint32_t s = 0; s < table.levels[l].size(); ++s) slots[l * z.maxSlots + s] = table.levels[l][s];
    }
  }

  static void barrier(const vk::raii::CommandBuffer& cmd, vk::PipelineStageFlags2 srcStage, vk::AccessFlags2 srcAccess,
                      vk::PipelineStageFlags2 dstStage, vk::AccessFlags2 dstAccess) {
    const vk::MemoryBarrier2 b{
        .srcStageMask = srcStage, .srcAccessMask = srcAccess, .dstStageMask = dstStage, .dstAccessMask = dstAccess};
    cmd.pipelineBarrier2({.memoryBarrierCount = 1, .pMemoryBarriers = &b});
  }
  // Between any two steps: kernels, fills and copies all read what the previous wrote,
  // and overwrite buffers earlier steps read (pairs and histograms are reused).
  static void step(const vk::raii::CommandBuffer& cmd) {
    barrier(cmd, Stage::eComputeShader | Stage::eClear | Stage::eCopy, Access::eShaderWrite | Access::eTransferWrite,
            Stage::eComputeShader | Stage::eDrawIndirect | Stage::eClear | Stage::eCopy,
            Access::eShaderRead | Access::eShaderWrite | Access::eIndirectCommandRead | Access::eTransferRead |
                Access::eTransferWrite);
  }
  static void copy(const vk::raii::CommandBuffer& cmd, const HostBuffer& from, const HostBuffer& to,
                   vk::DeviceSize bytes, vk::DeviceSize toOffset) {
    cmd.copyBuffer(*from.buffer, *to.buffer, vk::BufferCopy{0, toOffset, bytes});
  }
  static uint32_t workgroups(uint32_t invocations) { return (invocations + 63) / 64; }

  // One pass: every level's setup, histogram, cut and assignment (the leaves' loads at the
  // last), the pass set aside in archive slice `slice`, then the feedback for the next.
  void recordPass(const vk::raii::CommandBuffer& cmd, const PassSizes& z, const PartitionRequest& request,
                  const LevelTable& table, uint32_t pass, uint32_t slice, uint32_t totalPasses) {
    const uint32_t last = z.levels - 1;
    const auto push = [&](uint32_t level, uint32_t slots, uint32_t flip) {
      return DpbpPush{level,
                      slots,
                      z.maxSlots,
                      z.maxLength,
                      static_cast<uint32_t>(z.capacity),
                      flip,
                      request.frameWidth,
                      request.frameHeight,
                      pass == 0 ? 1u : 0u};
    };
    copy(cmd, firstPairs_, buffers_[1], uint64_t{z.intervals} * 8, 0);
    copy(cmd, firstCounters_, buffers_[3], sizeof(GpuCounters), 0);
    step(cmd);
    for (uint32_t level = 0; level < z.levels; ++level) {
      const auto slotCount = static_cast<uint32_t>(table.levels[level].size());
      const DpbpPush levelPush = push(level, slotCount, level % 2 == 0 ? 1u : 0u);
      setup_->record(cmd, &levelPush, workgroups(slotCount));
      step(cmd);
      indirect_->record(cmd, &levelPush, 1);
      step(cmd);
      if (level == last) {  // the leaves: their loads, for the feedback
        cmd.fillBuffer(*buffers_[9].buffer, 0, VK_WHOLE_SIZE, 0);
        step(cmd);
        loads_->recordIndirect(cmd, &levelPush, *buffers_[8].buffer, level * 16);
        break;
      }
      cmd.fillBuffer(*buffers_[6].buffer, 0, z.histogramBytes, 0);
      cmd.fillBuffer(*buffers_[7].buffer, 0, z.histogramBytes, 0);
      step(cmd);
      histogram_->recordIndirect(cmd, &levelPush, *buffers_[8].buffer, level * 16);
      step(cmd);
      cut_->record(cmd, &levelPush, slotCount);
      step(cmd);
      assign_->recordIndirect(cmd, &levelPush, *buffers_[8].buffer, level * 16);
      step(cmd);
    }
    // This pass, set aside before the feedback rewrites the ratios in the slots.
    step(cmd);
    copy(cmd, buffers_[last % 2 == 0 ? 1 : 2], archive_.pairs, z.pairBytes, slice * z.pairBytes);
    copy(cmd, buffers_[5], archive_.regions, z.regionBytes, slice * z.regionBytes);
    copy(cmd, buffers_[4], archive_.slots, z.slotBytes, slice * z.slotBytes);
    copy(cmd, buffers_[3], archive_.counters, sizeof(GpuCounters), slice * sizeof(GpuCounters));
    step(cmd);
    if (pass + 1 < totalPasses) {
      const DpbpPush feedbackPush = push(last, last * z.maxSlots, 0);
      feedback_->record(cmd, &feedbackPush, workgroups(last * z.maxSlots));
      step(cmd);
    }
  }

  // The pass in archive slice `pass`; `ratios` and `axes` are what the host's loop
  // expects it to have run with, a check that both sides' feedback agree.
  PassResult archivedPass(const PartitionRequest& request, const std::vector<RateTreeNode>& tree,
                          const LevelTable& table, uint32_t pass, const SplitRatios& ratios, const CutAxes& axes) {
    const auto levels = static_cast<uint32_t>(table.levels.size());
    const auto maxSlots = static_cast<uint32_t>(request.capability.size());
    const uint32_t last = levels - 1;
    const auto& counters = static_cast<const GpuCounters*>(archive_.counters.mapped)[pass];
    if (counters.failed) {
      throw Error(ErrorCode::InvalidArgument, "a region of the " + std::to_string(request.frameWidth) + "x" +
                                                  std::to_string(request.frameHeight) +
                                                  " frame cannot be split further");
    }
    const auto* regions = static_cast<const GpuRegion*>(archive_.regions.mapped) + uint64_t{pass} * levels * maxSlots;
    const auto* slots = static_cast<const GpuSlot*>(archive_.slots.mapped) + uint64_t{pass} * levels * maxSlots;
    const auto* finalPairs = static_cast<const uint32_t*>(archive_.pairs.mapped) + 2 * uint64_t{pass} * capacity_;
    PassResult result;
    result.intervals = intervals_;
    result.axes.assign(tree.size(), CutAxis::LongerSide);
    for (uint32_t l = 0; l < last; ++l) {
      for (uint32_t s = 0; s < table.levels[l].size(); ++s) {
        if (table.levels[l][s].kind != 1) continue;
        const uint32_t node = table.treeNodes[l][s];
        const GpuSlot& slot = slots[l * maxSlots + s];
        if (slot.leftWeight != ratios[node] || static_cast<CutAxis>(slot.axis) != axes[node]) {
          throw Error(ErrorCode::Vulkan, "dpbp-gpu's feedback kernel disagrees with the C++ reference");
        }
        result.axes[node] = regions[l * maxSlots + s].alongX ? CutAxis::X : CutAxis::Y;
      }
    }
    result.rects.assign(maxSlots, {});
    result.items.assign(maxSlots, {});
    std::vector<uint32_t> leafOfSlot(table.levels[last].size());
    for (uint32_t s = 0; s < table.levels[last].size(); ++s) {
      leafOfSlot[s] = tree[table.treeNodes[last][s]].firstLeaf;
      const GpuRegion& r = regions[last * maxSlots + s];
      result.rects[leafOfSlot[s]].push_back({r.x, r.y, r.w, r.h});
    }
    for (uint32_t i = 0; i < counters.pairCount[last]; ++i)
      result.items[leafOfSlot[finalPairs[2 * i + 1]]].push_back(finalPairs[2 * i]);
    for (auto& list : result.items) std::sort(list.begin(), list.end());  // the CPU keeps input order
    return result;
  }

  VulkanDevice::Impl& device_;
  uint64_t archiveBytes_;  // all passes of a frame in one submission while their pairs fit
  uint64_t capacity_;      // pairs per buffer; at least 4 per interval, grows when a frame needs more
  std::optional<ComputeKernel> setup_, histogram_, cut_, assign_, indirect_, loads_, feedback_;
  std::optional<CommandSubmission> submission_;
  std::array<HostBuffer, kBindings> buffers_;
  HostBuffer firstPairs_, firstCounters_;  // what every pass starts from
  PassArchive archive_;
  std::vector<std::vector<uint32_t>> items_;
  std::vector<ScreenInterval> intervals_;
  std::optional<FeedbackStart> warm_;  // PartitionOptions::warmStart
};

}  // namespace

std::unique_ptr<Partitioner> makeDpbpGpuPartitioner(VulkanDevice& device, uint64_t archiveBytes,
                                                    uint64_t pairCapacity) {
  return std::make_unique<DpbpGpuPartitioner>(device, archiveBytes, pairCapacity);
}

std::unique_ptr<Partitioner> makeDpbpGpuPartitioner(VulkanDevice& device) {
  return makeDpbpGpuPartitioner(device, kDpbpGpuArchiveBytes, uint64_t{1} << 16);
}

}  // namespace sb::detail
