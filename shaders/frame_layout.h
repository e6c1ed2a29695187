// The GPU-ready Frame buffers: one layout, included by C++ (scene/gpu.h) and
// by GLSL (#include "frame_layout.h" with GL_GOOGLE_include_directive).
// std430 rules: every struct is a multiple of 16 bytes, vec4 members first.
//
// Two kinds of data. The geometry (vertices, triangles, edges, lines,
// points) is in each batch's object space: it stays the same while only the
// matrices change, so it is uploaded once and stays resident. The view
// (batches with their matrices, states, edge flags, globals) goes up every
// frame; shaders/restyle.glsl's rsVertex / rsEdge put the two together.
//
//   vertices   RsVertex[]   one per Frame vertex, object space
//   triangles  uint[3 * n]  vertex indices, the program's winding
//   edges      RsEdge[]     one per Frame edge: end vertices, the two faces'
//                           unit object-space normals (so a geometry shader
//                           can find silhouettes per view) and their batches
//   edge_flags uint[n / 4]  per edge, this frame's flags (RS_EDGE_*), a byte
//                           each, four to a uint (edge e: byte e % 4 of e / 4)
//   lines      uint[2 * n]  the program's segments; points: uint[n]
//   batches    RsBatch[]    matrices, viewport and depth range per batch
//   states     RsState[]    the fixed-function state per Stream state: lights,
//                           materials, enables (for passthrough and styles
//                           that follow the program's own lighting)
//   globals    RsGlobals    one per frame: target and window size, the key
//                           light, time (a uniform block)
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
  vec4 position;  // its batch's object space (homogeneous): RsBatch.to_eye takes it to eye space
  vec4 normal;    // xyz: normal in object space (RsBatch.normal_to_eye takes it to the unit eye-space
                  // normal: the program's, else smooth/face); w: 1 when given by the program
  vec4 color;     // RGBA; (1, 1, 1, 1) when the program gave none
  vec4 texcoord;  // of the batch's texture unit (scene::stateTextureUnit), else unit 0
  uvec4 info;     // x: batch, y: object, z: location, w: 0
};

struct RsEdge {
  vec4 n0;       // xyz: first face's normal, object space of batch faces.x
  vec4 n1;       // xyz: second face's (batch faces.y), oriented consistently with the first
  uvec4 info;    // x, y: end vertices; z: first face (or 0xffffffff); w: flags when the geometry
                 // was built (this frame's are in edge_flags)
  uvec4 faces;   // x, y: the batches of the first and second face; z, w: 0
};

struct RsBatch {
  mat4 modelview;
  mat4 projection;
  mat4 to_eye;         // object space as the vertex buffer holds it -> eye space: the modelview, or
                       // the identity where the modelview is singular (its vertices are in eye space)
  mat4 normal_to_eye;  // upper 3x3: object-space normals -> eye space (inverse transpose of to_eye)
  vec4 viewport;     // x, y, width, height
  vec4 depth_range;  // near, far, 0, 0
  uvec4 info;        // x: state index, y: object, z: primitive (0 points, 1 lines, 2 triangles),
                     // w: the object's stable id folded to 32 bits (0 without objects)
};

// RsState.flags.x bits (as scene::Enable) and RsState.flags.z bits.
#define RS_ENABLE_LIGHTING 1u
#define RS_ENABLE_COLOR_MATERIAL 2u
#define RS_ENABLE_CULL_FACE 4u
#define RS_ENABLE_DEPTH_TEST 8u
#define RS_ENABLE_BLEND 16u
#define RS_STATE_FLAT 1u         // glShadeModel(GL_FLAT)
#define RS_STATE_TWO_SIDE 2u     // GL_LIGHT_MODEL_TWO_SIDE
#define RS_STATE_LOCAL_VIEWER 4u // GL_LIGHT_MODEL_LOCAL_VIEWER
#define RS_STATE_FRONT_CW 8u     // glFrontFace(GL_CW)
#define RS_STATE_CULL_FRONT 16u  // glCullFace(GL_FRONT or GL_FRONT_AND_BACK)
#define RS_STATE_CULL_BACK 32u   // glCullFace(GL_BACK or GL_FRONT_AND_BACK)
// RsState.color_material.x: which material colours follow the vertex colour.
#define RS_CM_AMBIENT 1u
#define RS_CM_DIFFUSE 2u
#define RS_CM_SPECULAR 4u
#define RS_CM_EMISSION 8u
#define RS_CM_FRONT 16u
#define RS_CM_BACK 32u

struct RsLight {
  vec4 ambient;
  vec4 diffuse;
  vec4 specular;
  vec4 position;     // eye space (w = 0: directional)
  vec4 spot;         // xyz: eye-space direction; w: cos(cutoff), -2 when no spot (cutoff 180)
  vec4 attenuation;  // constant, linear, quadratic, spot exponent
};

struct RsMaterial {
  vec4 ambient;
  vec4 diffuse;
  vec4 specular;
  vec4 emission;
  vec4 shininess;  // x
};

// RsState.texture.y: the texture unit's environment; .z: the texture's base format.
#define RS_ENV_MODULATE 0u
#define RS_ENV_REPLACE 1u
#define RS_ENV_DECAL 2u
#define RS_ENV_BLEND 3u
#define RS_ENV_ADD 4u
#define RS_BASE_RGBA 0u
#define RS_BASE_RGB 1u
#define RS_BASE_ALPHA 2u
#define RS_BASE_LUMINANCE 3u
#define RS_BASE_LUMINANCE_ALPHA 4u
#define RS_BASE_INTENSITY 5u

struct RsState {
  uvec4 flags;               // x: RS_ENABLE_* bits, y: enabled lights (bit i), z: RS_STATE_* bits,
                             // w: bit 0 glDepthMask, bits 1-2 the blending (0 none, 1 alpha, 2 add, 3 multiply)
  uvec4 color_material;      // x: RS_CM_* bits (0 when colour material is off)
  vec4 light_model_ambient;
  vec4 sizes;                // x: glLineWidth, y: glPointSize (GL window pixels)
  uvec4 texture;             // x: 1 + the state's texture's index in Stream::textures (0: none), y: RS_ENV_*, z: RS_BASE_*,
                             // w: the alpha test (0..7: GL_NEVER..GL_ALWAYS; 7 when it is off)
  vec4 texture_env_color;    // GL_TEXTURE_ENV_COLOR (GL_BLEND)
  vec4 alpha_ref;            // x: the alpha test's reference value
  RsMaterial material[2];    // front, back
  RsLight lights[8];
};

struct RsGlobals {
  vec4 target;     // width, height, 1 / width, 1 / height of the image drawn
  vec4 window;     // width, height of the program's window (GL window coordinates), 0, 0
  vec4 light;      // xyz: unit eye-space direction toward the key light; w: 1 when it is the program's
  vec4 time;       // seconds since start, frame number, 0, 0
};

#ifdef __cplusplus
static_assert(sizeof(RsLight) == 96 && sizeof(RsMaterial) == 80 && sizeof(RsState) == 1040, "std430 layout");
static_assert(sizeof(RsGlobals) == 64, "std140 layout");
static_assert(sizeof(RsVertex) == 80 && sizeof(RsEdge) == 64 && sizeof(RsBatch) == 304, "std430 layout");
}  // namespace restyle::gpu
#endif
#endif
