#version 450
#extension GL_GOOGLE_include_directive : require
// Toon shading after Lake et al., "Stylized rendering techniques for scalable
// real-time 3D animation" (NPAR 2000): the diffuse term n.l of the key light
// (rs.light) indexes a 1D ramp of a few flat tones (texture ramp, nearest),
// times the object's own colour: the program's material diffuse, or the
// vertex colour where colour material drives the diffuse or lighting is off.
// Two-sided: the normal is turned toward the viewer. Honours the program's
// culling unless the bool param program_culling is false (then every face
// is drawn and the depth test alone decides: right for solids whose winding
// the program got wrong). The pass pushes its depth back by a slope-scaled
// offset (depth_slope in toon.toml) so the whole width of the outlines drawn
// next shows; the shader does not write gl_FragDepth, which would turn off
// early depth testing (on lavapipe it cost a fifth of the frame).
#include "restyle.glsl"
#include "mesh.glsl"

layout(location = 0) out vec4 out_color;

#ifndef shade_offset
#define shade_offset 0.0
#endif

// The colour GL would take as this fragment's diffuse material.
vec4 baseColor() {
  // Field by field: a whole RsState copied per fragment is slow on lavapipe.
  uint st = rs_batches[rs_batch].info.x;
  uvec4 flags = rs_states[st].flags;
  if ((flags.x & RS_ENABLE_LIGHTING) == 0u) return rs_color;
  bool back = !rsFrontFacing(rs_batch) && (flags.z & RS_STATE_TWO_SIDE) != 0u;
  uint cm = rs_states[st].color_material.x;
  if ((cm & RS_CM_DIFFUSE) != 0u && (cm & (back ? RS_CM_BACK : RS_CM_FRONT)) != 0u) return rs_color;
  return rs_states[st].material[back ? 1 : 0].diffuse;
}

void main() {
#ifdef program_culling
  if (program_culling && rsProgramCulled(rs_batch)) discard;
#else
  if (rsProgramCulled(rs_batch)) discard;
#endif
  vec3 n = rs_normal;
  if (dot(n, n) < 1e-12) n = cross(dFdx(rs_eye), dFdy(rs_eye));
  n = normalize(n);
  if (dot(n, rsViewDir(rs_eye, rs_batch)) < 0.0) n = -n;
  float ndl = clamp(dot(n, normalize(rs.light.xyz)) + shade_offset, 0.0, 1.0);
  float size = float(textureSize(ramp, 0).x);
  vec3 tone = texture(ramp, vec2((min(ndl * size, size - 0.5)) / size, 0.5)).rgb;
  vec4 base = baseColor();
  out_color = vec4(base.rgb * tone, 1.0);
}
