#version 450
// Only here to show that host apps can embed their own SPIR-V with sortboth_compile_shaders.
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Values { float values[]; };
void main() { values[gl_GlobalInvocationID.x] *= 2.0; }
