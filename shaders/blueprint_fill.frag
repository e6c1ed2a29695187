#version 450
#extension GL_GOOGLE_include_directive : require
// blueprint: the surfaces write depth only (blend = "alpha", alpha 0), so
// lines behind them stay hidden and the paper shows through.
#include "restyle.glsl"
#include "mesh.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  out_color = vec4(0.0);
}
