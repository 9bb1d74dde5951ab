#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One invocation per (interval, slot) pair: the start and end bucket histograms.
layout(local_size_x = 64) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= min(pairCount[push.level], push.capacity)) return;
  uvec2 p = readPair(i);
  uint index = push.level * push.maxSlots + p.y;
  if (slots[index].kind != 1u) return;
  Region r = regions[index];
  Interval s = intervals[p.x];
  uvec2 e = extentAlong(s, r);
  atomicAdd(histStart[p.y * push.maxLength + e.x], uint64_t(s.weight));
  atomicAdd(histEnd[p.y * push.maxLength + e.y], uint64_t(s.weight));
}
