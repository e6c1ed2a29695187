// Draws captured after their vertex stage (intercept/glsl/capture.h), handed
// to the mirror as eye-space positions with the program's own elements.
#include "intercept/assemble.h"
#include "intercept/mirror.h"

namespace restyle::intercept {

void Context::drawCaptured(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo,
                           const float* vertices, uint32_t nvertices, uint32_t attribs,
                           const std::array<float, 16>& projection, scene::EyeSpace eye_space, bool has_restart,
                           uint32_t restart) {
  if (!isPrimitiveMode(mode) || nvertices == 0 || (attribs & ~scene::kAttribAllMask)) return;
  for (uint32_t i = 0; i < count; ++i)
    if ((!has_restart || elements[i] != restart) && (elements[i] < lo || elements[i] - lo >= nvertices)) return;
  // Each run between restarts decomposes on its own, into local indices.
  std::vector<uint32_t>& out = scratch_indices_;
  std::vector<uint32_t>& run = scratch_remap_;
  out.clear();
  for (uint32_t start = 0; start < count;) {
    uint32_t end = start;
    while (end < count && !(has_restart && elements[end] == restart)) ++end;
    run.clear();
    const uint32_t n = decompose(mode, end - start, run);
    for (uint32_t k = 0; k < n; ++k) out.push_back(elements[start + run[k]] - lo);
    start = end + 1;
  }
  if (out.empty()) return;
  scene::Transform t;
  for (int i = 0; i < 16; ++i) t.modelview[i] = (i % 5 == 0) ? 1.0f : 0.0f;
  t.projection = projection;
  t.viewport = viewport_;
  t.depth_range = depth_range_;
  captured_transform_ = &t;
  captured_eye_space_ = eye_space;
  emit(primitiveOf(mode), attribs, vertices, nvertices, out.data(), uint32_t(out.size()),
       {scene::SourceKind::ClientArray, 0, 0});
  captured_transform_ = nullptr;
  captured_eye_space_ = scene::EyeSpace::FixedFunction;
}

}  // namespace restyle::intercept
