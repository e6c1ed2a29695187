#version 450
// Compiles shaders/frame_layout.h as GLSL and uses every buffer the way a
// style's passes will, so the shared header stays valid on both sides.
#extension GL_GOOGLE_include_directive : require
#include "frame_layout.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Vertices { RsVertex vertices[]; };
layout(std430, binding = 1) readonly buffer Edges { RsEdge edges[]; };
layout(std430, binding = 2) readonly buffer Batches { RsBatch batches[]; };
layout(std430, binding = 3) writeonly buffer Flags { uint silhouette[]; };

void main() {
  uint e = gl_GlobalInvocationID.x;
  if (e >= edges.length()) return;
  RsEdge edge = edges[e];
  RsVertex a = vertices[edge.info.x];
  vec3 view = -a.position.xyz;  // perspective: the eye at the origin
  bool two = (edge.info.w & RS_EDGE_TWO_FACES) != 0u;
  float s0 = dot(edge.n0.xyz, view), s1 = dot(edge.n1.xyz, view);
  mat4 mv = batches[a.info.x].modelview;
  silhouette[e] = (two && s0 * s1 < 0.0 && mv[3][3] != 0.0) ? 1u : 0u;
}
