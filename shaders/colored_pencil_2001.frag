#version 450
#extension GL_GOOGLE_include_directive : require
// colored-pencil-2001 (Mohr & Gleicher, I3D 2001, §5.1): the surface is
// shaded with pencil strokes parallel to a drawing direction, the cross
// product of the (smooth, vertex-averaged) normal with the key light's
// direction, projected to the screen; strokes are slightly jittered, denser
// and darker where the surface turns from the light, in the object's own
// colour over a light wash of it, and broken by the paper's tooth.
#include "restyle.glsl"
#include "mesh.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  vec3 n = normalize(rs_normal);
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;  // the side we see
  vec3 L = normalize(rs.light.xyz);
  float lit = max(dot(n, L), 0.0);
  float darkness = pow(clamp(1.0 - mix(fill_light, 1.0, lit), 0.0, 1.0), tone_gamma);

  vec3 d = cross(n, L);
  vec2 dir = dot(d.xy, d.xy) > 1e-6 ? d.xy : vec2(1.0, 1.0);

  vec2 px = graphitePixel();
  float tooth = graphiteTooth(paper, px);
  float cov = graphiteHatch(px, dir, darkness, hatch_spacing, hatch_width, hatch_length, 29u);
  cov *= clamp(0.7 + 1.6 * tooth, 0.2, 1.0);
  vec3 base = graphiteBaseColor(rs_batch, rs_color).rgb;
  vec3 pencil = base * mix(1.0, shadow_shade, darkness);
  float wash_cover = wash * clamp(0.8 + 1.5 * tooth, 0.0, 1.0);
  vec3 c = mix(vec3(1.0), base, wash_cover);
  c = mix(c, pencil, clamp(cov * pencil_opacity, 0.0, 1.0));
  out_color = vec4(c, 1.0);
}
