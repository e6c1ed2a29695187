#include "intercept/glsl/camera.h"

#include <algorithm>
#include <cmath>

namespace restyle::intercept::glsl {

namespace {

using D4 = std::array<double, 16>;

constexpr uint32_t kFitSamples = 16384;  // positions the near/far fit looks at

// The inverse of a 4x4 matrix (cofactors), false when singular.
bool invert(const Mat4& m, D4& out) {
  D4 a;
  for (int i = 0; i < 16; ++i) a[i] = m[i];
  D4 inv;
  inv[0] = a[5] * a[10] * a[15] - a[5] * a[11] * a[14] - a[9] * a[6] * a[15] + a[9] * a[7] * a[14] +
           a[13] * a[6] * a[11] - a[13] * a[7] * a[10];
  inv[4] = -a[4] * a[10] * a[15] + a[4] * a[11] * a[14] + a[8] * a[6] * a[15] - a[8] * a[7] * a[14] -
           a[12] * a[6] * a[11] + a[12] * a[7] * a[10];
  inv[8] = a[4] * a[9] * a[15] - a[4] * a[11] * a[13] - a[8] * a[5] * a[15] + a[8] * a[7] * a[13] +
           a[12] * a[5] * a[11] - a[12] * a[7] * a[9];
  inv[12] = -a[4] * a[9] * a[14] + a[4] * a[10] * a[13] + a[8] * a[5] * a[14] - a[8] * a[6] * a[13] -
            a[12] * a[5] * a[10] + a[12] * a[6] * a[9];
  inv[1] = -a[1] * a[10] * a[15] + a[1] * a[11] * a[14] + a[9] * a[2] * a[15] - a[9] * a[3] * a[14] -
           a[13] * a[2] * a[11] + a[13] * a[3] * a[10];
  inv[5] = a[0] * a[10] * a[15] - a[0] * a[11] * a[14] - a[8] * a[2] * a[15] + a[8] * a[3] * a[14] +
           a[12] * a[2] * a[11] - a[12] * a[3] * a[10];
  inv[9] = -a[0] * a[9] * a[15] + a[0] * a[11] * a[13] + a[8] * a[1] * a[15] - a[8] * a[3] * a[13] -
           a[12] * a[1] * a[11] + a[12] * a[3] * a[9];
  inv[13] = a[0] * a[9] * a[14] - a[0] * a[10] * a[13] - a[8] * a[1] * a[14] + a[8] * a[2] * a[13] +
            a[12] * a[1] * a[10] - a[12] * a[2] * a[9];
  inv[2] = a[1] * a[6] * a[15] - a[1] * a[7] * a[14] - a[5] * a[2] * a[15] + a[5] * a[3] * a[14] +
           a[13] * a[2] * a[7] - a[13] * a[3] * a[6];
  inv[6] = -a[0] * a[6] * a[15] + a[0] * a[7] * a[14] + a[4] * a[2] * a[15] - a[4] * a[3] * a[14] -
           a[12] * a[2] * a[7] + a[12] * a[3] * a[6];
  inv[10] = a[0] * a[5] * a[15] - a[0] * a[7] * a[13] - a[4] * a[1] * a[15] + a[4] * a[3] * a[13] +
            a[12] * a[1] * a[7] - a[12] * a[3] * a[5];
  inv[14] = -a[0] * a[5] * a[14] + a[0] * a[6] * a[13] + a[4] * a[1] * a[14] - a[4] * a[2] * a[13] -
            a[12] * a[1] * a[6] + a[12] * a[2] * a[5];
  inv[3] = -a[1] * a[6] * a[11] + a[1] * a[7] * a[10] + a[5] * a[2] * a[11] - a[5] * a[3] * a[10] -
           a[9] * a[2] * a[7] + a[9] * a[3] * a[6];
  inv[7] = a[0] * a[6] * a[11] - a[0] * a[7] * a[10] - a[4] * a[2] * a[11] + a[4] * a[3] * a[10] +
           a[8] * a[2] * a[7] - a[8] * a[3] * a[6];
  inv[11] = -a[0] * a[5] * a[11] + a[0] * a[7] * a[9] + a[4] * a[1] * a[11] - a[4] * a[3] * a[9] -
            a[8] * a[1] * a[7] + a[8] * a[3] * a[5];
  inv[15] = a[0] * a[5] * a[10] - a[0] * a[6] * a[9] - a[4] * a[1] * a[10] + a[4] * a[2] * a[9] +
            a[8] * a[1] * a[6] - a[8] * a[2] * a[5];
  const double det = a[0] * inv[0] + a[1] * inv[4] + a[2] * inv[8] + a[3] * inv[12];
  if (!std::isfinite(det) || std::fabs(det) < 1e-30) return false;
  for (int i = 0; i < 16; ++i) out[i] = inv[i] / det;
  return true;
}

// m * v for column-major m.
std::array<double, 4> times(const D4& m, const float* v) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row)
    r[row] = m[row] * v[0] + m[4 + row] * v[1] + m[8 + row] * v[2] + m[12 + row] * v[3];
  return r;
}

bool near(float a, float b, float tol) { return std::fabs(a - b) <= tol; }

