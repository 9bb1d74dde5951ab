#version 450
#extension GL_GOOGLE_include_directive : require
#include "mesh_interface.glsl"

// On for depth-slab renders. Off, the shader has no discard and keeps early depth tests.
layout(constant_id = 0) const bool SLAB_TEST = false;
// On for the opaque pass: alpha is written as exactly 1. Interpolating a constant 1.0
// across a triangle can give 0.9999..., which RGBA16F keeps and over-compositing sees.
layout(constant_id = 1) const bool OPAQUE_PASS = true;

layout(location = 0) in vec3 eyeNormal;
layout(location = 1) in vec4 baseColor;

layout(location = 0) out vec4 outColor;  // premultiplied alpha

void main() {
  // The exact slab clip: the same window depth the depth test sees, against boundaries
  // that neighbouring slabs share as identical floats, so every fragment lands in one slab.
  if (SLAB_TEST && (gl_FragCoord.z < push.slab.x || gl_FragCoord.z >= push.slab.y)) {
    discard;
  }
  // Ambient + Lambert headlight (light at the eye, direction +z in eye space).
  vec3 n = normalize(eyeNormal);
  float light = push.ambient + (1.0 - push.ambient) * abs(n.z);
  float alpha = OPAQUE_PASS ? 1.0 : baseColor.a;
  outColor = vec4(baseColor.rgb * light * alpha, alpha);
}
