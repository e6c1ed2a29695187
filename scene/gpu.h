// GPU-ready buffers from a Frame (layout: shaders/frame_layout.h, shared with
// the GLSL side). Plain arrays to upload as they are.
#pragma once

#include <vector>

#include "scene/frame.h"
#include "shaders/frame_layout.h"

namespace restyle::scene {

struct GpuBuffers {
  std::vector<gpu::RsVertex> vertices;
  std::vector<uint32_t> triangles;  // 3 per non-degenerate triangle
  std::vector<gpu::RsEdge> edges;
  std::vector<uint32_t> lines, points;
  std::vector<gpu::RsBatch> batches;
  std::vector<gpu::RsState> states;  // one per Stream state

  // Scratch kept between frames, so a steady scene allocates nothing.
  std::vector<uint32_t> scratch_corner, scratch_object_of_batch, scratch_vertex_at;
};

// The fixed-function state as the GPU reads it.
gpu::RsState gpuStateOf(const RenderState& state);

// Fills out from a Frame built from stream. Uses what the Frame computed:
// edges only when it has them, normals in the order program's > smooth >
// face. Triangles of flat-shaded batches start at GL's provoking vertex (the
// last), which is Vulkan's (the first). Reuses out's memory.
void buildGpuBuffers(const Stream& stream, const Frame& frame, GpuBuffers& out);

}  // namespace restyle::scene
