// The vertex stage of triangle and point passes, and the varyings it hands
// to the fragment stage (include after restyle.glsl in both). Define
// RS_FIXED_FUNCTION before including it to get the program's own
// fixed-function lighting per vertex (rs_lit_*), RS_OBJECT_SPACE to get
// object-space positions (for textures that stick to the surface).
#ifndef RESTYLE_MESH_GLSL
#define RESTYLE_MESH_GLSL

#ifdef RS_STAGE_VERTEX
#define RS_VARYING out
#else
#define RS_VARYING in
#endif

layout(location = 0) RS_VARYING vec3 rs_eye;        // eye-space position
layout(location = 1) RS_VARYING vec3 rs_normal;     // eye-space normal (program's, else smooth, else face)
layout(location = 2) RS_VARYING vec4 rs_color;      // the vertex colour
layout(location = 3) flat RS_VARYING uint rs_batch;
layout(location = 4) RS_VARYING vec4 rs_texcoord;
layout(location = 5) flat RS_VARYING uint rs_object;
layout(location = 6) flat RS_VARYING uint rs_instance;
#ifdef RS_FIXED_FUNCTION
layout(location = 7) RS_VARYING vec4 rs_lit_front;
layout(location = 8) RS_VARYING vec4 rs_lit_back;
layout(location = 9) flat RS_VARYING vec4 rs_lit_front_flat;
layout(location = 10) flat RS_VARYING vec4 rs_lit_back_flat;
#endif
#ifdef RS_OBJECT_SPACE
layout(location = 11) RS_VARYING vec3 rs_object_position;
#endif

#ifdef RS_STAGE_VERTEX
void main() {
  RsVertex raw = rs_vertices[gl_VertexIndex];
  RsVertex v = rsVertex(gl_VertexIndex);
  uint b = v.info.x;
  rs_eye = v.position.xyz;
  rs_normal = v.normal.xyz;
  rs_color = v.color;
  rs_batch = b;
  rs_texcoord = v.texcoord;
  rs_object = v.info.y;
  rs_instance = uint(gl_InstanceIndex);
  gl_Position = rsPosition(v.position.xyz, b);
#ifdef RS_SOURCE_POINTS
  gl_PointSize = max(1.0, rsProgramPointSize(b));
#endif
#ifdef RS_FIXED_FUNCTION
  uint st = rs_batches[b].info.x;
  rs_lit_front = rsLighting(st, v.position.xyz, v.normal.xyz, v.color, false);
  rs_lit_back = (rs_states[st].flags.z & RS_STATE_TWO_SIDE) != 0u ? rsLighting(st, v.position.xyz, v.normal.xyz, v.color, true)
                                                                 : rs_lit_front;
  rs_lit_front_flat = rs_lit_front;
  rs_lit_back_flat = rs_lit_back;
#endif
#ifdef RS_OBJECT_SPACE
  // The buffer's own object space (eye space under a singular modelview,
  // where GL's object space has no inverse either).
  rs_object_position = raw.position.xyz / raw.position.w;
#endif
}
#endif

#endif
