#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// The dispatch size for this level's pair kernels, from the pair count on the GPU.
layout(local_size_x = 1) in;

void main() {
  uint count = min(pairCount[push.level], push.capacity);
  dispatchArgs[push.level] = uvec4((count + 63u) / 64u, 1u, 1u, 0u);
}
