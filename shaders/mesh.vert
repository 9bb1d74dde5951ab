#version 450
#extension GL_GOOGLE_include_directive : require
#include "mesh_interface.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;  // straight alpha

layout(location = 0) out vec3 eyeNormal;
layout(location = 1) out vec4 baseColor;

void main() {
  gl_Position = push.viewProjection * vec4(inPosition, 1.0);
  eyeNormal = vec3(dot(push.viewRow0.xyz, inNormal), dot(push.viewRow1.xyz, inNormal), dot(push.viewRow2.xyz, inNormal));
  baseColor = inColor;
}
