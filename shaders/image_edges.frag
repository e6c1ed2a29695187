#version 450
#extension GL_GOOGLE_include_directive : require
// Image-space edges from depth and normal discontinuities, as
// post-processing edge shaders (ReShade's outline effects, the
// "Sobel on the depth and normal buffers" of deferred renderers) find them,
// on the G-buffer a pass with target = "gbuffer" drew (gbuffer.frag). A
// fullscreen pass.
//
// A pixel is an edge pixel when, against one of its four neighbours at
// `edge_width` pixels (a cross of forward and backward differences):
// - depth: the neighbour is background, or farther by more than
//   depth_threshold times this pixel's depth (relative, so the test is the
//   same near and far);
// - normal: the neighbour is the next pixel to the right or the next row
//   down and the normals differ by more than normal_threshold degrees (one
//   side only, so a crease is as wide as a silhouette).
// The depth test marks only the nearer side of a jump, so a silhouette line
// lies on the object, like the mesh-edge silhouettes, and is edge_width
// pixels wide rather than twice that.
//
// Params (all optional): edge_width (pixels of the program's window,
// default 1), depth_threshold (default 0.05), normal_threshold (degrees,
// default 30), ink (colour, default black).
#include "restyle.glsl"

layout(location = 0) in vec2 rs_uv;
layout(location = 0) out vec4 out_color;

#ifndef edge_width
#define edge_width 1.0
#endif
#ifndef depth_threshold
#define depth_threshold 0.05
#endif
#ifndef normal_threshold
#define normal_threshold 30.0
#endif

vec4 rsGBufferAt(ivec2 p) {
  ivec2 size = textureSize(rsGBuffer, 0);
  if (any(lessThan(p, ivec2(0))) || any(greaterThanEqual(p, size))) return vec4(0.0);
  return texelFetch(rsGBuffer, p, 0);
}

void main() {
  // The G-buffer was drawn with the same flipped viewport as the image, so
  // its rows are the image's rows: fetch at the fragment's own pixel.
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 c = rsGBufferAt(p);
  if (c.w <= 0.0) discard;  // background: nothing to outline here
  int r = max(1, int(round(edge_width * rsPixelScale())));
  float cos_limit = cos(radians(normal_threshold));
  const ivec2 dirs[4] = ivec2[4](ivec2(1, 0), ivec2(0, 1), ivec2(-1, 0), ivec2(0, -1));
  bool edge = false;
  for (int i = 0; i < 4 && !edge; ++i) {
    vec4 q = rsGBufferAt(p + dirs[i] * r);
    if (q.w <= 0.0 || q.w - c.w > depth_threshold * c.w) edge = true;
    else if (i < 2 && abs(q.w - c.w) <= depth_threshold * c.w && dot(q.xyz, c.xyz) < cos_limit) edge = true;
  }
  if (!edge) discard;
#ifdef ink
  out_color = ink;
#else
  out_color = vec4(0.0, 0.0, 0.0, 1.0);
#endif
}
