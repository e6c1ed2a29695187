// The GPU-ready Frame buffers: one layout, included by C++ (scene/gpu.h) and
// by GLSL (#include "frame_layout.h" with GL_GOOGLE_include_directive).
// std430 rules: every struct is a multiple of 16 bytes, vec4 members first.
//
//   vertices   RsVertex[]   one per Frame vertex
//   triangles  uint[3 * n]  vertex indices, the program's winding
//   edges      RsEdge[]     one per Frame edge: end vertices, the two faces'
//                           unit eye-space normals (so a geometry shader can
//                           find silhouettes per view) and the flags
//   lines      uint[2 * n]  the program's segments; points: uint[n]
//   batches    RsBatch[]    matrices, viewport and depth range per batch
#ifndef RESTYLE_FRAME_LAYOUT_H
#define RESTYLE_FRAME_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
namespace restyle::gpu {
struct vec4 { float x, y, z, w; };
struct uvec4 { uint32_t x, y, z, w; };
struct mat4 { float m[16]; };
using uint = uint32_t;
#endif

// Edge flag bits (as scene::EdgeFlag).
#define RS_EDGE_BOUNDARY 1u
#define RS_EDGE_NONMANIFOLD 2u
#define RS_EDGE_SILHOUETTE 4u
#define RS_EDGE_CREASE 8u
#define RS_EDGE_DRAWN 16u
// RsEdge.info.w: the edge has two faces whose normals are in n0 and n1
// (with n1 oriented consistently with n0 across the edge).
#define RS_EDGE_TWO_FACES 32u

struct RsVertex {
  vec4 position;  // eye space, w = 1
  vec4 normal;    // xyz: unit eye-space normal (the program's, else smooth/face); w: 1 when given by the program
  vec4 color;     // RGBA; (1, 1, 1, 1) when the program gave none
  vec4 texcoord;  // unit 0
  uvec4 info;     // x: batch, y: object, z: location, w: 0
};

struct RsEdge {
  vec4 n0;    // xyz: first face's unit eye-space normal
  vec4 n1;    // xyz: second face's, oriented consistently with the first
  uvec4 info; // x, y: end vertices; z: first face (or 0xffffffff); w: flags (RS_EDGE_*)
};

struct RsBatch {
  mat4 modelview;
  mat4 projection;
  vec4 viewport;     // x, y, width, height
  vec4 depth_range;  // near, far, 0, 0
  uvec4 info;        // x: state index, y: object, z: primitive (0 points, 1 lines, 2 triangles), w: 0
};

#ifdef __cplusplus
static_assert(sizeof(RsVertex) == 80 && sizeof(RsEdge) == 48 && sizeof(RsBatch) == 176, "std430 layout");
}  // namespace restyle::gpu
#endif
#endif
