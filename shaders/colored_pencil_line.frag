#version 450
#extension GL_GOOGLE_include_directive : require
// colored-pencil: the jittered strokes along each triangle edge, in a darker
// shade of the object's quantized colour (the shade of its first face,
// (ny + 1) / 2 with the face normal flipped toward the viewer); the
// program's own lines in their colour at their own width.
#include "restyle.glsl"
#include "line.glsl"
#include "graphite_common.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  vec4 l = rs_line;
  vec3 c;
  if (rs_edge == 0xffffffffu) {
    l.w = min(l.w, 0.5 * max(rsProgramLineWidth(rs_batch), 1.0));
    c = mix(rs_color.rgb, stroke_color.rgb, 0.5);
  } else {
    vec3 n = rsEdge(rs_edge).n0.xyz;
    if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;
    float shade = mix(lift, 1.0, 0.5 * (n.y + 1.0));
    float q = max(ceil(shade * float(levels) - 1e-4), 1.0) / float(levels);
    c = graphiteBaseColor(rs_batch, rs_color).rgb * q * stroke_shade;
  }
  float a = rsLineAlpha(l, rs_line_extend);
  if (a <= 0.0) discard;
  float grain = graphiteTooth(paper, graphitePixel());
  a *= clamp(0.8 + 1.5 * grain, 0.2, 1.0);
  if (rs_edge == 0xffffffffu) a *= program_line_alpha;
  out_color = vec4(c, stroke_color.a * a);
}
