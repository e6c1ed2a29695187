#version 450
#extension GL_GOOGLE_include_directive : require
// Edge passes (one line per listed edge) and the program's own lines.
#include "restyle.glsl"
#include "line.glsl"

void main() {
#ifdef RS_SOURCE_EDGES
  uint e = rsEdgeOfVertex();
  RsVertex v = rsVertex(rsEdgeEndVertex(e));
  rs_v_edge = e;
#else
  RsVertex v = rsVertex(gl_VertexIndex);
  rs_v_edge = 0xffffffffu;
#endif
  rs_v_eye = v.position.xyz;
  rs_v_color = v.color;
  rs_v_batch = v.info.x;
  rs_v_instance = uint(gl_InstanceIndex);
  gl_Position = rsPosition(v.position.xyz, v.info.x);
}
