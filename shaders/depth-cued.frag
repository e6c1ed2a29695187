#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-cued wireframe (Mohr & Gleicher 2001 §4.1.1): lines fade from
// near_color to far_color with the depth cue depth-cued.vert computed
// (rs_color.x, 0 nearest .. 1 farthest), shaped by fade_power.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  float cover = rsLineAlpha(rs_line, rs_line_extend);
  if (cover <= 0.0) discard;
  float t = pow(clamp(rs_color.x, 0.0, 1.0), fade_power);
  vec4 c = mix(near_color, far_color, t);
  out_color = vec4(c.rgb, c.a * cover);
}
