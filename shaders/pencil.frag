#version 450
#extension GL_GOOGLE_include_directive : require
// pencil (HijackGL, NPAR 2002, §4.2): graphite hatching applied in screen
// space (so its density is the same on every object at every distance),
// stroke direction perpendicular to the projected normal biased upward,
// strokes sparser, thinner and lighter where the surface faces the key
// light (rs.light); cross-hatching in the darkest tones; grey graphite
// broken by the paper grain.
#include "restyle.glsl"
#include "mesh.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  vec3 n = normalize(rs_normal);
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;  // the side we see
  float lit = max(dot(n, rs.light.xyz), 0.0);
  float darkness = clamp(1.0 - mix(fill_light, 1.0, lit), 0.0, 1.0);
  darkness = pow(darkness, tone_gamma);

  // Perpendicular to the normal projected on the view plane, biased upward.
  vec2 np = n.xy + vec2(0.0, up_bias);
  if (dot(np, np) < 1e-6) np = vec2(0.0, 1.0);
  vec2 dir = vec2(-np.y, np.x);

  vec2 px = graphitePixel();
  float cov = graphiteHatch(px, dir, darkness, hatch_spacing, hatch_width, hatch_length, 17u);
  if (darkness > cross_from) {
    float d2 = (darkness - cross_from) / (1.0 - cross_from);
    cov = max(cov, graphiteHatch(px, vec2(-dir.y, dir.x) + 0.35 * dir, d2, hatch_spacing * 1.2, hatch_width, hatch_length, 91u));
  }
  float grain = graphiteTooth(paper, px);
  cov *= clamp(0.75 + 1.5 * grain, 0.25, 1.0);
  // A faint smudge of graphite under the strokes keeps the tone continuous.
  float smudge = 0.12 * darkness * clamp(0.8 + grain, 0.0, 1.0);
  float ink = clamp(max(cov * lead_opacity, smudge), 0.0, 1.0);
  out_color = vec4(mix(vec3(1.0), lead.rgb, ink), 1.0);
}
