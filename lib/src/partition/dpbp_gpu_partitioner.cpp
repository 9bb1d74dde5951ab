// dpbp-gpu: DPBP on Vulkan compute. All regions of one recursion level are processed
// by one dispatch per kernel (setup -> histogram -> scan + cut -> assign), every level
// recorded into a single command buffer (one submit per frame; pair counts stay on the
// GPU and drive indirect dispatches). It consumes the same host-projected intervals as
// the C++ reference and uses the same integer cut rule, so tiles and lists are identical.
// Coarse units are not refined here (refinement needs the scene tree on the GPU).
#include <algorithm>
#include <cstring>
#include <string>

#include "dpbp_assign.comp.spv.h"
#include "dpbp_cut.comp.spv.h"
#include "dpbp_histogram.comp.spv.h"
#include "dpbp_indirect.comp.spv.h"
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
  uint32_t kind, parent, side, child0, child1, leftLeaves, rightLeaves, leftWeight, rightWeight, axis, pad[2];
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
  uint32_t level, slotCount, maxSlots, maxLength, capacity, inputIsA, frameWidth, frameHeight;
};
constexpr uint32_t kBindings = 9;

// The rate tree laid out level by level: finished leaves are carried down as kind 0.
struct LevelTable {
  std::vector<std::vector<GpuSlot>> levels;
  std::vector<std::vector<uint32_t>> treeNodes;  // rate-tree node of each slot
};

LevelTable buildLevels(const std::vector<RateTreeNode>& tree, const SplitRatios& ratios, const CutAxes& axes) {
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
      if (node.leafCount > 1) {
        anySplit = true;
        s.kind = 1;
        s.child0 = static_cast<uint32_t>(next.size());
        s.child1 = s.child0 + 1;
        s.leftLeaves = tree[static_cast<size_t>(node.children[0])].leafCount;
        s.rightLeaves = tree[static_cast<size_t>(node.children[1])].leafCount;
        s.leftWeight = static_cast<uint32_t>(ratios[n]);
        s.rightWeight = static_cast<uint32_t>(kRatioScale - s.leftWeight);
        s.axis = static_cast<uint32_t>(axes[n]);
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
      child[slots[p].child0].parent = p, child[slots[p].child0].side = 0;
      if (slots[p].kind == 1) child[slots[p].child1].parent = p, child[slots[p].child1].side = 1;
    }
    t.levels.push_back(child);
    t.treeNodes.push_back(next);
  }
  return t;
}

class DpbpGpuPartitioner final : public ListingPartitioner {
 public:
  explicit DpbpGpuPartitioner(VulkanDevice& device) : device_(device.impl()) {
    if (!device_.int64Atomics) {
      throw Error(ErrorCode::Vulkan, "dpbp-gpu needs shaderInt64 and shaderBufferInt64Atomics, which '" + device_.name + "' lacks");
    }
    translateVulkanErrors("creating the DPBP kernels", [&] {
      setup_.emplace(device_, setup(), kBindings, sizeof(DpbpPush));
      histogram_.emplace(device_, histogram(), kBindings, sizeof(DpbpPush));
      cut_.emplace(device_, cut(), kBindings, sizeof(DpbpPush));
      assign_.emplace(device_, assign(), kBindings, sizeof(DpbpPush));
      indirect_.emplace(device_, indirect(), kBindings, sizeof(DpbpPush));
      submission_.emplace(device_);
    });
  }

  const char* name() const override { return "dpbp-gpu"; }
  const std::vector<std::vector<uint32_t>>& nodeItems() const override { return items_; }
  const std::vector<ScreenInterval>& workingIntervals() const override { return intervals_; }

 protected:
  std::vector<std::vector<Rect>> regions(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals) override {
    if (request.options.coarseLevels > 0 && request.options.refineDepth > 0) {
      throw Error(ErrorCode::InvalidArgument, "dpbp-gpu does not refine coarse units: use coarse levels 0 or refine depth 0");
    }
    intervals_ = intervals;
    const std::vector<RateTreeNode> tree = buildPartitionRateTree(request.weights);
    const auto n = static_cast<uint32_t>(request.weights.size());
    items_.assign(n, {});
    capacity_ = std::max<uint64_t>(capacity_, intervals.size() * 4);
    if (n == 1 || intervals.empty()) {
      // Nothing to count on the device: the cuts are the proportional ones (as on the CPU).
      return cpuFallback(request, intervals);
    }
    // The same feedback passes as the C++ DPBP, with the same host-side corrections.
    PassResult best = runFeedbackPasses(tree, request, [&](const SplitRatios& ratios, const CutAxes& axes) {
      std::vector<std::vector<Rect>> rects = pass(request, tree, ratios, axes, intervals);
      return PassResult{std::move(rects), items_, intervals, axesUsed_};
    });
    items_ = std::move(best.items);
    return std::move(best.rects);
  }

