#version 450
// Depth compositing of n RGBA8 + float depth layers: the nearest fragment wins; on equal
// depth the nearer layer (lower index) wins, as in compositeByDepth.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Layers { uint layers[]; };
layout(std430, binding = 1) writeonly buffer Out { uint result[]; };
layout(std430, binding = 2) readonly buffer Depths { float depths[]; };
layout(std430, binding = 3) writeonly buffer OutDepth { float resultDepth[]; };
layout(push_constant) uniform Push { uint pixels; uint layerCount; } push;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= push.pixels) return;
  uint colour = layers[i];
  float depth = depths[i];
  for (uint l = 1u; l < push.layerCount; ++l) {
    float d = depths[l * push.pixels + i];
    if (d < depth) { depth = d; colour = layers[l * push.pixels + i]; }
  }
  result[i] = colour;
  resultDepth[i] = depth;
}
