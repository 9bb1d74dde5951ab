#version 450
// Test kernel for ComputeKernel: out[i] = in[i] * scale + offset, for i < count.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Input { float values[]; } inputs;
layout(std430, binding = 1) writeonly buffer Output { float values[]; } outputs;
layout(push_constant) uniform Push { float scale; float offset; uint count; } push;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < push.count) outputs.values[i] = inputs.values[i] * push.scale + push.offset;
}
