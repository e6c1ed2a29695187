#include "tests/unit/frame_testing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace restyle::scene::testing {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// ---------------------------------------------------------------------------
// Matrices

Mat4 identity() {
  Mat4 m{};
  m[0] = m[5] = m[10] = m[15] = 1.0f;
  return m;
}

Mat4 translate(double x, double y, double z) {
  Mat4 m = identity();
  m[12] = float(x);
  m[13] = float(y);
  m[14] = float(z);
  return m;
}

Mat4 scale(double x, double y, double z) {
  Mat4 m{};
  m[0] = float(x);
  m[5] = float(y);
  m[10] = float(z);
  m[15] = 1.0f;
  return m;
}

Mat4 rotate(double degrees, double x, double y, double z) {
  const double len = std::sqrt(x * x + y * y + z * z);
  x /= len;
  y /= len;
  z /= len;
  const double a = degrees * kPi / 180.0, c = std::cos(a), s = std::sin(a), t = 1.0 - c;
  Mat4 m = identity();
  // m[col * 4 + row]
  m[0] = float(t * x * x + c);
  m[1] = float(t * x * y + s * z);
  m[2] = float(t * x * z - s * y);
  m[4] = float(t * x * y - s * z);
  m[5] = float(t * y * y + c);
  m[6] = float(t * y * z + s * x);
  m[8] = float(t * x * z + s * y);
  m[9] = float(t * y * z - s * x);
  m[10] = float(t * z * z + c);
  return m;
}

Mat4 perspective(double fovy_degrees, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(fovy_degrees * kPi / 360.0);
  Mat4 m{};
  m[0] = float(f / aspect);
  m[5] = float(f);
  m[10] = float((far + near) / (near - far));
  m[11] = -1.0f;
  m[14] = float(2.0 * far * near / (near - far));
  return m;
}

Mat4 frustum(double l, double r, double b, double t, double n, double f) {
  Mat4 m{};
  m[0] = float(2 * n / (r - l));
  m[5] = float(2 * n / (t - b));
  m[8] = float((r + l) / (r - l));
  m[9] = float((t + b) / (t - b));
  m[10] = float(-(f + n) / (f - n));
  m[11] = -1.0f;
  m[14] = float(-2 * f * n / (f - n));
  return m;
}

Mat4 ortho(double l, double r, double b, double t, double n, double f) {
  Mat4 m{};
  m[0] = float(2 / (r - l));
  m[5] = float(2 / (t - b));
  m[10] = float(-2 / (f - n));
  m[12] = float(-(r + l) / (r - l));
  m[13] = float(-(t + b) / (t - b));
  m[14] = float(-(f + n) / (f - n));
  m[15] = 1.0f;
  return m;
}

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += double(a[k * 4 + row]) * double(b[col * 4 + k]);
      c[col * 4 + row] = float(s);
    }
  return c;
}

Vec4 apply(const Mat4& m, const Vec4& p) {
  Vec4 r{};
  for (int row = 0; row < 4; ++row) {
    double s = 0;
    for (int k = 0; k < 4; ++k) s += double(m[k * 4 + row]) * p[k];
    r[row] = s;
  }
  return r;
}

