#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One invocation per slot: the region from the parent's cut, and where this region may be cut.
layout(local_size_x = 64) in;

void main() {
  uint s = gl_GlobalInvocationID.x;
  if (s >= push.slotCount) return;
  Slot slot = slots[push.level * push.maxSlots + s];
  Region r;
  if (push.level == 0u) {
    r.x = 0u; r.y = 0u; r.w = push.frameWidth; r.h = push.frameHeight;
  } else {
    Region parent = regions[(push.level - 1u) * push.maxSlots + slot.parent];
    Slot parentSlot = slots[(push.level - 1u) * push.maxSlots + slot.parent];
    r.x = parent.x; r.y = parent.y; r.w = parent.w; r.h = parent.h;
    if (parentSlot.kind == 1u) {
      if (parent.alongX != 0u) {
        if (slot.side == 0u) r.w = parent.cut; else { r.x = parent.x + parent.cut; r.w = parent.w - parent.cut; }
      } else {
        if (slot.side == 0u) r.h = parent.cut; else { r.y = parent.y + parent.cut; r.h = parent.h - parent.cut; }
      }
    }
  }
  r.alongX = 0u; r.span = 0u; r.minCut = 0u; r.maxCut = 0u; r.proportional = 0u; r.cut = 0u; r.pad0 = 0u; r.pad1 = 0u;
  if (slot.kind == 1u) {
    // The hinted side (0: the longer); the other when it cannot hold both children.
    bool first = slot.axis == 0u ? (r.w >= r.h) : (slot.axis == 1u);
    for (int attempt = 0; attempt < 2; ++attempt) {
      bool alongX = (attempt == 0) ? first : !first;
      uint span = alongX ? r.w : r.h;
      uint across = alongX ? r.h : r.w;
      uint minCut = (slot.leftLeaves + across - 1u) / across;
      uint rightMin = (slot.rightLeaves + across - 1u) / across;
      if (span < minCut + rightMin || minCut == 0u) continue;
      r.alongX = alongX ? 1u : 0u; r.span = span; r.minCut = minCut; r.maxCut = span - rightMin;
      break;
    }
    if (r.span == 0u) {
      atomicMax(failed, 1u);
    } else {
      uint64_t c = (uint64_t(r.span) * uint64_t(slot.leftWeight) + uint64_t(1u << 19)) / uint64_t(1u << 20);
      r.proportional = uint(clamp(c, uint64_t(r.minCut), uint64_t(r.maxCut)));
    }
  }
  regions[push.level * push.maxSlots + s] = r;
}
