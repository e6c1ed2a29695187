#version 450
#extension GL_GOOGLE_include_directive : require
// The program's own lines in their own colour, anti-aliased.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  float a = rsLineAlpha(rs_line, rs_line_extend);
  if (a <= 0.0) discard;
  out_color = vec4(rs_color.rgb, rs_color.a * a);
}
