#version 450
#extension GL_GOOGLE_include_directive : require
// blueprint: translucent white feature lines (extended past their ends by
// line.geom's line_extend); the program's own lines at their own width.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  vec4 l = rs_line;
  float alpha = line_color.a;
  if (rs_edge == 0xffffffffu) {
    l.w = min(l.w, 0.5 * max(rsProgramLineWidth(rs_batch), 1.0));
    alpha *= program_line_alpha;
  }
  float a = rsLineAlpha(l, rs_line_extend);
  if (a <= 0.0) discard;
  out_color = vec4(line_color.rgb, alpha * a);
}
