#version 450
#extension GL_GOOGLE_include_directive : require
// Full-screen paper for the ink styles: the param colour paper_color times
// the style's `paper` grain texture (mean 0.9, so divided by 0.9), one texel
// per paper_scale pixels of the program's window, so the grain keeps its
// size when the target is drawn larger.
#include "restyle.glsl"

layout(location = 0) in vec2 rs_uv;
layout(location = 0) out vec4 out_color;

#ifndef paper_scale
#define paper_scale 1.0
#endif

void main() {
  vec2 uv = gl_FragCoord.xy / (vec2(textureSize(paper, 0)) * paper_scale * rsPixelScale());
  float grain = texture(paper, uv).r / 0.9;
  out_color = vec4(paper_color.rgb * grain, 1.0);
}
