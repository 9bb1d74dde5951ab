// Push constants shared by mesh.vert and mesh.frag; mirrors render/mesh_pipeline.hpp.
layout(push_constant) uniform MeshPush {
  mat4 viewProjection;  // computed once per frame on the host: identical for every tile/slab
  vec4 viewRow0;        // rows of the view rotation, for eye-space normals
  vec4 viewRow1;
  vec4 viewRow2;
  vec2 slab;            // keep fragments with slab.x <= window depth < slab.y
  float ambient;        // share of ambient light in the headlight shading
  float slabCullMargin; // mesh_slab.vert: cull triangles wholly this far (window depth) outside the slab
} push;
