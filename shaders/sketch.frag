#version 450
#extension GL_GOOGLE_include_directive : require
// Sketch (Mohr & Gleicher 2001 §4.1.2): one pass of a pencil stroke over an
// edge, drawn repeat times with different screen-space jitter (ink_line.geom).
// Low-alpha graphite (param ink) so where the repeats cross the line
// darkens; each stroke fades in and out over its first and last taper
// pixels, its pressure varies per stroke, and the paper's grain (texture
// paper) breaks it up where the pencil skips over the paper's tooth.
// Creases and the program's own lines are drawn lighter (param
// crease_weight) than silhouettes and boundaries.
#include "restyle.glsl"
#include "line.glsl"

layout(location = 0) out vec4 out_color;

#ifndef paper_scale
#define paper_scale 1.0
#endif

void main() {
  float cover = rsLineAlpha(rs_line, rs_line_extend);
  if (cover <= 0.0) discard;
  float s = rsPixelScale();
  // Fade-in and fade-out along the stroke (rs_line.y runs from -cap to len + cap).
  float tp = max(taper * s, 1e-3);
  float along = min(rs_line.y + rs_line_extend.x, rs_line.z + rs_line_extend.x - rs_line.y);
  float ends = mix(0.35, 1.0, clamp(along / tp, 0.0, 1.0));
  float pressure = mix(0.6, 1.0, rsHash01(rsHash(rs_edge * 0x2c1b3c6du + rs_instance * 0x297a2d39u)));
  vec2 uv = gl_FragCoord.xy / (vec2(textureSize(paper, 0)) * paper_scale * s);
  float tooth = clamp((texture(paper, uv).r - 0.8) / 0.2, 0.0, 1.0);  // 0 in the grain's pits .. 1 on its peaks
  float grain = mix(1.0, tooth, grain_bite);
  float weight = (rs_edge_flags & (RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY)) != 0u ? 1.0 : crease_weight;
  out_color = vec4(ink.rgb, ink.a * cover * ends * pressure * grain * weight);
}
