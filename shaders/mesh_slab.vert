#version 450
#extension GL_GOOGLE_include_directive : require
#include "mesh_interface.glsl"

// Depth-slab renders: cull the triangles that lie wholly in front of or behind the slab
// before they are rasterised. The fragment shader's slab test stays the exact clip; this
// only drops triangles whose every fragment it would discard. A cull distance removes a
// triangle whose three vertices are all negative and leaves every other one untouched (no
// clipping, so the kept triangles rasterise exactly as without it). In clip space
// "window depth < d" is the half-space z - d * w < 0, so the test needs no division.
// The position must match mesh.vert's bit for bit (both run mesh_vertex.glsl's code;
// the exactness tests check it on the device). `invariant` would say so, but glslang puts
// it on the block member, which the SPIR-V validator rejects.
out gl_PerVertex {
  vec4 gl_Position;
  float gl_CullDistance[2];
};

#include "mesh_vertex.glsl"

void main() {
  shadeVertex();
  // Open ends are infinite; window depth lies in [0, 1], so -1 and 2 cut nothing and keep
  // the distances finite (with an infinity, lavapipe culled everything). The margin (the
  // CPU culling's kCullDepthMargin, 1e-5) is far wider than the rounding
  // of an interpolated window depth in the exactness tests, so a triangle with a fragment
  // inside the slab keeps a vertex inside the widened slab.
  const float front = max(push.slab.x, -1.0) - push.slabCullMargin;
  const float back = min(push.slab.y, 2.0) + push.slabCullMargin;
  gl_CullDistance[0] = gl_Position.z - front * gl_Position.w;  // negative: in front of the slab
  gl_CullDistance[1] = back * gl_Position.w - gl_Position.z;   // negative: behind it
}
