#version 450
#extension GL_GOOGLE_include_directive : require
// blueprint: the blue sheet, mottled by the paper grain, with a faint grid
// (drawn where no surface is: a full-screen pass at the far plane tested
// against the surfaces' depth).
#include "restyle.glsl"
#include "graphite_common.glsl"

layout(location = 0) in vec2 rs_uv;
layout(location = 0) out vec4 out_color;

void main() {
  vec2 px = graphitePixel();
  float g = graphiteGrain(paper, px);
  vec3 c = sheet.rgb * (1.0 + 0.12 * g);
  float step_px = grid_spacing * rsPixelScale();
  vec2 f = abs(fract(px / step_px + 0.5) - 0.5) * step_px;  // pixels to the nearest grid line
  float on = clamp(1.0 - min(f.x, f.y), 0.0, 1.0);
  out_color = vec4(mix(c, line_color.rgb, grid_alpha * on), 1.0);
}
