#version 450
#extension GL_GOOGLE_include_directive : require
// pencil: thick dark graphite lines (silhouettes and creases), and the
// program's own lines at their own width, broken a little by the grain.
#include "restyle.glsl"
#include "line.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  vec4 l = rs_line;
  bool program_line = rs_edge == 0xffffffffu;
  if (program_line) l.w = min(l.w, 0.5 * max(rsProgramLineWidth(rs_batch), 1.0));
  float a = rsLineAlpha(l, rs_line_extend);
  if (program_line) a *= program_line_alpha;
  if (a <= 0.0) discard;
  float grain = graphiteTooth(paper, graphitePixel());
  a *= clamp(0.85 + grain, 0.55, 1.0);
  out_color = vec4(line_color.rgb, line_color.a * a);
}
