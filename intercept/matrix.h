// 4x4 matrices in double precision, column-major as GL stores them, with the
// GL 2.1 definitions of glRotate, glFrustum and glOrtho.
#pragma once

#include <array>
#include <cmath>

namespace restyle::intercept {

using Mat4 = std::array<double, 16>;

inline Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

inline Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

inline std::array<double, 4> transformPoint(const Mat4& m, double x, double y, double z, double w) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row) r[row] = m[row] * x + m[4 + row] * y + m[8 + row] * z + m[12 + row] * w;
  return r;
}

inline Mat4 transposed(const Mat4& m) {
  Mat4 r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[i * 4 + j] = m[j * 4 + i];
  return r;
}

inline Mat4 translation(double x, double y, double z) {
  Mat4 m = identity();
  m[12] = x; m[13] = y; m[14] = z;
  return m;
}

inline Mat4 scaling(double x, double y, double z) {
  Mat4 m = identity();
  m[0] = x; m[5] = y; m[10] = z;
  return m;
}

// glRotate: angle in degrees about (x, y, z), normalized first. A zero axis
// gives the identity (Mesa does the same).
inline Mat4 rotation(double angle_deg, double x, double y, double z) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0 || !std::isfinite(len)) return identity();
  x /= len; y /= len; z /= len;
  const double a = angle_deg * (M_PI / 180.0), c = std::cos(a), s = std::sin(a), t = 1 - c;
  return {t * x * x + c,     t * x * y + s * z, t * x * z - s * y, 0,
          t * x * y - s * z, t * y * y + c,     t * y * z + s * x, 0,
          t * x * z + s * y, t * y * z - s * x, t * z * z + c,     0,
          0, 0, 0, 1};
}

inline Mat4 frustum(double l, double r, double b, double t, double n, double f) {
  Mat4 m{};
  m[0] = 2 * n / (r - l);
  m[5] = 2 * n / (t - b);
  m[8] = (r + l) / (r - l);
  m[9] = (t + b) / (t - b);
  m[10] = -(f + n) / (f - n);
  m[11] = -1;
  m[14] = -2 * f * n / (f - n);
  return m;
}

inline Mat4 ortho(double l, double r, double b, double t, double n, double f) {
  Mat4 m = identity();
  m[0] = 2 / (r - l);
  m[5] = 2 / (t - b);
  m[10] = -2 / (f - n);
  m[12] = -(r + l) / (r - l);
  m[13] = -(t + b) / (t - b);
  m[14] = -(f + n) / (f - n);
  return m;
}

}  // namespace restyle::intercept
