// GPU-ready buffers from a Frame (layout: shaders/frame_layout.h, shared with
// the GLSL side). Plain arrays to upload as they are.
#pragma once

#include <array>
#include <vector>

#include "scene/frame.h"
#include "shaders/frame_layout.h"

namespace restyle::scene {

// A run of triangles (or points) of one program texture (RsState.texture.x)
// and one depth and blend state, in the program's order: first index,
// index count, slot, state (bit 0 depth writes, bits 1-2 the blending as in
// RsState.flags.w, bit 3 the depth test) and depth layer (Batch::layer: a
// run of a later layer starts on a cleared depth buffer). A pass that
// follows the program (program_textures) draws each run with its texture's
// set bound (one texture a draw: lavapipe cannot index sampler arrays per
// fragment), its blending and depth state.
struct ProgramRun {
  uint32_t first = 0, count = 0, slot = 0, state = 9;
  uint32_t layer = 0;
};

struct GpuBuffers {
  // The geometry, in each batch's object space: rebuilt only when the
  // Frame's topology changed (Frame::topology_stamp, else the content
  // signature and a fingerprint of the topology arrays) or the shading that
  // orders flat triangles did, so a renderer keeps it resident while only
  // the matrices move (geometry_version says when it must upload again).
  std::vector<gpu::RsVertex> vertices;
  std::vector<uint32_t> triangles;  // 3 per non-degenerate triangle
  std::vector<gpu::RsEdge> edges;
  std::vector<uint32_t> lines, points;
  // New (unique in the process) each time the arrays above are rebuilt.
  uint64_t geometry_version = 0;
  bool geometry_rebuilt = false;  // the last buildGpuBuffers rebuilt them

  // The view, rebuilt every frame.
  // Per edge: Edge::flags | RS_EDGE_TWO_FACES, one byte each (the shaders
  // read four to a uint): a quarter of the bytes to upload per frame.
  std::vector<uint8_t> edge_flags;
  std::vector<gpu::RsBatch> batches;
  std::vector<gpu::RsState> states;  // one per Stream state

  // false: rebuild the geometry every frame (new geometry_version each
  // time), as before it was kept; for measuring what keeping it saves.
  bool keep_geometry = true;

  // What the geometry was built from.
  uint64_t built_topology = 0, built_shading = 0, built_content = 0, built_fingerprint = 0;
  uint32_t built_computed = 0;
  bool view_dependent = false;  // some batch's modelview is singular: its vertices are in eye space
  // Scratch kept between frames, so a steady scene allocates nothing.
  std::vector<uint32_t> scratch_corner, scratch_object_of_batch, scratch_vertex_at;
  std::vector<std::array<double, 16>> scratch_to_object;  // per Stream transform
  std::vector<uint8_t> scratch_singular;                   // per Stream transform
};

// The fixed-function state as the GPU reads it (without its texture's slot
// and base format, which come from the Stream: textureSlot).
gpu::RsState gpuStateOf(const RenderState& state);
// The slot of the state's texture: 1 + its index in s.textures, or 0 (none).
uint32_t textureSlot(const Stream& s, const RenderState& state);
// runs: indices (per to a primitive, of g.vertices) in runs of one texture
// slot, state and depth layer each (ProgramRun), from g's batches and
// states and s's batches. The renderer makes them for styles that follow the program.
void programRuns(const std::vector<uint32_t>& indices, uint32_t per, const Stream& s, const GpuBuffers& g,
                 std::vector<ProgramRun>& runs);
// RS_BASE_* of a GL base internal format.
uint32_t textureBaseCode(uint32_t base_format);

// Fills out from a Frame built from stream. Uses what the Frame computed:
// edges only when it has them, normals in the order program's > smooth >
// face. Triangles of flat-shaded batches start at GL's provoking vertex (the
// last), which is Vulkan's (the first). Reuses out's memory; keeps out's
// geometry when the Frame kept its topology since out was last filled from
// it (then only the view is rebuilt).
//
// Positions and normals go to object space with the inverse of each
// batch's modelview (in double precision, from the Frame's eye-space
// values), so the eye-space values the shaders get back equal the Frame's
// up to float rounding. Fallback (smooth or face) normals are mapped with
// the frame they were computed in and then follow the matrices: exact for
// rotations, translations and uniform scales, which is what a program
// moving a mesh it does not rebuild uses.
void buildGpuBuffers(const Stream& stream, const Frame& frame, GpuBuffers& out);

}  // namespace restyle::scene
