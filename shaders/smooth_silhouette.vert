#version 450
#extension GL_GOOGLE_include_directive : require
// The vertex stage of smooth silhouettes (a triangle pass with
// silhouettes = "smooth"): the line varyings of line.glsl plus g = n.v, the
// vertex normal against the unit direction to the eye, that
// smooth_silhouette.geom interpolates along the triangle's edges. Each vertex
// is pulled toward the eye by depth_pull of its distance (default 0.002), as
// ink_edge.vert does, so the silhouette passes the depth test against the
// surface it lies on while lines behind other surfaces stay hidden.
#include "restyle.glsl"
#include "line.glsl"

#ifndef depth_pull
#define depth_pull 0.002
#endif

layout(location = 5) out float rs_v_g;

void main() {
  RsVertex v = rsVertex(gl_VertexIndex);  // eye space (restyle.glsl)
  uint bi = v.info.x;
  vec3 p = v.position.xyz;
  // The normal may be unnormalised after interpolation by the program; only
  // the sign of g and its linear interpolation matter, and both need the
  // unit view direction so that g is comparable between the vertices.
  rs_v_g = dot(v.normal.xyz, rsViewDir(p, bi));
  if (rsOrthographic(bi)) p.z += depth_pull * max(abs(p.z), 1.0);
  else p *= 1.0 - depth_pull;
  rs_v_eye = v.position.xyz;
  rs_v_color = v.color;
  rs_v_edge = 0xffffffffu;
  rs_v_batch = bi;
  rs_v_instance = uint(gl_InstanceIndex);
  gl_Position = rsPosition(p, bi);
}
