// Eye space for geometry captured after a vertex shader (capture.h): the
// clip-space positions GL computed, and the projection that takes eye space
// there. No GL calls: plain arithmetic, tested on its own.
//
// The projection is looked for among the program's mat4 uniforms (a
// perspective matrix has m[3] = m[7] = 0, m[11] = -1 and m[15] = 0 in GL's
// column-major order; an orthographic one m[3] = m[7] = m[11] = 0 and
// m[15] = 1) and is taken only when it explains the captured positions:
// every sampled clip position, taken back through its inverse, must land at
// an eye-space point with w = 1, as clip = P * (modelview * vertex) gives
// for any affine modelview. That checks the depth rows (near and far, a
// matrix that is no projection, a light's projection for a shadow map with
// other planes); the horizontal and vertical scale cannot be checked from
// clip positions alone, and are taken from the uniform. Where none does (a program that uploads only
// the product of its matrices), near and far come from the linear relation
// of clip z and w (z_clip = -A w_clip + B for a perspective projection), and
// the field of view is assumed: the screen positions stay exact (P * eye is
// the captured clip position), only angles in eye space depend on the
// assumption.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "scene/stream.h"

namespace restyle::intercept::glsl {

using Mat4 = std::array<float, 16>;  // column-major, as GL

// way: Uniform (one of the program's mat4 uniforms), Fit (near and far
// fitted, the field of view assumed), or Clip (neither: eye space is clip
// space, the identity projection).
struct Camera {
  Mat4 projection{};
  scene::EyeSpace way = scene::EyeSpace::Clip;
};

// Chooses the projection for n clip positions (x y z w each, 4 floats apart
// by stride floats) among candidates, else fits one for the viewport's
// aspect (width / height) and fov_degrees (vertical). The fit looks at up
// to 16384 positions spread over the draw.
Camera findCamera(const std::vector<Mat4>& candidates, const float* clip, uint32_t n, uint32_t stride, float aspect,
                  float fov_degrees);

// Whether p has an inverse (toEye needs one).
bool invertible(const Mat4& p);

// Whether p explains the clip positions (the test findCamera applies).
bool explains(const Mat4& p, const float* clip, uint32_t n, uint32_t stride);

// eye = P^-1 * clip for each position, written as x y z 1 (4 floats apart
// by stride floats, in place). False (nothing written) when P is singular.
bool toEye(const Mat4& p, float* clip, uint32_t n, uint32_t stride);
// The same, written to eye (x y z 1, eye_stride floats apart) instead.
bool toEye(const Mat4& p, const float* clip, uint32_t n, uint32_t stride, float* eye, uint32_t eye_stride);

}  // namespace restyle::intercept::glsl