double det3(const Mat4& m) {
  const Vec3 a{m[0], m[1], m[2]}, b{m[4], m[5], m[6]}, c{m[8], m[9], m[10]};
  return dot(a, cross(b, c));
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 mul(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
Vec3 normalized(const Vec3& a) {
  const double n = norm(a);
  if (!(n > 0) || !std::isfinite(n)) return {0, 0, 0};
  return mul(a, 1.0 / n);
}
double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

// ---------------------------------------------------------------------------
// Meshes

uint32_t Mesh::attribs() const {
  uint32_t a = 0;
  if (!normals.empty()) a |= kAttribNormal;
  if (!colors.empty()) a |= kAttribColor;
  if (!texcoords.empty()) a |= kAttribTexCoord0;
  return a;
}

void Mesh::addPolygon(std::initializer_list<uint32_t> corners) {
  std::vector<uint32_t> c(corners);
  for (size_t k = 1; k + 1 < c.size(); ++k) {
    triangles.push_back(c[0]);
    triangles.push_back(c[k]);
    triangles.push_back(c[k + 1]);
  }
}

uint32_t Mesh::addPosition(double x, double y, double z) {
  positions.push_back({float(x), float(y), float(z)});
  return uint32_t(positions.size() - 1);
}

Mesh quad() {
  Mesh m;
  m.addPosition(-1, -1, 0);
  m.addPosition(1, -1, 0);
  m.addPosition(1, 1, 0);
  m.addPosition(-1, 1, 0);
  m.addPolygon({0, 1, 2, 3});
  return m;
}

namespace {
// Cube corners and faces (outward, CCW seen from outside), with face normals.
constexpr float kCubeCorners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                      {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
constexpr uint32_t kCubeFaces[6][4] = {{4, 5, 6, 7}, {0, 3, 2, 1}, {1, 2, 6, 5},
                                       {0, 4, 7, 3}, {3, 7, 6, 2}, {0, 1, 5, 4}};
constexpr float kCubeNormals[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
constexpr float kFaceColors[6][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1},
                                     {1, 1, 0, 1}, {0, 1, 1, 1}, {1, 0, 1, 1}};
}  // namespace

Mesh cube() {
  Mesh m;
  for (const auto& c : kCubeCorners) m.addPosition(c[0], c[1], c[2]);
  for (const auto& f : kCubeFaces) m.addPolygon({f[0], f[1], f[2], f[3]});
  return m;
}

Mesh coloredCube() {
  Mesh m;
  for (int f = 0; f < 6; ++f) {
    const uint32_t base = uint32_t(m.positions.size());
    for (int k = 0; k < 4; ++k) {
      const float* c = kCubeCorners[kCubeFaces[f][k]];
      m.addPosition(c[0], c[1], c[2]);
      m.colors.push_back({kFaceColors[f][0], kFaceColors[f][1], kFaceColors[f][2], kFaceColors[f][3]});
      m.normals.push_back({kCubeNormals[f][0], kCubeNormals[f][1], kCubeNormals[f][2]});
    }
    m.addPolygon({base, base + 1, base + 2, base + 3});
  }
  return m;
}

namespace {
// Turns every triangle of a mesh star-shaped about the origin outwards.
void orientOutwards(Mesh& m) {
  for (size_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3 a = v3(m.positions[m.triangles[3 * t]]), b = v3(m.positions[m.triangles[3 * t + 1]]),
               c = v3(m.positions[m.triangles[3 * t + 2]]);
    if (dot(cross(sub(b, a), sub(c, a)), add(add(a, b), c)) < 0) flipTriangle(m, t);
  }
}
}  // namespace

Mesh icosphere(int subdiv, double r) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& q : p) q = normalized(q);
  std::vector<uint32_t> tri = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                               11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                               3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int s = 0; s < subdiv; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(normalized(add(p[a], p[b])));
      const uint32_t i = uint32_t(p.size() - 1);
      mid[key] = i;
      return i;
    };
    std::vector<uint32_t> next;
    for (size_t k = 0; k < tri.size(); k += 3) {
      const uint32_t a = tri[k], b = tri[k + 1], c = tri[k + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    tri = std::move(next);
  }
  Mesh m;
  for (const Vec3& q : p) {
    m.addPosition(q[0] * r, q[1] * r, q[2] * r);
    m.normals.push_back({float(q[0]), float(q[1]), float(q[2])});
  }
  m.triangles = tri;
  orientOutwards(m);
  return m;
}

Mesh torus(int n, int m, double R, double r) {
  Mesh out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * kPi * i / n, v = 2 * kPi * j / m;
      out.addPosition((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
      out.normals.push_back(
          {float(std::cos(v) * std::cos(u)), float(std::cos(v) * std::sin(u)), float(std::sin(v))});
    }
  auto at = [&](int i, int j) { return uint32_t(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) out.addPolygon({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
  return out;
}

Mesh heightfield(int nx, int ny, double amp) {
  Mesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = -1.0 + 2.0 * i / nx, y = -1.0 + 2.0 * j / ny;
      m.addPosition(x, y, amp * std::sin(3 * x) * std::cos(2 * y));
    }
  auto at = [&](int i, int j) { return uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) m.addPolygon({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
  return m;
}

Mesh grid(int nx, int ny) { return heightfield(nx, ny, 0.0); }

Mesh cylinder(int n) {
  Mesh m;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    m.addPosition(std::cos(a), std::sin(a), -1);
  }
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    m.addPosition(std::cos(a), std::sin(a), 1);
  }
  const uint32_t bottom = m.addPosition(0, 0, -1), top = m.addPosition(0, 0, 1);
  for (int i = 0; i < n; ++i) {
    const uint32_t b0 = uint32_t(i), b1 = uint32_t((i + 1) % n), t0 = uint32_t(n + i), t1 = uint32_t(n + (i + 1) % n);
    m.addPolygon({b0, b1, t1, t0});
    m.addPolygon({top, t0, t1});
    m.addPolygon({bottom, b1, b0});
  }
  return m;
}

Mesh soup(const Mesh& in) {
  Mesh m;
  auto copy = [&](uint32_t i) {
    m.positions.push_back(in.positions[i]);
    if (!in.w.empty()) m.w.push_back(in.w[i]);
    if (!in.normals.empty()) m.normals.push_back(in.normals[i]);
    if (!in.colors.empty()) m.colors.push_back(in.colors[i]);
    if (!in.texcoords.empty()) m.texcoords.push_back(in.texcoords[i]);
    return uint32_t(m.positions.size() - 1);
  };
  for (uint32_t i : in.triangles) m.triangles.push_back(copy(i));
  for (uint32_t i : in.lines) m.lines.push_back(copy(i));
  for (uint32_t i : in.points) m.points.push_back(copy(i));
  return m;
}

Mesh transformed(const Mesh& in, const Mat4& mat) {
  Mesh m = in;
  for (auto& p : m.positions) {
    const Vec4 q = apply(mat, {p[0], p[1], p[2], 1.0});
    p = {float(q[0]), float(q[1]), float(q[2])};
  }
  const Vec3 a{mat[0], mat[1], mat[2]}, b{mat[4], mat[5], mat[6]}, c{mat[8], mat[9], mat[10]};
  const Vec3 ca = cross(b, c), cb = cross(c, a), cc = cross(a, b);
  const double sign = det3(mat) < 0 ? -1.0 : 1.0;
  for (auto& n : m.normals) {
    const Vec3 q = normalized(mul(add(add(mul(ca, n[0]), mul(cb, n[1])), mul(cc, n[2])), sign));
    n = {float(q[0]), float(q[1]), float(q[2])};
  }
  return m;
}

void flipTriangle(Mesh& m, size_t t) { std::swap(m.triangles[3 * t + 1], m.triangles[3 * t + 2]); }

// ---------------------------------------------------------------------------
// Streams

View perspectiveView(double near, double far, double fovy) {
  View v;
  v.projection = perspective(fovy, 640.0 / 480.0, near, far);
  return v;
}

View orthoView(double half, double near, double far) {
  View v;
  v.projection = ortho(-half * 4.0 / 3.0, half * 4.0 / 3.0, -half, half, near, far);
  return v;
}

uint32_t StreamBuilder::transform(const Mat4& modelview) { return transform(modelview, view); }

uint32_t StreamBuilder::transform(const Mat4& modelview, const View& v) {
  Transform t;
  t.modelview = modelview;
  t.projection = v.projection;
  t.viewport = v.viewport;
  t.depth_range = v.depth_range;
  for (size_t i = 0; i < stream.transforms.size(); ++i)
    if (stream.transforms[i] == t) return uint32_t(i);
  stream.transforms.push_back(t);
  return uint32_t(stream.transforms.size() - 1);
}

uint32_t StreamBuilder::state(const RenderState& st) {
  for (size_t i = 0; i < stream.states.size(); ++i)
    if (stream.states[i] == st) return uint32_t(i);
  stream.states.push_back(st);
  return uint32_t(stream.states.size() - 1);
}

uint32_t StreamBuilder::addBatch(Primitive primitive, const Mesh& m, const std::vector<uint32_t>& indices,
                                 uint32_t transform, Source source, uint32_t st) {
  if (stream.states.empty()) stream.states.push_back(RenderState{});
  Batch b;
  b.primitive = primitive;
  b.attribs = m.attribs();
  const VertexLayout l = layoutOf(b.attribs);
  b.vertex_count = uint32_t(m.positions.size());
  b.index_count = uint32_t(indices.size());
  b.data_offset = stream.data.size();
  b.index_offset = stream.indices.size();
  b.transform = transform;
  b.state = st;
  b.source = source;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const size_t at = stream.data.size();
    stream.data.resize(at + l.stride, 0.0f);
    float* v = stream.data.data() + at;
    v[0] = m.positions[i][0];
    v[1] = m.positions[i][1];
    v[2] = m.positions[i][2];
    v[3] = m.w.empty() ? 1.0f : m.w[i];
    if (l.normal >= 0) std::copy(m.normals[i].begin(), m.normals[i].end(), v + l.normal);
    if (l.color >= 0) std::copy(m.colors[i].begin(), m.colors[i].end(), v + l.color);
    if (l.texcoord[0] >= 0) std::copy(m.texcoords[i].begin(), m.texcoords[i].end(), v + l.texcoord[0]);
  }
  stream.indices.insert(stream.indices.end(), indices.begin(), indices.end());
  stream.batches.push_back(b);
  return uint32_t(stream.batches.size() - 1);
}

uint32_t StreamBuilder::addTriangles(const Mesh& m, const Mat4& modelview, Source source, uint32_t st) {
  return addBatch(Primitive::Triangles, m, m.triangles, transform(modelview), source, st);
}

uint32_t StreamBuilder::add(const Mesh& m, const Mat4& modelview, Source source, uint32_t st) {
  const uint32_t t = transform(modelview);
  uint32_t first = kNone;
  if (!m.triangles.empty()) first = addBatch(Primitive::Triangles, m, m.triangles, t, source, st);
  if (!m.lines.empty()) {
    const uint32_t b = addBatch(Primitive::Lines, m, m.lines, t, source, st);
    if (first == kNone) first = b;
  }
  if (!m.points.empty()) {
    const uint32_t b = addBatch(Primitive::Points, m, m.points, t, source, st);
    if (first == kNone) first = b;
  }
  return first;
}

std::array<Mat4, 6> cubeFaceRotations() {
  return {identity(), rotate(180, 1, 0, 0), rotate(90, 0, 1, 0), rotate(-90, 0, 1, 0), rotate(-90, 1, 0, 0),
          rotate(90, 1, 0, 0)};
}

void addCubeOfQuads(StreamBuilder& b, const Mat4& view_mv, Source source) {
  const Mesh q = transformed(quad(), translate(0, 0, 1));
  for (const Mat4& r : cubeFaceRotations()) b.addTriangles(q, view_mv * r, source);
}

Mat4 genericView(double d) { return translate(0, 0, -d) * rotate(30, 1, 0, 0) * rotate(-40, 0, 1, 0); }

BuildOptions options(uint32_t needs, double crease_degrees, double tolerance) {
  BuildOptions o;
  o.needs = needs;
  o.crease_degrees = crease_degrees;
  o.weld_tolerance = tolerance;
  return o;
}

Frame build(const Stream& s, uint32_t needs, double crease_degrees, double tolerance, FrameCache* cache) {
  const BuildOptions o = options(needs, crease_degrees, tolerance);
  Frame f;
  buildFrame(s, o, f, cache);
  return f;
}

// ---------------------------------------------------------------------------
// The invariant checker

namespace {

class Problems {
 public:
  template <class... A>
  void add(const char* fmt, A... a) {
    if (count_++ >= 40) return;
    char buf[512];
    if constexpr (sizeof...(A) == 0) std::snprintf(buf, sizeof buf, "%s", fmt);
    else std::snprintf(buf, sizeof buf, fmt, a...);
    out_ += buf;
    out_ += '\n';
  }
  std::string str() const {
    return count_ > 40 ? out_ + "... and " + std::to_string(count_ - 40) + " more\n" : out_;
  }

 private:
  size_t count_ = 0;
  std::string out_;
};

template <size_t N>
bool finite(const std::array<float, N>& a) {
  for (float x : a)
    if (!std::isfinite(x)) return false;
  return true;
}

template <size_t N>
double length(const std::array<float, N>& a) {
  double s = 0;
  for (size_t i = 0; i < 3 && i < N; ++i) s += double(a[i]) * double(a[i]);
  return std::sqrt(s);
}

bool unitOrZero(const std::array<float, 3>& n) {
  if (!finite(n)) return false;
  const double l = length(n);
  return l == 0.0 || std::fabs(l - 1.0) < 1e-4;
}

}  // namespace

std::string soundness(const Stream& s, const Frame& f, const BuildOptions& o) {
  std::string out;
  const std::string c = checkFrame(f);
  if (!c.empty()) out += "checkFrame: " + c + "\n";
  const std::string p = frameProblems(s, f, o);
  if (!p.empty()) out += "frameProblems:\n" + p;
  return out;
}

bool allFinite(const Frame& f, std::string* where) {
  auto bad = [&](const char* what, size_t i) {
    if (where) *where = std::string(what) + "[" + std::to_string(i) + "]";
    return false;
  };
  for (size_t i = 0; i < f.locations.size(); ++i)
    if (!finite(f.locations[i])) return bad("locations", i);
  for (size_t i = 0; i < f.normals.size(); ++i)
    if (!finite(f.normals[i])) return bad("normals", i);
  for (size_t i = 0; i < f.face_normals.size(); ++i)
    if (!finite(f.face_normals[i])) return bad("face_normals", i);
  for (size_t i = 0; i < f.corner_normals.size(); ++i)
    if (!finite(f.corner_normals[i])) return bad("corner_normals", i);
  for (size_t i = 0; i < f.screen.size(); ++i)
    if (!finite(f.screen[i])) return bad("screen", i);
  return true;
}

std::string frameProblems(const Stream& s, const Frame& f, const BuildOptions& o) {
  Problems p;
  const uint32_t closed = closeNeeds(o.needs);
  const uint32_t c = f.computed;
  // (Whether anything beyond the needs was computed is the FrameNeeds tests'
  // business; here only what was asked for must be there, and nothing that
  // was not computed may be filled in.)
  if ((c & closed) != closed) p.add("computed = 0x%x lacks some of closeNeeds(needs 0x%x) = 0x%x", c, o.needs, closed);
  if (closeNeeds(c) != c) p.add("computed = 0x%x is not closed under closeNeeds", c);
  if (!(closeNeeds(0) & kNeedLocations)) p.add("closeNeeds(0) lacks kNeedLocations");
  if ((closed & o.needs) != o.needs) p.add("closeNeeds drops requested bits");
  const bool edges = c & kNeedEdges, fnorm = c & kNeedFaceNormals, sil = c & kNeedSilhouettes,
             crease = c & kNeedCreases, vnorm = c & kNeedVertexNormals, smooth = c & kNeedSmoothNormals,
             screen = c & kNeedScreen, objects = c & kNeedObjects;
  if (sil && !(edges && fnorm)) p.add("silhouettes computed without edges and face normals");
  if (crease && !(edges && fnorm)) p.add("creases computed without edges and face normals");

  std::string where;
  if (!allFinite(f, &where)) p.add("non-finite value in %s", where.c_str());

  const size_t nl = f.locations.size(), nv = f.vertices.size(), nt = f.triangles.size();

  // Vertices.
  for (size_t i = 0; i < nv; ++i) {
    const Vertex& v = f.vertices[i];
    if (v.location >= nl) p.add("vertex %zu: location %u of %zu", i, v.location, nl);
    if (v.normal != kNone && v.normal >= f.normals.size()) p.add("vertex %zu: normal %u out of range", i, v.normal);
    if (v.color != kNone && v.color >= f.colors.size()) p.add("vertex %zu: color %u out of range", i, v.color);
    if (v.texcoord != kNone && v.texcoord >= f.texcoords.size())
      p.add("vertex %zu: texcoord %u out of range", i, v.texcoord);
    if (v.batch >= s.batches.size()) p.add("vertex %zu: batch %u of %zu", i, v.batch, s.batches.size());
  }
  for (size_t i = 0; i < f.normals.size(); ++i)
    if (!unitOrZero(f.normals[i])) p.add("normals[%zu] is neither unit nor zero (%g)", i, length(f.normals[i]));

  auto loc = [&](uint32_t vertex) { return vertex < nv ? f.vertices[vertex].location : kNone; };

  // Triangles.
  uint64_t degenerate = 0, nondegenerate = 0;
  for (size_t t = 0; t < nt; ++t) {
    const Triangle& tr = f.triangles[t];
    bool ok = true;
    for (uint32_t v : tr.v)
      if (v >= nv) {
        p.add("triangle %zu: vertex %u of %zu", t, v, nv);
        ok = false;
      }
    if (!ok) continue;
    const uint32_t a = loc(tr.v[0]), b = loc(tr.v[1]), cc = loc(tr.v[2]);
    const bool distinct = a != b && b != cc && a != cc;
    const bool flagged = tr.flags & kTriangleDegenerate;
    if (distinct == flagged) p.add("triangle %zu: locations %u %u %u but degenerate flag %d", t, a, b, cc, int(flagged));
    if (flagged) ++degenerate;
    else ++nondegenerate;
    if ((tr.flags & kTriangleZeroArea) && flagged) p.add("triangle %zu: both degenerate and zero-area", t);
    if ((tr.flags & kTriangleFront) && !sil) p.add("triangle %zu: front flag without silhouettes computed", t);
    if (edges) {
      for (int k = 0; k < 3; ++k) {
        const uint32_t e = tr.edge[k];
        if (flagged) {
          if (e != kNone) p.add("degenerate triangle %zu has edge[%d] = %u", t, k, e);
          continue;
        }
        if (e >= f.edges.size()) {
          p.add("triangle %zu: edge[%d] = %u of %zu", t, k, e, f.edges.size());
          continue;
        }
        const uint32_t l0 = loc(tr.v[k]), l1 = loc(tr.v[(k + 1) % 3]);
        const Edge& ed = f.edges[e];
        if (ed.location[0] != std::min(l0, l1) || ed.location[1] != std::max(l0, l1))
          p.add("triangle %zu: edge[%d] = %u joins %u-%u, corners are at %u and %u", t, k, e, ed.location[0],
                ed.location[1], l0, l1);
        uint32_t listed = 0;
        if (uint64_t(ed.first_face) + ed.face_count <= f.edge_faces.size())
          for (uint32_t j = 0; j < ed.face_count; ++j) listed += f.edge_faces[ed.first_face + j] == t;
        if (listed != 1) p.add("triangle %zu: listed %u times among the faces of its edge %u", t, listed, e);
      }
    } else if (tr.edge != std::array<uint32_t, 3>{kNone, kNone, kNone}) {
      p.add("triangle %zu has edges though edges were not computed", t);
    }
    if (objects) {
      if (tr.object >= f.objects.size()) p.add("triangle %zu: object %u of %zu", t, tr.object, f.objects.size());
      else {
        const Object& ob = f.objects[tr.object];
        if (t < ob.first_triangle || t >= uint64_t(ob.first_triangle) + ob.triangle_count)
          p.add("triangle %zu: object %u covers triangles %u+%u", t, tr.object, ob.first_triangle, ob.triangle_count);
      }
    }
  }
  if (degenerate != f.degenerate) p.add("degenerate = %llu, flagged %llu", (unsigned long long)f.degenerate,
                                        (unsigned long long)degenerate);

  // Segments and points.
  for (size_t i = 0; i < f.segments.size(); ++i) {
    const Segment& sg = f.segments[i];
    if (sg.v[0] >= nv || sg.v[1] >= nv) {
      p.add("segment %zu: vertex out of range", i);
      continue;
    }
    if (!edges) {
      if (sg.edge != kNone) p.add("segment %zu has an edge though edges were not computed", i);
      continue;
    }
    const uint32_t l0 = loc(sg.v[0]), l1 = loc(sg.v[1]);
    if (l0 == l1) {
      if (sg.edge != kNone) p.add("segment %zu: both ends at location %u but edge %u", i, l0, sg.edge);
      continue;
    }
    if (sg.edge >= f.edges.size()) {
      p.add("segment %zu: edge %u of %zu", i, sg.edge, f.edges.size());
      continue;
    }
    const Edge& ed = f.edges[sg.edge];
    if (ed.location[0] != std::min(l0, l1) || ed.location[1] != std::max(l0, l1))
      p.add("segment %zu: edge %u joins %u-%u, ends at %u and %u", i, sg.edge, ed.location[0], ed.location[1], l0, l1);
    if (!(ed.flags & kEdgeDrawn)) p.add("segment %zu: its edge %u is not flagged drawn", i, sg.edge);
  }
  for (size_t i = 0; i < f.points.size(); ++i)
    if (f.points[i] >= nv) p.add("point %zu: vertex %u of %zu", i, f.points[i], nv);

  // Edges.
  if (!edges) {
    if (!f.edges.empty() || !f.edge_faces.empty()) p.add("edges built though not computed");
    if (f.boundary || f.nonmanifold || f.silhouettes || f.creases) p.add("edge counts non-zero though not computed");
  } else {
    std::vector<uint64_t> pairs;
    pairs.reserve(f.edges.size());
    uint64_t boundary = 0, nonmanifold = 0, silhouettes = 0, creases = 0, faces = 0;
    std::vector<uint8_t> used_by_segment(f.edges.size(), 0);
    for (const Segment& sg : f.segments)
      if (sg.edge < f.edges.size()) used_by_segment[sg.edge] = 1;
    for (size_t e = 0; e < f.edges.size(); ++e) {
      const Edge& ed = f.edges[e];
      if (ed.location[0] >= nl || ed.location[1] >= nl) p.add("edge %zu: location out of range", e);
      if (!(ed.location[0] < ed.location[1])) p.add("edge %zu: locations %u %u not ascending", e, ed.location[0], ed.location[1]);
      pairs.push_back(uint64_t(ed.location[0]) << 32 | ed.location[1]);
      if (uint64_t(ed.first_face) + ed.face_count > f.edge_faces.size()) {
        p.add("edge %zu: faces %u+%u past edge_faces (%zu)", e, ed.first_face, ed.face_count, f.edge_faces.size());
        continue;
      }
      faces += ed.face_count;
      for (uint32_t j = 0; j < ed.face_count; ++j) {
        const uint32_t t = f.edge_faces[ed.first_face + j];
        if (t >= nt) {
          p.add("edge %zu: face %u of %zu", e, t, nt);
          continue;
        }
        const Triangle& tr = f.triangles[t];
        if (std::count(tr.edge.begin(), tr.edge.end(), uint32_t(e)) != 1)
          p.add("edge %zu lists triangle %u, whose edges are %u %u %u", e, t, tr.edge[0], tr.edge[1], tr.edge[2]);
      }
      const bool b = ed.flags & kEdgeBoundary, nm = ed.flags & kEdgeNonManifold, si = ed.flags & kEdgeSilhouette,
                 cr = ed.flags & kEdgeCrease, dr = ed.flags & kEdgeDrawn;
      if (b != (ed.face_count == 1)) p.add("edge %zu: %u faces, boundary flag %d", e, ed.face_count, int(b));
      if (nm != (ed.face_count >= 3)) p.add("edge %zu: %u faces, non-manifold flag %d", e, ed.face_count, int(nm));
      if (si && ed.face_count < 2) p.add("edge %zu: silhouette with %u faces", e, ed.face_count);
      if (si && !sil) p.add("edge %zu: silhouette flag though silhouettes were not computed", e);
      if (cr && ed.face_count < 2) p.add("edge %zu: crease with %u faces", e, ed.face_count);
      if (cr && !crease) p.add("edge %zu: crease flag though creases were not computed", e);
      if (ed.face_count == 0 && !dr) p.add("edge %zu: no faces and not drawn", e);
      if (ed.face_count == 0 && !used_by_segment[e]) p.add("edge %zu: no faces and no segment uses it", e);
      if (ed.flags & ~uint32_t(0x1f)) p.add("edge %zu: unknown flag bits 0x%x", e, ed.flags);
      boundary += b;
      nonmanifold += nm;
      silhouettes += si;
      creases += cr;
    }
    std::sort(pairs.begin(), pairs.end());
    for (size_t i = 1; i < pairs.size(); ++i)
      if (pairs[i] == pairs[i - 1])
        p.add("edge pair %u-%u appears twice", uint32_t(pairs[i] >> 32), uint32_t(pairs[i]));
    if (faces != 3 * nondegenerate)
      p.add("edges list %llu faces, %llu non-degenerate triangles need %llu", (unsigned long long)faces,
            (unsigned long long)nondegenerate, (unsigned long long)(3 * nondegenerate));
    if (boundary != f.boundary) p.add("boundary = %llu, flagged %llu", (unsigned long long)f.boundary, (unsigned long long)boundary);
    if (nonmanifold != f.nonmanifold)
      p.add("nonmanifold = %llu, flagged %llu", (unsigned long long)f.nonmanifold, (unsigned long long)nonmanifold);
    if (silhouettes != f.silhouettes)
      p.add("silhouettes = %llu, flagged %llu", (unsigned long long)f.silhouettes, (unsigned long long)silhouettes);
    if (creases != f.creases) p.add("creases = %llu, flagged %llu", (unsigned long long)f.creases, (unsigned long long)creases);
  }

  // Face normals.
  if (!fnorm) {
    if (!f.face_normals.empty()) p.add("face normals built though not computed");
  } else {
    if (f.face_normals.size() != nt) p.add("%zu face normals for %zu triangles", f.face_normals.size(), nt);
    for (size_t t = 0; t < std::min(nt, f.face_normals.size()); ++t) {
      const auto& n = f.face_normals[t];
      const uint32_t fl = f.triangles[t].flags;
      if (!unitOrZero(n)) p.add("face normal %zu is neither unit nor zero (%g)", t, length(n));
      else if ((fl & (kTriangleDegenerate | kTriangleZeroArea)) && length(n) != 0.0)
        p.add("face normal %zu of a degenerate/zero-area triangle is not zero", t);
      else if (!(fl & (kTriangleDegenerate | kTriangleZeroArea)) && length(n) == 0.0)
        p.add("face normal %zu is zero, the triangle is not flagged degenerate or zero-area", t);
    }
  }
  if (!vnorm && !f.normals.empty()) p.add("vertex normals built though not computed");
  if (!smooth) {
    if (!f.corner_normals.empty()) p.add("corner normals built though not computed");
  } else {
    if (f.corner_normals.size() != 3 * nt) p.add("%zu corner normals for %zu triangles", f.corner_normals.size(), nt);
    for (size_t i = 0; i < f.corner_normals.size(); ++i)
      if (!unitOrZero(f.corner_normals[i])) p.add("corner normal %zu is neither unit nor zero", i);
  }
  if (!screen) {
    if (!f.screen.empty()) p.add("screen positions built though not computed");
  } else if (f.screen.size() != nv) {
    p.add("%zu screen positions for %zu vertices", f.screen.size(), nv);
  }

  // Objects.
  if (!objects) {
    if (!f.objects.empty()) p.add("objects built though not computed");
  } else {
    uint64_t next_batch = 0, next_tri = 0, cached = 0;
    for (size_t i = 0; i < f.objects.size(); ++i) {
      const Object& ob = f.objects[i];
      if (ob.first_batch != next_batch) p.add("object %zu: first batch %u, expected %llu", i, ob.first_batch,
                                              (unsigned long long)next_batch);
      if (ob.batch_count == 0) p.add("object %zu has no batches", i);
      if (ob.first_triangle != next_tri) p.add("object %zu: first triangle %u, expected %llu", i, ob.first_triangle,
                                               (unsigned long long)next_tri);
      next_batch = uint64_t(ob.first_batch) + ob.batch_count;
      next_tri = uint64_t(ob.first_triangle) + ob.triangle_count;
      if (ob.transform >= s.transforms.size()) p.add("object %zu: transform %u out of range", i, ob.transform);
      for (uint64_t b = ob.first_batch; b < next_batch && b < s.batches.size(); ++b)
        if (s.batches[b].transform < s.transforms.size() && ob.transform < s.transforms.size() &&
            s.transforms[s.batches[b].transform].modelview != s.transforms[ob.transform].modelview)
          p.add("object %zu: batch %llu has another modelview", i, (unsigned long long)b);
      cached += ob.cached;
    }
    if (next_batch != s.batches.size())
      p.add("objects cover %llu batches of %zu", (unsigned long long)next_batch, s.batches.size());
    if (next_tri != nt) p.add("objects cover %llu triangles of %zu", (unsigned long long)next_tri, nt);
    if (cached != f.cache_hits) p.add("cache_hits = %llu, %llu objects cached", (unsigned long long)f.cache_hits,
                                      (unsigned long long)cached);
  }

  // Vertices per batch: every batch's primitives are accounted for.
  uint64_t tris_in = 0, segs_in = 0, pts_in = 0;
  for (const Batch& b : s.batches) {
    if (b.primitive == Primitive::Triangles) tris_in += b.index_count / 3;
    if (b.primitive == Primitive::Lines) segs_in += b.index_count / 2;
    if (b.primitive == Primitive::Points) pts_in += b.index_count;
  }
  if (nt + f.segments.size() + f.points.size() + f.dropped != tris_in + segs_in + pts_in)
    p.add("%zu triangles + %zu segments + %zu points + %llu dropped, the stream has %llu + %llu + %llu", nt,
          f.segments.size(), f.points.size(), (unsigned long long)f.dropped, (unsigned long long)tris_in,
          (unsigned long long)segs_in, (unsigned long long)pts_in);
  if (nt > tris_in) p.add("more triangles (%zu) than the stream has (%llu)", nt, (unsigned long long)tris_in);
  return p.str();
}

// ---------------------------------------------------------------------------
// Comparisons

namespace {
template <class T>
std::string diffVec(const char* name, const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size())
    return std::string(name) + ": sizes " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
  for (size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(T)) != 0) return std::string(name) + "[" + std::to_string(i) + "] differs";
  return {};
}
}  // namespace

std::string diffFrames(const Frame& a, const Frame& b, bool ignore_cache_fields) {
  std::string d;
#define RESTYLE_DIFF_VEC(field) \
  if (!(d = diffVec(#field, a.field, b.field)).empty()) return d;
#define RESTYLE_DIFF_VAL(field) \
  if (a.field != b.field) return std::string(#field) + ": " + std::to_string(a.field) + " vs " + std::to_string(b.field);
  RESTYLE_DIFF_VAL(computed)
  RESTYLE_DIFF_VEC(locations)
  if (a.vertices.size() != b.vertices.size()) return "vertices: sizes differ";
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    const Vertex &x = a.vertices[i], &y = b.vertices[i];
    if (x.location != y.location || x.normal != y.normal || x.color != y.color || x.texcoord != y.texcoord ||
        x.batch != y.batch)
      return "vertices[" + std::to_string(i) + "] differs";
  }
  RESTYLE_DIFF_VEC(normals)
  RESTYLE_DIFF_VEC(colors)
  RESTYLE_DIFF_VEC(texcoords)
  if (a.triangles.size() != b.triangles.size()) return "triangles: sizes differ";
  for (size_t i = 0; i < a.triangles.size(); ++i) {
    const Triangle &x = a.triangles[i], &y = b.triangles[i];
    if (x.v != y.v || x.edge != y.edge || x.object != y.object || x.flags != y.flags)
      return "triangles[" + std::to_string(i) + "] differs";
  }
  if (a.segments.size() != b.segments.size()) return "segments: sizes differ";
  for (size_t i = 0; i < a.segments.size(); ++i)
    if (a.segments[i].v != b.segments[i].v || a.segments[i].edge != b.segments[i].edge)
      return "segments[" + std::to_string(i) + "] differs";
  RESTYLE_DIFF_VEC(points)
  RESTYLE_DIFF_VAL(degenerate)
  RESTYLE_DIFF_VAL(dropped)
  if (a.edges.size() != b.edges.size()) return "edges: sizes differ";
  for (size_t i = 0; i < a.edges.size(); ++i) {
    const Edge &x = a.edges[i], &y = b.edges[i];
    if (x.location != y.location || x.face_count != y.face_count || x.first_face != y.first_face || x.flags != y.flags)
      return "edges[" + std::to_string(i) + "] differs";
  }
  RESTYLE_DIFF_VEC(edge_faces)
  RESTYLE_DIFF_VAL(boundary)
  RESTYLE_DIFF_VAL(nonmanifold)
  RESTYLE_DIFF_VAL(silhouettes)
  RESTYLE_DIFF_VAL(creases)
  RESTYLE_DIFF_VEC(face_normals)
  RESTYLE_DIFF_VEC(corner_normals)
  RESTYLE_DIFF_VEC(screen)
  if (a.objects.size() != b.objects.size()) return "objects: sizes differ";
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const Object &x = a.objects[i], &y = b.objects[i];
    if (x.id != y.id || x.transform != y.transform || x.first_batch != y.first_batch ||
        x.batch_count != y.batch_count || x.first_triangle != y.first_triangle ||
        x.triangle_count != y.triangle_count || (!ignore_cache_fields && x.cached != y.cached))
      return "objects[" + std::to_string(i) + "] differs";
  }
  if (!ignore_cache_fields) RESTYLE_DIFF_VAL(cache_hits)
#undef RESTYLE_DIFF_VEC
#undef RESTYLE_DIFF_VAL
  return {};
}

double extentOf(const Frame& f) {
  if (f.locations.empty()) return 0.0;
  Vec3 lo = v3(f.locations[0]), hi = lo;
  for (const auto& l : f.locations)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(l[k]));
      hi[k] = std::max(hi[k], double(l[k]));
    }
  return std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
}

namespace {
// Nearest of `pts` to q within tol, using pts sorted by x (order: indices sorted by x).
uint32_t nearest(const std::vector<Vec3>& pts, const std::vector<uint32_t>& order, const Vec3& q, double tol) {
  auto lo = std::lower_bound(order.begin(), order.end(), q[0] - tol,
                             [&](uint32_t i, double x) { return pts[i][0] < x; });
  uint32_t best = kNone;
  double best_d = tol;
  for (auto it = lo; it != order.end() && pts[*it][0] <= q[0] + tol; ++it) {
    const double d = norm(sub(pts[*it], q));
    if (d <= best_d) {
      best_d = d;
      best = *it;
    }
  }
  return best;
}
std::vector<uint32_t> sortedByX(const std::vector<Vec3>& pts) {
  std::vector<uint32_t> order(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return pts[a][0] < pts[b][0]; });
  return order;
}
}  // namespace

