#version 450
#extension GL_GOOGLE_include_directive : require
// line.geom for the ink styles (wireframe, wireframe-features, depth-cued,
// sketch, toon, high-contrast): the same near-clipped, anti-aliased
// screen-space quads, with
//  - widths, extensions and jitter given in pixels of the program's window
//    and scaled to the target (rsPixelScale), so a picture drawn at --size
//    2x looks the same, only sharper;
//  - a width per kind of edge: line_width for silhouettes and boundaries,
//    crease_width (when declared) for creases, the program's own lines and
//    every other edge;
//  - jitter (when declared) keyed by the edge's end *locations* and the
//    instance, so the strokes of one repeat stay joined along a contour
//    (a smooth silhouette wobbles as one stroke instead of breaking into
//    hairs), plus jitter_break (when declared, a fraction of jitter) keyed by
//    the edge itself, which opens small gaps and overlaps between strokes.
//    Offsets are in screen space (Mohr & Gleicher 2001 §4.1.2) and the same
//    in every frame for the same edge. The per-edge part is at most a sixth
//    of the edge's screen length, and line_extend at most a quarter of it.
#include "restyle.glsl"
#include "line.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

#ifndef line_width
#define line_width 1.0
#endif
#ifndef line_extend
#define line_extend 0.0
#endif

// A random offset in [-1, 1]^2 from a key.
vec2 inkOffset(uint key) { return vec2(rsHash01(key), rsHash01(key ^ 0x68e31da4u)) * 2.0 - 1.0; }

// rsLineQuad (restyle.glsl) with one change: the corners past each end get
// the depth of the line extended to them (window depth is affine in screen
// position along a projected line), not the depth of the end itself. With
// the end's depth the whole quad's depth is stretched over len + 2 caps, so a
// line that runs steeply in depth ends up behind its own surface near its
// nearer end and drops out there.
bool inkLineQuad(vec4 a, vec4 b, float ca[6], float cb[6], float width, float extend,
                 out vec4 pos[4], out float clip[24], out vec4 quad[4]) {
  float na = ca[4], nb = cb[4];
  if (na < 0.0 && nb < 0.0) return false;
  if (na < 0.0 || nb < 0.0) {
    float t = na / (na - nb);
    vec4 m = mix(a, b, t);
    float cm[6];
    for (int i = 0; i < 6; ++i) cm[i] = mix(ca[i], cb[i], t);
    cm[4] = 0.0;
    if (na < 0.0) { a = m; ca = cm; } else { b = m; cb = cm; }
  }
  if (a.w <= 0.0 || b.w <= 0.0) return false;
  vec2 sa = rsToPixels(a), sb = rsToPixels(b);
  vec2 d = sb - sa;
  float len = length(d);
  vec2 dir = len > 1e-4 ? d / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-dir.y, dir.x);
  float h = 0.5 * width + 1.0;
  float cap = h + extend;
  float za = a.z / a.w, zb = b.z / b.w;
  float dz = len > 1e-4 ? (zb - za) / len : 0.0;  // window depth per pixel along the line
  for (int k = 0; k < 4; ++k) {
    bool at_b = k >= 2;
    float side = (k & 1) == 0 ? -1.0 : 1.0;
    vec2 px = at_b ? sb + dir * cap : sa - dir * cap;
    px += nrm * (side * h);
    vec4 e = at_b ? b : a;
    float z = at_b ? zb + dz * cap : za - dz * cap;
    pos[k] = rsFromPixels(px, z * e.w, e.w);
    for (int i = 0; i < 6; ++i) clip[6 * k + i] = at_b ? cb[i] : ca[i];
    quad[k] = vec4(side * h, at_b ? len + cap : -cap, len, 0.5 * width);
  }
  return true;
}

void main() {
  uint e = rs_v_edge[0];
  uint eflags = RS_EDGE_DRAWN;
  float px_scale = rsPixelScale();
  float w = rsProgramLineWidth(rs_v_batch[0]);
#ifdef RS_SOURCE_EDGES
  if (!rsEdgeSelected(e)) return;
  eflags = rsEdgeFlags(e);
  if ((rs_pass.flags & 1u) != 0u && rsSilhouetteGpu(e)) eflags |= RS_EDGE_SILHOUETTE;
  w = line_width * px_scale;
#ifdef crease_width
  if ((eflags & (RS_EDGE_SILHOUETTE | RS_EDGE_BOUNDARY)) == 0u) w = crease_width * px_scale;
#endif
#endif
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  float ca[6], cb[6];
  for (int i = 0; i < 6; ++i) {
    ca[i] = gl_in[0].gl_ClipDistance[i];
    cb[i] = gl_in[1].gl_ClipDistance[i];
  }
  // The edge's length on screen, before jitter (huge when an end is behind the eye).
  float len_px = a.w > 0.0 && b.w > 0.0 ? length(rsToPixels(b) - rsToPixels(a)) : 1e6;
#ifdef jitter
  {
    uint inst = rs_v_instance[0] * 0x85ebca6bu + 0x27d4eb2fu;
    uint la = e, lb = e + 0x51ed27u;
#ifdef RS_SOURCE_EDGES
    la = rs_vertices[rs_edges[e].info.x].info.z;
    lb = rs_vertices[rs_edges[e].info.y].info.z;
#endif
    float j = jitter * px_scale;
    vec2 ja = inkOffset(rsHash(la * 0x9e3779b9u + inst)) * j;
    vec2 jb = inkOffset(rsHash(lb * 0x9e3779b9u + inst)) * j;
#ifdef jitter_break
    // The per-edge part, at most a sixth of the edge's length: long edges
    // break apart, the short edges of a tessellated curve stay joined.
    uint ke = rsHash(e * 0x632be5abu + inst);
    float jbrk = min(jitter_break * j, len_px / 6.0);
    ja = ja * (1.0 - jitter_break) + inkOffset(ke) * jbrk;
    jb = jb * (1.0 - jitter_break) + inkOffset(ke + 1u) * jbrk;
#endif
    a.xy += ja * rs.target.zw * 2.0 * a.w;
    b.xy += jb * rs.target.zw * 2.0 * b.w;
  }
#endif
  vec4 pos[4], quad[4];
  float clip[24];
  // Extension past the ends, at most a quarter of the edge's length (no
  // overshooting hairs along a tessellated curve).
  float ext = min(line_extend * px_scale, 0.25 * len_px);
  if (!inkLineQuad(a, b, ca, cb, w, ext, pos, clip, quad)) return;
  for (int k = 0; k < 4; ++k) {
    gl_Position = pos[k];
    for (int i = 0; i < 6; ++i) gl_ClipDistance[i] = clip[6 * k + i];
    rs_line = quad[k];
    rs_line_extend = vec2(ext, 0.0);
    int end = k >> 1;
    rs_eye = rs_v_eye[end];
    rs_color = rs_v_color[end];
    rs_edge = e;
    rs_batch = rs_v_batch[0];
    rs_instance = rs_v_instance[0];
    rs_edge_flags = eflags;
    EmitVertex();
  }
  EndPrimitive();
}
