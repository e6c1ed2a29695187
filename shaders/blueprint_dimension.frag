#version 450
#extension GL_GOOGLE_include_directive : require
// blueprint: dimension lines, ticks and extension lines (blueprint_dimension.geom).
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  float a = rsLineAlpha(rs_line, rs_line_extend);
  if (a <= 0.0) discard;
  out_color = vec4(dim_color.rgb, dim_color.a * a);
}
