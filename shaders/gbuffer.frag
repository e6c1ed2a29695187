#version 450
#extension GL_GOOGLE_include_directive : require
// The G-buffer of a triangle pass with target = "gbuffer" (use with
// mesh.vert): xyz the unit eye-space normal turned toward the eye, w the
// linear depth (distance along the view axis, > 0). Pixels no surface
// covers keep the clear value, w = 0. Later fullscreen passes read it as
// rsGBuffer (image_edges.frag). Honours the program's culling.
#include "restyle.glsl"
#include "mesh.glsl"

layout(location = 0) out vec4 out_gbuffer;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  vec3 n = rs_normal;
  float len = length(n);
  // A face without a usable normal gets the one of its screen-space plane.
  n = len > 1e-20 ? n / len : normalize(cross(dFdx(rs_eye), dFdy(rs_eye)));
  // Both sides of a surface are the same surface to an edge detector.
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;
  float depth = rsOrthographic(rs_batch) ? 1.0 + gl_FragCoord.z : -rs_eye.z;
  out_gbuffer = vec4(n, max(depth, 1e-20));
}
