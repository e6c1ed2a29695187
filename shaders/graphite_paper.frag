#version 450
#extension GL_GOOGLE_include_directive : require
// Full-screen pass (blend = "multiply", no depth test) that lays the paper
// under everything drawn: the style's `paper` texture (kind "paper") as
// grain, one texel per pixel, tinted by the `paper_color` param if the
// style declares it, its contrast scaled by `paper_grain` if declared.
#include "restyle.glsl"
#include "graphite_common.glsl"

layout(location = 0) in vec2 rs_uv;
layout(location = 0) out vec4 out_color;

#ifndef paper_color
#define paper_color vec4(1.0)
#endif
#ifndef paper_grain
#define paper_grain 0.5
#endif

void main() {
  float g = graphiteGrain(paper, graphitePixel());
  out_color = vec4(paper_color.rgb * clamp(1.0 + paper_grain * 0.25 * g, 0.0, 1.0), 1.0);
}