  std::vector<std::vector<Rect>> pass(const PartitionRequest& request, const std::vector<RateTreeNode>& tree,
                                      const SplitRatios& ratios, const CutAxes& axes, const std::vector<ScreenInterval>& intervals) {
    const LevelTable table = buildLevels(tree, ratios, axes);
    while (true) {
      items_.assign(request.weights.size(), {});
      const auto result = translateVulkanErrors("running dpbp-gpu", [&] { return run(request, table, tree, intervals, capacity_); });
      if (result) return *result;
      capacity_ *= 2;  // a level produced more pairs than fit: run again with room
    }
  }

 private:
  static std::span<const uint32_t> setup() { return dpbp_setup_comp_spv; }
  static std::span<const uint32_t> histogram() { return dpbp_histogram_comp_spv; }
  static std::span<const uint32_t> cut() { return dpbp_cut_comp_spv; }
  static std::span<const uint32_t> assign() { return dpbp_assign_comp_spv; }
  static std::span<const uint32_t> indirect() { return dpbp_indirect_comp_spv; }

  // n = 1 or nothing on screen: no counting to do on the device; the C++ DPBP on the same
  // intervals gives the identical answer without projecting the frame again.
  std::vector<std::vector<Rect>> cpuFallback(const PartitionRequest& request, const std::vector<ScreenInterval>& intervals) {
    IntervalPartition cpu = dpbpOnIntervals(request, intervals);
    items_ = std::move(cpu.items);
    intervals_ = intervals;
    return std::move(cpu.rects);
  }

  void ensure(HostBuffer& buffer, vk::DeviceSize bytes) {
    if (buffer.size >= bytes) return;
    buffer.buffer = nullptr;
    buffer = createHostBuffer(device_, bytes, vk::BufferUsageFlagBits::eStorageBuffer | vk::BufferUsageFlagBits::eTransferDst |
                                                  vk::BufferUsageFlagBits::eIndirectBuffer);
  }

