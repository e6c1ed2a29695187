// Draws captured after their vertex stage (intercept/glsl/capture.h), handed
// to the mirror as eye-space positions with the program's own elements.
#include <cstring>

#include "intercept/assemble.h"
#include "intercept/layer.h"
#include "intercept/mirror.h"

namespace restyle::intercept {

namespace {

// Appends the draw's primitives as local vertex numbers (element - lo) to
// out; false (out as it was) when an element lies outside lo .. lo + n - 1.
// Each run between restarts decomposes on its own.
bool localElements(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo, uint32_t n, bool has_restart,
                   uint32_t restart, scene::UninitVector<uint32_t>& out, std::vector<uint32_t>& run) {
  const size_t first = out.size();
  if (mode == kGlTriangles) {
    // The common case, in one pass; a restart (or a bad element) found
    // takes the general way.
    out.resize(first + (count - count % 3));
    uint32_t* to = out.data() + first;
    uint32_t bad = 0;
    for (size_t i = 0, k = out.size() - first; i < k; ++i) {
      const uint32_t v = elements[i] - lo;
      bad |= v >= n;
      to[i] = v;
    }
    for (uint32_t i = count - count % 3; i < count; ++i) bad |= elements[i] - lo >= n;
    if (!bad) return true;
    out.resize(first);
  }
  for (uint32_t i = 0; i < count; ++i)
    if ((!has_restart || elements[i] != restart) && elements[i] - lo >= n) return false;
  for (uint32_t start = 0; start < count;) {
    uint32_t end = start;
    while (end < count && !(has_restart && elements[end] == restart)) ++end;
    run.clear();
    const uint32_t k = decompose(mode, end - start, run);
    const size_t at = out.size();
    out.resize(at + k);
    for (uint32_t j = 0; j < k; ++j) out[at + j] = elements[start + run[j]] - lo;
    start = end + 1;
  }
  return true;
}

}  // namespace

void Context::drawCaptured(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo,
                           const float* vertices, uint32_t nvertices, uint32_t attribs,
                           const std::array<float, 16>& projection, scene::EyeSpace eye_space, bool has_restart,
                           uint32_t restart, scene::Source source) {
  const size_t floats = size_t(nvertices) * scene::layoutOf(attribs & scene::kAttribAllMask).stride;
  drawCaptured(
      mode, elements, count, lo, nvertices, attribs,
      [&](float* out) { std::memcpy(out, vertices, floats * sizeof(float)); }, projection, eye_space, has_restart,
      restart, source);
}

bool Context::drawCaptured(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo, uint32_t nvertices,
                           uint32_t attribs, const VertexWriter& write, const std::array<float, 16>& projection,
                           scene::EyeSpace eye_space, bool has_restart, uint32_t restart, scene::Source source,
                           bool later) {
  if (!isPrimitiveMode(mode) || nvertices == 0 || (attribs & ~scene::kAttribAllMask)) return false;
  // The local elements go straight to the end of the Stream's indices,
  // where emitSpace takes them.
  scene::UninitVector<uint32_t>& out = stream_.indices;
  const size_t first = out.size();
  if (!recording() ||
      !localElements(mode, elements, count, lo, nvertices, has_restart, restart, out, scratch_remap_) ||
      out.size() == first) {
    out.resize(first);
    return false;
  }
  scene::Transform t;
  for (int i = 0; i < 16; ++i) t.modelview[i] = (i % 5 == 0) ? 1.0f : 0.0f;
  t.projection = projection;
  t.viewport = viewport_;
  t.depth_range = depth_range_;
  captured_transform_ = &t;
  captured_eye_space_ = eye_space;
  captured_later_ = later;
  float* at = emitSpace(primitiveOf(mode), attribs, nvertices, nullptr, uint32_t(out.size() - first), source);
  if (at) write(at);
  else out.resize(first);
  captured_transform_ = nullptr;
  captured_later_ = false;
  captured_eye_space_ = scene::EyeSpace::FixedFunction;
  return at != nullptr;
}

float* Context::batchVertices(uint32_t batch) {
  if (batch >= stream_.batches.size()) return nullptr;
  return stream_.data.data() + stream_.batches[batch].data_offset;
}

void Context::setBatchEyeSpace(uint32_t batch, const std::array<float, 16>& projection, scene::EyeSpace eye_space) {
  if (batch >= stream_.batches.size()) return;
  scene::Batch& b = stream_.batches[batch];
  b.eye_space = eye_space;
  if (b.transform < stream_.transforms.size()) stream_.transforms[b.transform].projection = projection;
}

}  // namespace restyle::intercept
