#version 450
// Premultiplied over, back to front, for n RGBA16F layers: f + (1 - f.a) * b in float,
// rounded to half after every layer like the C++ reference (packHalf2x16's rounding may
// differ from round-to-nearest-even: results agree within 1 ulp of half).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Layers { uvec2 layers[]; };  // 4 halves per pixel
layout(std430, binding = 1) writeonly buffer Out { uvec2 result[]; };
layout(push_constant) uniform Push { uint pixels; uint layerCount; } push;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= push.pixels) return;
  uvec2 acc = layers[(push.layerCount - 1u) * push.pixels + i];
  for (uint l = push.layerCount - 1u; l-- > 0u;) {
    uvec2 f = layers[l * push.pixels + i];
    vec4 front = vec4(unpackHalf2x16(f.x), unpackHalf2x16(f.y));
    vec4 back = vec4(unpackHalf2x16(acc.x), unpackHalf2x16(acc.y));
    vec4 o = front + (1.0 - front.a) * back;
    acc = uvec2(packHalf2x16(o.xy), packHalf2x16(o.zw));
  }
  result[i] = acc;
}