std::vector<uint32_t> matchLocations(const Frame& a, const Frame& b, double tol) {
  std::vector<Vec3> pa;
  for (const auto& l : a.locations) pa.push_back(v3(l));
  const std::vector<uint32_t> order = sortedByX(pa);
  std::vector<uint32_t> out;
  for (const auto& l : b.locations) out.push_back(nearest(pa, order, v3(l), tol));
  return out;
}

std::set<EdgeKey> edgeSet(const Frame& f, uint32_t flags, const std::vector<uint32_t>* map) {
  std::set<EdgeKey> out;
  for (const Edge& e : f.edges) {
    if ((e.flags & flags) != flags) continue;
    uint32_t a = e.location[0], b = e.location[1];
    if (map) {
      a = a < map->size() ? (*map)[a] : kNone;
      b = b < map->size() ? (*map)[b] : kNone;
    }
    out.insert({std::min(a, b), std::max(a, b)});
  }
  return out;
}

std::map<EdgeKey, uint32_t> edgeFaceCounts(const Frame& f, const std::vector<uint32_t>* map) {
  std::map<EdgeKey, uint32_t> out;
  for (const Edge& e : f.edges) {
    uint32_t a = e.location[0], b = e.location[1];
    if (map) {
      a = a < map->size() ? (*map)[a] : kNone;
      b = b < map->size() ? (*map)[b] : kNone;
    }
    out[{std::min(a, b), std::max(a, b)}] = e.face_count;
  }
  return out;
}