  std::optional<std::vector<std::vector<Rect>>> run(const PartitionRequest& request, const LevelTable& table,
                                                    const std::vector<RateTreeNode>& tree,
                                                    const std::vector<ScreenInterval>& intervals, uint64_t capacity) {
    const auto levels = static_cast<uint32_t>(table.levels.size());  // the last holds only leaves
    if (levels > 16) throw Error(ErrorCode::InvalidArgument, "dpbp-gpu supports up to 2^15 nodes");
    const auto maxSlots = static_cast<uint32_t>(request.weights.size());
    const uint32_t maxLength = std::max(request.frameWidth, request.frameHeight);
    const auto m = static_cast<uint32_t>(intervals.size());
    ensure(buffers_[0], m * sizeof(GpuInterval));
    ensure(buffers_[1], capacity * 8);
    ensure(buffers_[2], capacity * 8);
    ensure(buffers_[3], sizeof(GpuCounters));
    ensure(buffers_[4], uint64_t{levels} * maxSlots * sizeof(GpuSlot));
    ensure(buffers_[5], uint64_t{levels} * maxSlots * sizeof(GpuRegion));
    const vk::DeviceSize histogramBytes = uint64_t{maxSlots} * maxLength * sizeof(uint64_t);
    ensure(buffers_[6], histogramBytes);
    ensure(buffers_[7], histogramBytes);
    ensure(buffers_[8], 16 * 16);

    auto* gpuIntervals = static_cast<GpuInterval*>(buffers_[0].mapped);
    auto* pairs = static_cast<uint32_t*>(buffers_[1].mapped);
    for (uint32_t i = 0; i < m; ++i) {
      const ScreenInterval& s = intervals[i];
      gpuIntervals[i] = {s.x0, s.x1, s.y0, s.y1, s.weight};
      pairs[2 * i] = i, pairs[2 * i + 1] = 0;
    }
    auto* counters = static_cast<GpuCounters*>(buffers_[3].mapped);
    std::memset(counters, 0, sizeof(GpuCounters));
    counters->pairCount[0] = m;
    auto* slots = static_cast<GpuSlot*>(buffers_[4].mapped);
    for (uint32_t l = 0; l < levels; ++l)
      for (uint32_t s = 0; s < table.levels[l].size(); ++s) slots[l * maxSlots + s] = table.levels[l][s];

    std::vector<vk::Buffer> handles;
    for (const HostBuffer& b : buffers_) handles.push_back(*b.buffer);
    for (ComputeKernel* k : {&*setup_, &*histogram_, &*cut_, &*assign_, &*indirect_}) k->bindBuffers(handles);

    const vk::raii::CommandBuffer& cmd = submission_->begin();
    auto barrier = [&](vk::PipelineStageFlags2 srcStage, vk::AccessFlags2 srcAccess, vk::PipelineStageFlags2 dstStage,
                       vk::AccessFlags2 dstAccess) {
      const vk::MemoryBarrier2 b{.srcStageMask = srcStage, .srcAccessMask = srcAccess, .dstStageMask = dstStage, .dstAccessMask = dstAccess};
      cmd.pipelineBarrier2({.memoryBarrierCount = 1, .pMemoryBarriers = &b});
    };
    using Stage = vk::PipelineStageFlagBits2;
    using Access = vk::AccessFlagBits2;
    const auto computeToCompute = [&] {
      barrier(Stage::eComputeShader, Access::eShaderWrite, Stage::eComputeShader | Stage::eDrawIndirect,
              Access::eShaderRead | Access::eShaderWrite | Access::eIndirectCommandRead);
    };
    const auto groups = [](uint32_t count) { return (count + 63) / 64; };
    for (uint32_t level = 0; level < levels; ++level) {
      const auto slotCount = static_cast<uint32_t>(table.levels[level].size());
      DpbpPush push{level, slotCount, maxSlots, maxLength, static_cast<uint32_t>(capacity), level % 2 == 0 ? 1u : 0u,
                    request.frameWidth, request.frameHeight};
      setup_->record(cmd, &push, groups(slotCount));
      computeToCompute();
      if (level + 1 == levels) break;  // the last level only needs its rectangles
      cmd.fillBuffer(*buffers_[6].buffer, 0, histogramBytes, 0);
      cmd.fillBuffer(*buffers_[7].buffer, 0, histogramBytes, 0);
      barrier(Stage::eClear | Stage::eCopy, Access::eTransferWrite, Stage::eComputeShader, Access::eShaderRead | Access::eShaderWrite);
      indirect_->record(cmd, &push, 1);
      computeToCompute();
      histogram_->recordIndirect(cmd, &push, *buffers_[8].buffer, level * 16);
      computeToCompute();
      cut_->record(cmd, &push, slotCount);
      computeToCompute();
      assign_->recordIndirect(cmd, &push, *buffers_[8].buffer, level * 16);
      computeToCompute();
    }
    barrier(Stage::eComputeShader, Access::eShaderWrite, Stage::eHost, Access::eHostRead);
    submission_->submitAndWait();

    if (counters->failed) {
      throw Error(ErrorCode::InvalidArgument, "a region of the " + std::to_string(request.frameWidth) + "x" +
                                                  std::to_string(request.frameHeight) + " frame cannot be split further");
    }
    if (counters->overflow) return std::nullopt;
    const uint32_t last = levels - 1;
    const auto* finalPairs = static_cast<const uint32_t*>(buffers_[last % 2 == 0 ? 1 : 2].mapped);
    const auto* regions = static_cast<const GpuRegion*>(buffers_[5].mapped);
    axesUsed_.assign(tree.size(), CutAxis::LongerSide);
    for (uint32_t l = 0; l < last; ++l)
      for (uint32_t s = 0; s < table.levels[l].size(); ++s)
        if (table.levels[l][s].kind == 1) axesUsed_[table.treeNodes[l][s]] = regions[l * maxSlots + s].alongX ? CutAxis::X : CutAxis::Y;
    std::vector<std::vector<Rect>> rects(maxSlots);
    std::vector<uint32_t> leafOfSlot(table.levels[last].size());
    for (uint32_t s = 0; s < table.levels[last].size(); ++s) {
      leafOfSlot[s] = tree[table.treeNodes[last][s]].firstLeaf;
      const GpuRegion& r = regions[last * maxSlots + s];
      rects[leafOfSlot[s]].push_back({r.x, r.y, r.w, r.h});
    }
    for (uint32_t i = 0; i < counters->pairCount[last]; ++i) items_[leafOfSlot[finalPairs[2 * i + 1]]].push_back(finalPairs[2 * i]);
    for (auto& list : items_) std::sort(list.begin(), list.end());  // the CPU keeps input order
    return rects;
  }

  VulkanDevice::Impl& device_;
  std::optional<ComputeKernel> setup_, histogram_, cut_, assign_, indirect_;
  std::optional<CommandSubmission> submission_;
  std::array<HostBuffer, kBindings> buffers_;
  std::vector<std::vector<uint32_t>> items_;
  std::vector<ScreenInterval> intervals_;
  CutAxes axesUsed_;
  uint64_t capacity_ = 1 << 16;  // pairs per buffer; grows when a frame needs more
};

}  // namespace

std::unique_ptr<Partitioner> makeDpbpGpuPartitioner(VulkanDevice& device) { return std::make_unique<DpbpGpuPartitioner>(device); }

}  // namespace sb::detail