// The perspective or orthographic signature of the bottom row.
bool looksLikeProjection(const Mat4& m) {
  const float tol = 1e-4f;
  if (!near(m[3], 0, tol) || !near(m[7], 0, tol)) return false;
  const bool perspective = m[11] < -tol && near(m[15], 0, tol * std::fabs(m[11]));
  const bool ortho = near(m[11], 0, tol) && near(m[15], 1, tol);
  return perspective || ortho;
}

}  // namespace

bool explains(const Mat4& p, const float* clip, uint32_t n, uint32_t stride) {
  D4 inv;
  if (n == 0 || !invert(p, inv)) return false;
  // Up to 64 positions, spread over the draw.
  const uint32_t step = std::max<uint32_t>(1, n / 64);
  uint32_t checked = 0;
  for (uint32_t i = 0; i < n; i += step) {
    const float* c = clip + size_t(i) * stride;
    const double scale = std::max({std::fabs(c[0]), std::fabs(c[1]), std::fabs(c[2]), std::fabs(c[3])});
    if (!std::isfinite(scale) || scale == 0) continue;
    const auto e = times(inv, c);
    if (!(std::fabs(e[3] - 1.0) <= 1e-3)) return false;
    ++checked;
  }
  return checked > 0;
}

Camera findCamera(const std::vector<Mat4>& candidates, const float* clip, uint32_t n, uint32_t stride, float aspect,
                  float fov_degrees) {
  Camera cam;
  for (const Mat4& m : candidates)
    if (looksLikeProjection(m) && explains(m, clip, n, stride)) {
      cam.projection = m;
      cam.way = scene::EyeSpace::Uniform;
      return cam;
    }
  cam.projection = Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  // Least squares z = a w + b over the positions (at most kFitSamples of
  // them, spread over the draw).
  const uint32_t step = std::max<uint32_t>(1, n / kFitSamples);
  double sw = 0, sz = 0, sww = 0, swz = 0, wmin = INFINITY, wmax = -INFINITY;
  uint32_t m = 0;
  for (uint32_t i = 0; i < n; i += step) {
    const float* c = clip + size_t(i) * stride;
    if (!std::isfinite(c[2]) || !std::isfinite(c[3])) continue;
    sw += c[3];
    sz += c[2];
    sww += double(c[3]) * c[3];
    swz += double(c[3]) * c[2];
    wmin = std::min<double>(wmin, c[3]);
    wmax = std::max<double>(wmax, c[3]);
    ++m;
  }
  const double denom = m * sww - sw * sw;
  if (m < 3 || !(wmax - wmin > 1e-4 * std::max(1.0, std::fabs(wmax))) || denom <= 0) {
    // Constant w: an orthographic (or 2D) draw; clip space is a fine eye space.
    if (m > 0 && std::fabs(wmax - 1.0) < 1e-4 && std::fabs(wmin - 1.0) < 1e-4) cam.way = scene::EyeSpace::Fit;
    return cam;
  }
  const double a = (m * swz - sw * sz) / denom, b = (sz - a * sw) / m;
  double worst = 0;
  for (uint32_t i = 0; i < n; i += step) {
    const float* c = clip + size_t(i) * stride;
    if (std::isfinite(c[2]) && std::isfinite(c[3]))
      worst = std::max(worst, std::fabs(c[2] - (a * c[3] + b)) / std::max(1.0, std::fabs(double(c[3]))));
  }
  // z_clip = A z_eye + B and w_clip = -z_eye: z_clip = -A w_clip + B.
  const double A = -a, B = b;
  if (worst > 1e-3 || !(std::fabs(A) > 1.0) || B == 0) return cam;  // not a standard perspective
  const double f = 1.0 / std::tan(double(fov_degrees) * 3.14159265358979323846 / 360.0);
  Mat4 p{};
  p[0] = float(f / std::max(1e-6, double(aspect)));
  p[5] = float(f);
  p[10] = float(A);
  p[11] = -1;
  p[14] = float(B);
  cam.projection = p;
  cam.way = scene::EyeSpace::Fit;
  return cam;
}

bool invertible(const Mat4& p) {
  D4 inv;
  return invert(p, inv);
}

bool toEye(const Mat4& p, float* clip, uint32_t n, uint32_t stride) {
  return toEye(p, clip, n, stride, clip, stride);
}

bool toEye(const Mat4& p, const float* clip, uint32_t n, uint32_t stride, float* eye, uint32_t eye_stride) {
  D4 inv;
  if (!invert(p, inv)) return false;
  // In float, as GL computed the clip positions.
  float m[16];
  for (int i = 0; i < 16; ++i) m[i] = float(inv[i]);
  for (uint32_t i = 0; i < n; ++i) {
    const float* c = clip + size_t(i) * stride;
    const float x = c[0], y = c[1], z = c[2], w = c[3];
    const float ew = m[3] * x + m[7] * y + m[11] * z + m[15] * w;
    const float r = 1.0f / (ew != 0 ? ew : 1e-30f);
    float* e = eye + size_t(i) * eye_stride;
    e[0] = (m[0] * x + m[4] * y + m[8] * z + m[12] * w) * r;
    e[1] = (m[1] * x + m[5] * y + m[9] * z + m[13] * w) * r;
    e[2] = (m[2] * x + m[6] * y + m[10] * z + m[14] * w) * r;
    e[3] = 1;
  }
  return true;
}

}  // namespace restyle::intercept::glsl
