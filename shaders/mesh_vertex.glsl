// The vertex stage shared by mesh.vert and mesh_slab.vert.
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;  // straight alpha

layout(location = 0) out vec3 eyeNormal;
layout(location = 1) out vec4 baseColor;

void shadeVertex() {
  gl_Position = push.viewProjection * vec4(inPosition, 1.0);
  eyeNormal = vec3(dot(push.viewRow0.xyz, inNormal), dot(push.viewRow1.xyz, inNormal), dot(push.viewRow2.xyz, inNormal));
  baseColor = inColor;
}
