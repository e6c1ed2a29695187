// Primitive decomposition: GL's primitive modes split at the source into
// points, line segments and triangles, with the winding GL gives them.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/stream.h"

namespace restyle::intercept {

// GL primitive modes (values as in GL).
enum : uint32_t {
  kGlPoints = 0x0000, kGlLines = 0x0001, kGlLineLoop = 0x0002, kGlLineStrip = 0x0003,
  kGlTriangles = 0x0004, kGlTriangleStrip = 0x0005, kGlTriangleFan = 0x0006,
  kGlQuads = 0x0007, kGlQuadStrip = 0x0008, kGlPolygon = 0x0009,
};

// True for the ten GL 1.x modes above.
bool isPrimitiveMode(uint32_t mode);

// The kind a mode decomposes into. mode must satisfy isPrimitiveMode.
scene::Primitive primitiveOf(uint32_t mode);

// Appends to out the vertex positions 0..count-1 of one glBegin/glEnd block
// (or one glDrawArrays run) of this mode, 1/2/3 per point/segment/triangle:
//   strips alternate (odd triangles are (i+1, i, i+2), keeping GL's winding),
//   line loops close, fans, quads, quad strips and polygons fan out
//   (quad i of a strip is 2i, 2i+1, 2i+3, 2i+2), incomplete primitives are
//   dropped as GL drops them. Returns the number of indices appended.
// mode must satisfy isPrimitiveMode; count may be 0.
uint32_t decompose(uint32_t mode, uint32_t count, std::vector<uint32_t>& out);

}  // namespace restyle::intercept