std::vector<uint32_t> locationPartition(const Frame& f) {
  std::unordered_map<uint32_t, uint32_t> first;
  std::vector<uint32_t> out;
  auto visit = [&](uint32_t vertex) {
    const uint32_t l = vertex < f.vertices.size() ? f.vertices[vertex].location : kNone;
    const uint32_t id = uint32_t(out.size());
    out.push_back(first.emplace(l, id).first->second);
  };
  for (const Triangle& t : f.triangles)
    for (uint32_t v : t.v) visit(v);
  for (const Segment& s : f.segments)
    for (uint32_t v : s.v) visit(v);
  for (uint32_t v : f.points) visit(v);
  return out;
}

int64_t euler(const Frame& f) {
  std::set<uint32_t> used;
  int64_t faces = 0, edges = 0;
  for (const Triangle& t : f.triangles) {
    if (t.flags & kTriangleDegenerate) continue;
    ++faces;
    for (uint32_t v : t.v) used.insert(f.vertices[v].location);
  }
  for (const Edge& e : f.edges) edges += e.face_count > 0;
  return int64_t(used.size()) - edges + faces;
}

// ---------------------------------------------------------------------------
// Brute-force reference

namespace {
struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

bool isPerspective(const Transform& t) { return t.projection[11] != 0.0f || t.projection[3] != 0.0f || t.projection[7] != 0.0f; }

bool sameGroup(const Transform& a, const Transform& b) {
  return a.projection == b.projection && a.viewport == b.viewport && a.depth_range == b.depth_range;
}
}  // namespace

