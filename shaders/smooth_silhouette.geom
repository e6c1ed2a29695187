#version 450
#extension GL_GOOGLE_include_directive : require
// Smooth silhouettes after Hertzmann & Zorin, "Illustrating Smooth
// Surfaces" (SIGGRAPH 2000), section 3: the silhouette of the smooth surface
// a mesh stands for is where g = n.v changes sign, n the vertex normal and v
// the direction to the eye. g is linear along each edge, so the zero
// crossings are found by linear interpolation between the vertices' g, and
// the silhouette's piece inside a triangle is the segment between the two
// crossings on its edges. Neighbouring triangles compute the same crossing
// on their shared edge (same two end values), so the pieces join into
// curves without gaps or overlaps.
//
// Corner cases:
// - a vertex with g == 0 exactly counts as front-facing (g >= 0), the usual
//   symbolic perturbation: every triangle then has either no sign change or
//   exactly two edges with one, and a crossing at such a vertex is the
//   vertex itself (t = 0 or 1), so the curve passes through it once; when
//   both ends of an edge are 0 and the third vertex is behind, the segment
//   is that edge;
// - all three of one sign: nothing;
// - a degenerate triangle (zero area in eye space): nothing; its crossing
//   lies on an edge its neighbours share and draw.
//
// The segment is drawn as the other lines are (rsLineQuad: constant pixel
// width, near-plane clipping, anti-aliased sides and round caps), with the
// line varyings of line.glsl: rs_edge is the triangle's number,
// rs_edge_flags RS_EDGE_SILHOUETTE. Params it reads when declared:
// line_width (else the program's glLineWidth) and line_extend, in pixels of
// the program's window.
#include "restyle.glsl"
#include "line.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 4) out;

layout(location = 5) in float rs_v_g[];

#ifdef line_width
#define RS_LINE_WIDTH (line_width * rsPixelScale())
#else
#define RS_LINE_WIDTH rsProgramLineWidth(rs_v_batch[0])
#endif
#ifdef line_extend
#define RS_LINE_EXTEND (line_extend * rsPixelScale())
#else
#define RS_LINE_EXTEND 0.0
#endif

void main() {
  bool front[3];
  for (int i = 0; i < 3; ++i) front[i] = rs_v_g[i] >= 0.0;
  if (front[0] == front[1] && front[1] == front[2]) return;
  vec3 e1 = rs_v_eye[1] - rs_v_eye[0], e2 = rs_v_eye[2] - rs_v_eye[0];
  vec3 area = cross(e1, e2);
  float scale = max(dot(e1, e1), dot(e2, e2));
  if (dot(area, area) <= 1e-14 * scale * scale) return;

  // The two crossings, on the edges whose ends differ in sign.
  vec4 pos[2];
  float clip[2][6];
  vec3 eye[2];
  vec4 color[2];
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    int j = (i + 1) % 3;
    if (front[i] == front[j] || n == 2) continue;
    // The signs differ, so one of the two is < 0 and the denominator is not 0.
    float t = rs_v_g[i] / (rs_v_g[i] - rs_v_g[j]);
    // Clip coordinates are linear in eye space, so interpolating them at
    // the eye-space parameter puts the point exactly where it belongs.
    pos[n] = mix(gl_in[i].gl_Position, gl_in[j].gl_Position, t);
    for (int k = 0; k < 6; ++k) clip[n][k] = mix(gl_in[i].gl_ClipDistance[k], gl_in[j].gl_ClipDistance[k], t);
    eye[n] = mix(rs_v_eye[i], rs_v_eye[j], t);
    color[n] = mix(rs_v_color[i], rs_v_color[j], t);
    ++n;
  }
  if (n != 2) return;
  vec4 quad[4], line[4];
  float qclip[24];
  if (!rsLineQuad(pos[0], pos[1], clip[0], clip[1], RS_LINE_WIDTH, RS_LINE_EXTEND, quad, qclip, line)) return;
  for (int k = 0; k < 4; ++k) {
    gl_Position = quad[k];
    for (int i = 0; i < 6; ++i) gl_ClipDistance[i] = qclip[6 * k + i];
    rs_line = line[k];
    rs_line_extend = vec2(RS_LINE_EXTEND, 0.0);
    int end = k >> 1;
    rs_eye = eye[end];
    rs_color = color[end];
    rs_edge = uint(gl_PrimitiveIDIn);
    rs_batch = rs_v_batch[0];
    rs_instance = rs_v_instance[0];
    rs_edge_flags = RS_EDGE_SILHOUETTE;
    EmitVertex();
  }
  EndPrimitive();
}
