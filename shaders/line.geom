#version 450
#extension GL_GOOGLE_include_directive : require
// Expands each line to a screen-space quad of constant pixel width with round
// anti-aliased ends, clipped against the near plane. Edge passes first keep
// only the edges the pass draws (rsEdgeSelected: the CPU's flags, or the
// GPU's own silhouette test from the two face normals).
//
// Params it reads when the style declares them, in pixels of the program's
// window (scaled to the image): line_width (else the program's glLineWidth),
// line_extend (pixels past each end), jitter (pixels of random offset per
// end and per repeat, in screen space: sketchy strokes).
#include "restyle.glsl"
#include "line.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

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
  uint e = rs_v_edge[0];
  uint flags = RS_EDGE_DRAWN;
#ifdef RS_SOURCE_EDGES
  if (!rsEdgeSelected(e)) return;
  flags = rsEdgeFlags(e);
  if ((rs_pass.flags & 1u) != 0u && rsSilhouetteGpu(e)) flags |= RS_EDGE_SILHOUETTE;
#endif
  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;
  float ca[6], cb[6];
  for (int i = 0; i < 6; ++i) {
    ca[i] = gl_in[0].gl_ClipDistance[i];
    cb[i] = gl_in[1].gl_ClipDistance[i];
  }
#ifdef jitter
  // Offsets in pixels, the same for an edge's end in every frame.
  uint seed = rsHash(e * 0x9e3779b9u + rs_v_instance[0] * 0x85ebca6bu);
  vec2 ja = (vec2(rsHash01(seed), rsHash01(seed + 1u)) - 0.5) * 2.0 * jitter * rsPixelScale();
  vec2 jb = (vec2(rsHash01(seed + 2u), rsHash01(seed + 3u)) - 0.5) * 2.0 * jitter * rsPixelScale();
  a.xy += ja * rs.target.zw * 2.0 * a.w;
  b.xy += jb * rs.target.zw * 2.0 * b.w;
#endif
  vec4 pos[4], line[4];
  float clip[24];
  if (!rsLineQuad(a, b, ca, cb, RS_LINE_WIDTH, RS_LINE_EXTEND, pos, clip, line)) return;
  for (int k = 0; k < 4; ++k) {
    gl_Position = pos[k];
    for (int i = 0; i < 6; ++i) gl_ClipDistance[i] = clip[6 * k + i];
    rs_line = line[k];
    rs_line_extend = vec2(RS_LINE_EXTEND, 0.0);
    int end = k >> 1;
    rs_eye = rs_v_eye[end];
    rs_color = rs_v_color[end];
    rs_edge = e;
    rs_batch = rs_v_batch[0];
    rs_instance = rs_v_instance[0];
    rs_edge_flags = flags;
    EmitVertex();
  }
  EndPrimitive();
}
