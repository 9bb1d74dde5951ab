#version 450
// Premultiplied over, back to front, for n RGBA8 layers: out = f + round((255 - f.a) * b / 255)
// per channel with the same integer arithmetic as image/composite_reference.cpp (exact).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Layers { uint layers[]; };  // [layer * pixels + pixel], RGBA8 packed
layout(std430, binding = 1) writeonly buffer Out { uint result[]; };
layout(push_constant) uniform Push { uint pixels; uint layerCount; } push;

uint overChannel(uint f, uint fa, uint b) {
  uint x = (255u - fa) * b + 128u;
  return min(255u, f + ((x + (x >> 8)) >> 8));
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= push.pixels) return;
  uint acc = layers[(push.layerCount - 1u) * push.pixels + i];
  for (uint l = push.layerCount - 1u; l-- > 0u;) {
    uint f = layers[l * push.pixels + i];
    uint fa = f >> 24;
    uint r = overChannel(f & 255u, fa, acc & 255u);
    uint g = overChannel((f >> 8) & 255u, fa, (acc >> 8) & 255u);
    uint b = overChannel((f >> 16) & 255u, fa, (acc >> 16) & 255u);
    uint a = overChannel(fa, fa, acc >> 24);
    acc = r | (g << 8) | (b << 16) | (a << 24);
  }
  result[i] = acc;
}
