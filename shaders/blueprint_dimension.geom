#version 450
#extension GL_GOOGLE_include_directive : require
// blueprint (HijackGL, NPAR 2002, §4.3): dimension lines on selected long
// edges. HijackGL chose the edges by their place in the edge list, which
// flickers when a program draws in another order; here an edge is chosen by
// a hash of its object's stable id (rs_batches[b].info.w) and its end
// points in object space, snapped to a grid, so the same edges carry
// dimension lines in every frame however the object moves.
//
// For a chosen edge that faces the viewer, it draws (as rsLineQuad strokes)
// a dimension line parallel to the edge, offset dim_offset pixels to the
// edge's outer side (where its faces' normals point on screen), two
// extension lines from near the edge's ends to a little past the dimension
// line, and an architect's slash tick at each end of the dimension line.
//
// Params: dim_fraction (share of the long edges chosen), dim_min_length
// (object-space length an edge needs), dim_snap (object-space grid the end
// points are snapped to before hashing), dim_offset, dim_overshoot,
// dim_gap, dim_tick (pixels), dim_min_pixels (edges shorter on screen are
// skipped), dim_width (pixels).
#include "restyle.glsl"
#include "line.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 20) out;

#include "blueprint_dimension.glsl"

uint gEdge, gFlags, gBatch;
float gClipA[6], gClipB[6];

// One stroke from pixel pa to pixel pb, at the depth of clip position ea
// (for pa) and eb (for pb).
void stroke(vec2 pa, vec2 pb, vec4 ea, vec4 eb, vec3 eye_a, vec3 eye_b) {
  vec4 a = rsFromPixels(pa, ea.z, ea.w), b = rsFromPixels(pb, eb.z, eb.w);
  vec4 pos[4], line[4];
  float clip[24];
  if (!rsLineQuad(a, b, gClipA, gClipB, dim_width, 0.0, pos, clip, line)) return;
  for (int k = 0; k < 4; ++k) {
    gl_Position = pos[k];
    for (int i = 0; i < 6; ++i) gl_ClipDistance[i] = clip[6 * k + i];
    rs_line = line[k];
    rs_line_extend = vec2(0.0);
    rs_eye = (k >> 1) == 0 ? eye_a : eye_b;
    rs_color = vec4(1.0);
    rs_edge = gEdge;
    rs_batch = gBatch;
    rs_instance = 0u;
    rs_edge_flags = gFlags;
    EmitVertex();
  }
  EndPrimitive();
}

void main() {
  uint e = rs_v_edge[0];
  if (!rsEdgeSelected(e)) return;
  RsEdge ed = rsEdge(e);
  uint b = rs_v_batch[0];
  RsBatch bt = rs_batches[b];

  // The choice: object id and object-space end points only.
  uint h;
  if (!blueprintDimensionChosen(b, rs_v_eye[0], rs_v_eye[1], h)) return;

  // Only edges with a face toward the viewer (hidden lines stay hidden).
  vec3 mid = 0.5 * (rs_v_eye[0] + rs_v_eye[1]);
  vec3 view = rsViewDir(mid, b);
  bool two = (ed.info.w & RS_EDGE_TWO_FACES) != 0u;
  if (dot(ed.n0.xyz, view) <= 0.0 && !(two && dot(ed.n1.xyz, view) > 0.0)) return;

  vec4 A = gl_in[0].gl_Position, B = gl_in[1].gl_Position;
  for (int i = 0; i < 6; ++i) {
    gClipA[i] = gl_in[0].gl_ClipDistance[i];
    gClipB[i] = gl_in[1].gl_ClipDistance[i];
  }
  if (gClipA[4] < 0.0 || gClipB[4] < 0.0 || A.w <= 0.0 || B.w <= 0.0) return;  // crosses the near plane
  vec2 sa = rsToPixels(A), sb = rsToPixels(B);
  vec2 d = sb - sa;
  float len = length(d);
  if (len < dim_min_pixels) return;
  vec2 dir = d / len;
  vec2 side = vec2(-dir.y, dir.x);

  // The outer side: where the faces' normals point on screen.
  vec3 nrm = two ? ed.n0.xyz + ed.n1.xyz : ed.n0.xyz;
  float s = 0.1 * max(abs(mid.z), 1e-3);
  vec4 cm = rsToTarget(bt.projection * vec4(mid, 1.0), bt);
  vec4 cn = rsToTarget(bt.projection * vec4(mid + nrm * s, 1.0), bt);
  float toward = (cm.w > 0.0 && cn.w > 0.0) ? dot(rsToPixels(cn) - rsToPixels(cm), side) : 0.0;
  if (abs(toward) < 1e-3) toward = (h & 1u) == 0u ? 1.0 : -1.0;
  vec2 o = side * sign(toward);

  gEdge = e;
  gFlags = ed.info.w;
  gBatch = b;
  vec3 ea = rs_v_eye[0], eb = rs_v_eye[1];
  vec2 da = sa + o * dim_offset, db = sb + o * dim_offset;
  stroke(da, db, A, B, ea, eb);                                            // the dimension line
  stroke(sa + o * dim_gap, da + o * dim_overshoot, A, A, ea, ea);           // extension lines
  stroke(sb + o * dim_gap, db + o * dim_overshoot, B, B, eb, eb);
  vec2 slash = normalize(dir + o) * dim_tick;                               // ticks
  stroke(da - slash, da + slash, A, A, ea, ea);
  stroke(db - slash, db + slash, B, B, eb, eb);
}