Reference bruteForce(const Stream& s, double crease_degrees, double weld_distance) {
  Reference r;
  struct Corner {
    Vec3 p;
    uint32_t group;
  };
  std::vector<Corner> corners;                      // 3 per kept triangle
  std::vector<uint32_t> tri_transform;
  std::vector<std::array<uint32_t, 2>> seg_corners;  // segments: corner indices
  // Groups of transforms sharing projection, viewport, depth range.
  std::vector<uint32_t> group_of(s.transforms.size());
  for (size_t i = 0; i < s.transforms.size(); ++i) {
    group_of[i] = uint32_t(i);
    for (size_t j = 0; j < i; ++j)
      if (sameGroup(s.transforms[i], s.transforms[j])) {
        group_of[i] = group_of[j];
        break;
      }
  }
  auto eye = [&](const Batch& b, uint32_t index, Vec3& out) {
    const uint32_t stride = layoutOf(b.attribs).stride;
    const float* v = s.vertices(b) + uint64_t(index) * stride;
    const Vec4 q = apply(s.transforms[b.transform].modelview, {v[0], v[1], v[2], v[3]});
    out = {q[0] / q[3], q[1] / q[3], q[2] / q[3]};
    return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]) && std::isfinite(v[0]) &&
           std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
  };
  for (const Batch& b : s.batches) {
    const uint32_t* idx = s.batchIndices(b);
    if (b.primitive == Primitive::Triangles) {
      for (uint32_t k = 0; k + 3 <= b.index_count; k += 3) {
        Vec3 p[3];
        bool ok = true;
        for (int j = 0; j < 3; ++j) ok = eye(b, idx[k + j], p[j]) && ok;
        if (!ok) {
          ++r.dropped;
          continue;
        }
        for (int j = 0; j < 3; ++j) corners.push_back({p[j], group_of[b.transform]});
        tri_transform.push_back(b.transform);
      }
    } else if (b.primitive == Primitive::Lines) {
      for (uint32_t k = 0; k + 2 <= b.index_count; k += 2) {
        Vec3 p[2];
        bool ok = eye(b, idx[k], p[0]);
        ok = eye(b, idx[k + 1], p[1]) && ok;
        if (!ok) {
          ++r.dropped;
          continue;
        }
        const uint32_t c0 = uint32_t(corners.size());
        corners.push_back({p[0], group_of[b.transform]});
        corners.push_back({p[1], group_of[b.transform]});
        seg_corners.push_back({c0, c0 + 1});
      }
    }
  }
  // Weld: sweep along x.
  UnionFind uf(corners.size());
  std::vector<uint32_t> order(corners.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return corners[a].p[0] < corners[b].p[0]; });
  for (size_t i = 0; i < order.size(); ++i)
    for (size_t j = i + 1; j < order.size() && corners[order[j]].p[0] - corners[order[i]].p[0] <= weld_distance; ++j)
      if (corners[order[i]].group == corners[order[j]].group &&
          norm(sub(corners[order[i]].p, corners[order[j]].p)) <= weld_distance)
        uf.unite(order[i], order[j]);
  std::vector<uint32_t> loc_of_root(corners.size(), kNone), loc(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    const uint32_t root = uf.find(uint32_t(i));
    if (loc_of_root[root] == kNone) {
      loc_of_root[root] = uint32_t(r.locations.size());
      r.locations.push_back(corners[root].p);
    }
    loc[i] = loc_of_root[root];
  }

  const double thr = crease_degrees * kPi / 180.0;
  const size_t nt = tri_transform.size();
  r.tris.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    Reference::Tri& tr = r.tris[t];
    const Vec3 &a = corners[3 * t].p, &b = corners[3 * t + 1].p, &c = corners[3 * t + 2].p;
    tr.loc = {loc[3 * t], loc[3 * t + 1], loc[3 * t + 2]};
    tr.degenerate = tr.loc[0] == tr.loc[1] || tr.loc[1] == tr.loc[2] || tr.loc[0] == tr.loc[2];
    const Vec3 n = cross(sub(b, a), sub(c, a));
    const double scale = norm(sub(b, a)) * norm(sub(c, a));
    if (!tr.degenerate && norm(n) > 1e-12 * scale) tr.normal = normalized(n);
    const Vec3 centroid = mul(add(add(a, b), c), 1.0 / 3.0);
    const Vec3 to_eye = isPerspective(s.transforms[tri_transform[t]]) ? normalized(mul(centroid, -1.0)) : Vec3{0, 0, 1};
    tr.facing = dot(tr.normal, to_eye);
    tr.front = tr.facing > 0;
    if (!tr.degenerate)
      for (int k = 0; k < 3; ++k) {
        const uint32_t l0 = tr.loc[k], l1 = tr.loc[(k + 1) % 3];
        r.edge_faces[{std::min(l0, l1), std::max(l0, l1)}].push_back(uint32_t(t));
      }
  }
  for (const auto& sc : seg_corners) {
    const uint32_t l0 = loc[sc[0]], l1 = loc[sc[1]];
    if (l0 != l1) r.edge_faces[{std::min(l0, l1), std::max(l0, l1)}];
  }
  auto direction = [&](uint32_t t, const EdgeKey& e) {  // +1 if t runs e.first -> e.second
    const auto& l = r.tris[t].loc;
    for (int k = 0; k < 3; ++k)
      if (l[k] == e.first && l[(k + 1) % 3] == e.second) return 1;
    return -1;
  };
  for (const auto& [e, faces] : r.edge_faces) {
    if (faces.size() == 1) r.boundary.insert(e);
    if (faces.size() >= 3) r.nonmanifold.insert(e);
    if (faces.size() != 2) continue;
    const Reference::Tri &f = r.tris[faces[0]], &g = r.tris[faces[1]];
    const bool consistent = direction(faces[0], e) != direction(faces[1], e);
    const Vec3 ng = consistent ? g.normal : mul(g.normal, -1.0);
    const bool gfront = consistent ? g.front : !g.front;
    const bool zero = norm(f.normal) == 0 || norm(g.normal) == 0;
    if (zero || std::fabs(f.facing) < 1e-5 || std::fabs(g.facing) < 1e-5) r.ambiguous_silhouette.insert(e);
    if (f.front != gfront) r.silhouettes.insert(e);
    const double angle = angleBetween(f.normal, ng);
    if (zero || std::fabs(angle - thr) < 1e-5) r.ambiguous_crease.insert(e);
    if (angle > thr) r.creases.insert(e);
  }
  // Corner normals.
  std::vector<std::vector<uint32_t>> at_location(r.locations.size());
  for (size_t t = 0; t < nt; ++t)
    if (!r.tris[t].degenerate)
      for (uint32_t l : r.tris[t].loc) at_location[l].push_back(uint32_t(t));
  for (size_t t = 0; t < nt; ++t) {
    Reference::Tri& tr = r.tris[t];
    if (tr.degenerate) continue;
    for (int k = 0; k < 3; ++k) {
      Vec3 sum{0, 0, 0};
      for (uint32_t u : at_location[tr.loc[k]]) {
        const Reference::Tri& tu = r.tris[u];
        if (norm(tu.normal) == 0) continue;
        const double angle = norm(tr.normal) == 0 ? 0.0 : angleBetween(tr.normal, tu.normal);
        if (std::fabs(angle - thr) < 1e-5) tr.corner_ambiguous[k] = true;
        if (angle > thr) continue;
        int j = 0;
        while (tu.loc[j] != tr.loc[k]) ++j;
        const Vec3& p = corners[3 * u + j].p;
        const Vec3 e1 = sub(corners[3 * u + (j + 1) % 3].p, p), e2 = sub(corners[3 * u + (j + 2) % 3].p, p);
        sum = add(sum, mul(tu.normal, angleBetween(e1, e2)));
      }
      tr.corner_normal[k] = normalized(sum);
    }
  }
  return r;
}

std::vector<uint32_t> matchToReference(const Reference& r, const Frame& f, double tol) {
  const std::vector<uint32_t> order = sortedByX(r.locations);
  std::vector<uint32_t> out;
  for (const auto& l : f.locations) out.push_back(nearest(r.locations, order, v3(l), tol));
  return out;
}

// ---------------------------------------------------------------------------

uint64_t Rng::next() {
  uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * (1.0 / 9007199254740992.0); }
uint32_t Rng::below(uint32_t n) { return uint32_t(next() % n); }

Mat4 randomView(Rng& rng, double d) {
  Vec3 axis;
  do axis = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
  while (norm(axis) < 0.1 || norm(axis) > 1.0);
  return translate(0, 0, -d) * rotate(rng.uniform(0, 360), axis[0], axis[1], axis[2]);
}

}  // namespace restyle::scene::testing
