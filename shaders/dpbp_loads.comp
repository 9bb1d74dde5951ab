#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One invocation per pair of the last level: each leaf's load, the weight of its units.
layout(local_size_x = 64) in;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= min(pairCount[push.level], push.capacity)) return;
  uvec2 p = readPair(i);
  atomicAdd(loads[slots[push.level * push.maxSlots + p.y].firstLeaf], uint64_t(intervals[p.x].weight));
}
