#version 450
#extension GL_GOOGLE_include_directive : require
// colored-pencil-2001: thick dark silhouette lines; the program's own lines
// at their own width in their own colour, lighter.
#include "restyle.glsl"
#include "line.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  vec4 l = rs_line;
  vec4 c = line_color;
  if (rs_edge == 0xffffffffu) {
    l.w = min(l.w, 0.5 * max(rsProgramLineWidth(rs_batch), 1.0));
    c = vec4(mix(rs_color.rgb, line_color.rgb, 0.6), line_color.a * program_line_alpha);
  }
  float a = rsLineAlpha(l, rs_line_extend);
  if (a <= 0.0) discard;
  a *= clamp(0.85 + 1.2 * graphiteTooth(paper, graphitePixel()), 0.45, 1.0);
  out_color = vec4(c.rgb, c.a * a);
}
