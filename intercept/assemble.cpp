#include "intercept/assemble.h"

namespace restyle::intercept {

bool isPrimitiveMode(uint32_t mode) { return mode <= kGlPolygon; }

scene::Primitive primitiveOf(uint32_t mode) {
  if (mode == kGlPoints) return scene::Primitive::Points;
  if (mode <= kGlLineStrip) return scene::Primitive::Lines;
  return scene::Primitive::Triangles;
}

uint32_t decompose(uint32_t mode, uint32_t n, std::vector<uint32_t>& out) {
  const size_t before = out.size();
  auto tri = [&out](uint32_t a, uint32_t b, uint32_t c) { out.insert(out.end(), {a, b, c}); };
  auto seg = [&out](uint32_t a, uint32_t b) { out.insert(out.end(), {a, b}); };
  switch (mode) {
    case kGlPoints:
      for (uint32_t i = 0; i < n; ++i) out.push_back(i);
      break;
    case kGlLines:
      for (uint32_t i = 0; i + 1 < n; i += 2) seg(i, i + 1);
      break;
    case kGlLineStrip:
      for (uint32_t i = 0; i + 1 < n; ++i) seg(i, i + 1);
      break;
    case kGlLineLoop:
      if (n >= 2) {
        for (uint32_t i = 0; i + 1 < n; ++i) seg(i, i + 1);
        seg(n - 1, 0);
      }
      break;
    case kGlTriangles:
      for (uint32_t i = 0; i + 2 < n; i += 3) tri(i, i + 1, i + 2);
      break;
    case kGlTriangleStrip:
      // Odd triangles swap their first two vertices so every triangle keeps
      // the strip's winding, and the last vertex stays the provoking one.
      for (uint32_t i = 0; i + 2 < n; ++i) {
        if (i & 1) tri(i + 1, i, i + 2);
        else tri(i, i + 1, i + 2);
      }
      break;
    case kGlTriangleFan:
    case kGlPolygon:
      for (uint32_t i = 1; i + 1 < n; ++i) tri(0, i, i + 1);
      break;
    case kGlQuads:
      for (uint32_t i = 0; i + 3 < n; i += 4) {
        tri(i, i + 1, i + 2);
        tri(i, i + 2, i + 3);
      }
      break;
    case kGlQuadStrip:
      for (uint32_t i = 0; i + 3 < n; i += 2) {
        tri(i, i + 1, i + 3);
        tri(i, i + 3, i + 2);
      }
      break;
    default:
      break;
  }
  return uint32_t(out.size() - before);
}

}  // namespace restyle::intercept
