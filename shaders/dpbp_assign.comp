#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One invocation per pair: send the interval to the child (or children) its extent
// reaches; units crossing the cut go to both.
layout(local_size_x = 64) in;

void append(uvec2 p) {
  uint at = atomicAdd(pairCount[push.level + 1u], 1u);
  if (at < push.capacity) writePair(at, p); else atomicMax(overflow, 1u);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= min(pairCount[push.level], push.capacity)) return;
  uvec2 p = readPair(i);
  uint index = push.level * push.maxSlots + p.y;
  Slot slot = slots[index];
  if (slot.kind != 1u) { append(uvec2(p.x, slot.child0)); return; }
  Region r = regions[index];
  uvec2 e = extentAlong(intervals[p.x], r);
  if (e.x < r.cut) append(uvec2(p.x, slot.child0));
  if (e.y >= r.cut) append(uvec2(p.x, slot.child1));
}
