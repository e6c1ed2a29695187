#version 450
#extension GL_GOOGLE_include_directive : require
// The program's own look: fixed-function lighting per vertex (Gouraud, or
// flat from the provoking vertex), vertex colours, the texture (of the lowest unit with one) through
// its texture environment, the alpha test, the program's culling.
#define RS_FIXED_FUNCTION 1
#include "restyle.glsl"
#include "mesh.glsl"

layout(location = 0) out vec4 out_color;

void main() {
  if (rsProgramCulled(rs_batch)) discard;
  bool flat_shaded = (rs_states[rs_batches[rs_batch].info.x].flags.z & RS_STATE_FLAT) != 0u;
  bool front = rsFrontFacing(rs_batch);
  vec4 c = flat_shaded ? (front ? rs_lit_front_flat : rs_lit_back_flat) : (front ? rs_lit_front : rs_lit_back);
  uint st = rs_batches[rs_batch].info.x;
  c = rsTextureEnv(st, c, rs_texcoord);
  if (!rsAlphaTest(st, c.a)) discard;
  out_color = c;
}
