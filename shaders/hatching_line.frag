#version 450
#extension GL_GOOGLE_include_directive : require
// hatching: silhouettes in dark ink at full width, creases at half, the
// program's own lines at their own width.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  vec4 l = rs_line;
  if (rs_edge == 0xffffffffu) l.w = min(l.w, 0.5 * max(rsProgramLineWidth(rs_batch), 1.0));
  else if ((rs_edge_flags & (RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY)) == 0u) l.w *= crease_scale;
  float a = rsLineAlpha(l, rs_line_extend);
  if (a <= 0.0) discard;
  if (rs_edge == 0xffffffffu) a *= program_line_alpha;
  out_color = vec4(ink.rgb, ink.a * a);
}
