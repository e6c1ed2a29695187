#version 450
#extension GL_GOOGLE_include_directive : require
// One triangle over the whole target, for full-screen passes.
#include "restyle.glsl"

layout(location = 0) out vec2 rs_uv;  // 0..1, y up as in GL

void main() {
  vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
  rs_uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
