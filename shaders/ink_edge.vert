#version 450
#extension GL_GOOGLE_include_directive : require
// edge.vert for the ink styles: each end of an edge pulled toward the eye by
// a fraction of its distance (param depth_pull, default 0.002) before
// projection. The point stays on the same pixel, and the depth offset grows
// with the distance as the depth slope of the surfaces under a line of
// constant pixel width does, so visible edges pass the depth test at every
// distance while hidden edges stay hidden up to a pixel or so from the
// corner where they meet the silhouette (a fixed window-depth bias is too
// small near the eye and far too large far away under a perspective
// projection). The pass's depth_bias is still added (useful under an
// orthographic projection, where the pull is measured from z = 0).
#include "restyle.glsl"
#include "line.glsl"

#ifndef depth_pull
#define depth_pull 0.002
#endif

void main() {
#ifdef RS_SOURCE_EDGES
  uint e = rsEdgeOfVertex();
  RsVertex v = rsVertex(rsEdgeEndVertex(e));
  rs_v_edge = e;
#else
  RsVertex v = rsVertex(gl_VertexIndex);
  rs_v_edge = 0xffffffffu;
#endif
  uint bi = v.info.x;
  vec3 p = v.position.xyz;
  if (rsOrthographic(bi)) p.z += depth_pull * max(abs(p.z), 1.0);
  else p *= 1.0 - depth_pull;
  rs_v_eye = v.position.xyz;
  rs_v_color = v.color;
  rs_v_batch = bi;
  rs_v_instance = uint(gl_InstanceIndex);
  gl_Position = rsPosition(p, bi);
}
