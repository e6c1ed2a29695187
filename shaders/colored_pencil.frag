#version 450
#extension GL_GOOGLE_include_directive : require
// colored-pencil (Mohr & Gleicher, I3D 2001, §4.1.3): a false face normal
// per triangle (the cross product of two of its sides, here from the screen
// derivatives of the eye position), flipped to face the viewer since front
// and back cannot be told apart; the object's colour scaled by (ny + 1) / 2
// (a light from the top of the viewport) and quantized to a few levels; laid
// on the paper grain like pigment that catches only the ridges.
#include "restyle.glsl"
#include "mesh.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  vec3 n = normalize(cross(dFdx(rs_eye), dFdy(rs_eye)));
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;
  float shade = mix(lift, 1.0, 0.5 * (n.y + 1.0));
  float q = max(ceil(shade * float(levels) - 1e-4), 1.0) / float(levels);
  vec3 base = graphiteBaseColor(rs_batch, rs_color).rgb;
  vec3 pigment = base * q;
  // Pigment lies on the paper's ridges: the grain decides how much of it
  // covers the white paper.
  float grain = graphiteTooth(paper, graphitePixel());
  float cover = clamp(pressure + grain_bite * grain, 0.0, 1.0);
  out_color = vec4(mix(vec3(1.0), pigment, cover), 1.0);
}
