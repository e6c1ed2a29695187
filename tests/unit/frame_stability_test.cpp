// Numerical stability of the Frame builder (issue 3, "Numerical stability"):
// each case a named test. Every frame is checked with checkFrame() and the
// invariant checker of frame_testing.h, which also rejects any NaN or Inf in
// locations, normals, face and corner normals and screen positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "scene/frame.h"
#include "tests/unit/frame_testing.h"

namespace restyle::scene {
namespace {

using namespace restyle::scene::testing;

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Frame built(const Stream& s, const BuildOptions& o = options(), FrameCache* cache = nullptr) {
  EXPECT_EQ(validate(s), "") << "the test built a bad stream";
  Frame f;
  buildFrame(s, o, f, cache);
  EXPECT_EQ(soundness(s, f, o), "");
  return f;
}

double degrees(double radians) { return radians * 180.0 / kPi; }

// Window coordinates of an eye-space point (double).
Vec4 windowOf(const Transform& t, const Vec3& eye) {
  const Vec4 c = apply(t.projection, {eye[0], eye[1], eye[2], 1.0});
  const double x = c[0] / c[3], y = c[1] / c[3], z = c[2] / c[3];
  return {t.viewport[0] + (x + 1) * 0.5 * t.viewport[2], t.viewport[1] + (y + 1) * 0.5 * t.viewport[3],
          t.depth_range[0] + (z + 1) * 0.5 * (t.depth_range[1] - t.depth_range[0]), c[3]};
}

// The eye-space position (double) of a stream vertex.
Vec3 eyeOfVertex(const Stream& s, uint32_t batch, uint32_t index) {
  const Batch& b = s.batches[batch];
  const float* v = s.vertices(b) + uint64_t(index) * layoutOf(b.attribs).stride;
  const Vec4 q = apply(s.transforms[b.transform].modelview, {v[0], v[1], v[2], v[3]});
  return {q[0] / q[3], q[1] / q[3], q[2] / q[3]};
}

// Edge -> faces of the frame, renumbered into the reference frame's locations.
void expectSameEdges(const Frame& ref, const Frame& f, double tol) {
  const std::vector<uint32_t> map = matchLocations(ref, f, tol);
  for (uint32_t m : map) EXPECT_NE(m, kNone) << "a location with no counterpart";
  EXPECT_EQ(edgeFaceCounts(f, &map), edgeFaceCounts(ref));
  EXPECT_EQ(edgeSet(f, kEdgeBoundary, &map), edgeSet(ref, kEdgeBoundary));
  EXPECT_EQ(edgeSet(f, kEdgeSilhouette, &map), edgeSet(ref, kEdgeSilhouette));
  EXPECT_EQ(edgeSet(f, kEdgeCrease, &map), edgeSet(ref, kEdgeCrease));
}

// ---------------------------------------------------------------------------

// The cube of six quads at sizes from 1e-6 to 1e+7 (scaled in the modelview,
// and in the data): the same topology, flags and screen positions.
TEST(FrameStability, CoordinatesFrom1em6To1e7) {
  auto make = [](double s, bool in_data) {
    StreamBuilder b(perspectiveView(0.1 * s, 100 * s));
    const Mat4 view = translate(0, 0, -6 * s) * rotate(30, 1, 0, 0) * rotate(-40, 0, 1, 0);
    if (in_data) {
      const Mesh q = transformed(quad(), scale(s, s, s) * translate(0, 0, 1));
      for (const Mat4& r : cubeFaceRotations()) b.addTriangles(q, view * r);
    } else {
      addCubeOfQuads(b, view * scale(s, s, s));
    }
    return b.stream;
  };
  const Stream unit = make(1.0, false);
  const Frame ref = built(unit);
  ASSERT_EQ(ref.locations.size(), 8u);
  for (bool in_data : {false, true})
    for (double s : {1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e7}) {
      SCOPED_TRACE(std::string(in_data ? "data" : "modelview") + " scaled by " + std::to_string(s));
      const Stream st = make(s, in_data);
      const Frame f = built(st);
      EXPECT_EQ(f.locations.size(), 8u);
      EXPECT_EQ(f.edges.size(), 18u);
      EXPECT_EQ(f.creases, 12u);
      EXPECT_EQ(f.silhouettes, 6u);
      EXPECT_EQ(f.boundary, 0u);
      EXPECT_EQ(f.degenerate, 0u);
      ASSERT_EQ(f.screen.size(), ref.screen.size());
      for (size_t v = 0; v < f.screen.size(); ++v) {
        EXPECT_NEAR(f.screen[v][0], ref.screen[v][0], 1e-2) << v;
        EXPECT_NEAR(f.screen[v][1], ref.screen[v][1], 1e-2) << v;
        EXPECT_NEAR(f.screen[v][2], ref.screen[v][2], 1e-4) << v;
        EXPECT_NEAR(f.screen[v][3] / s, ref.screen[v][3], 1e-4) << v;
      }
      ASSERT_EQ(f.locations.size(), ref.locations.size());
      for (size_t l = 0; l < f.locations.size(); ++l)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.locations[l][k] / s, ref.locations[l][k], 1e-5) << l;
    }
}

// A scene 1e6 from the eye with near/far 1e3/1e8: object data far from the
// origin brought back by the modelview, and a big cube of quads far down -z.
TEST(FrameStability, FarFromOriginWithNearFar1e3To1e8) {
  const View v = perspectiveView(1e3, 1e8);
  const Mat4 rot = rotate(30, 1, 0, 0) * rotate(-40, 0, 1, 0);
  {
    SCOPED_TRACE("data at 1e6, indexed and as a soup");
    const Mesh far = transformed(cube(), translate(1e6, 1e6, 1e6) * scale(1e3, 1e3, 1e3));
    const Mat4 mv = translate(0, 0, -1e6) * rot * translate(-1e6, -1e6, -1e6);
    for (const Mesh& m : {far, soup(far)}) {
      StreamBuilder b(v);
      b.addTriangles(m, mv);
      const Frame f = built(b.stream);
      EXPECT_EQ(f.locations.size(), 8u);
      EXPECT_EQ(f.edges.size(), 18u);
      EXPECT_EQ(f.creases, 12u);
      EXPECT_EQ(f.silhouettes, 6u);
      EXPECT_EQ(f.degenerate, 0u);
      for (const Vertex& vx : f.vertices) {
        const Vec3 eye = v3(f.locations[vx.location]);
        EXPECT_NEAR(eye[2], -1e6, 2e3);
      }
      for (size_t i = 0; i < f.screen.size(); ++i) {
        const Vec4 w = windowOf(b.stream.transforms[0], v3(f.locations[f.vertices[i].location]));
        EXPECT_NEAR(f.screen[i][0], w[0], 0.05) << i;
        EXPECT_NEAR(f.screen[i][1], w[1], 0.05) << i;
        EXPECT_NEAR(f.screen[i][2], w[2], 1e-5) << i;
        EXPECT_GE(f.screen[i][2], 0.0f);
        EXPECT_LE(f.screen[i][2], 1.0f);
      }
    }
  }
  {
    SCOPED_TRACE("cube of quads, half-size 1e4, at z = -1e6");
    StreamBuilder b(v);
    addCubeOfQuads(b, translate(0, 0, -1e6) * rot * scale(1e4, 1e4, 1e4));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 8u);
    EXPECT_EQ(f.edges.size(), 18u);
    EXPECT_EQ(f.creases, 12u);
    EXPECT_EQ(f.silhouettes, 6u);
    EXPECT_EQ(f.boundary, 0u);
  }
}

TEST(FrameStability, NearFarRatio1em7) {
  for (auto [near, far] : {std::pair{1e-3, 1e4}, std::pair{1e-4, 1e3}, std::pair{1e-2, 1e5}}) {
    SCOPED_TRACE("near " + std::to_string(near) + " far " + std::to_string(far));
    StreamBuilder b(perspectiveView(near, far));
    addCubeOfQuads(b, genericView(6));
    b.addTriangles(icosphere(2), translate(1, 0.5, -30));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.silhouettes > 6u, true);
    ASSERT_EQ(f.screen.size(), f.vertices.size());
    std::vector<std::pair<double, float>> depth;  // (eye distance, window z)
    for (size_t i = 0; i < f.vertices.size(); ++i) {
      const Vertex& vx = f.vertices[i];
      const Vec3 eye = v3(f.locations[vx.location]);
      const Vec4 w = windowOf(b.stream.transforms[b.stream.batches[vx.batch].transform], eye);
      EXPECT_NEAR(f.screen[i][0], w[0], 1e-2) << i;
      EXPECT_NEAR(f.screen[i][1], w[1], 1e-2) << i;
      EXPECT_NEAR(f.screen[i][3], w[3], 1e-4 * w[3]) << i;
      EXPECT_GT(f.screen[i][3], 0.0f);
      EXPECT_GE(f.screen[i][2], 0.0f);
      EXPECT_LE(f.screen[i][2], 1.0f);
      depth.push_back({-eye[2], f.screen[i][2]});
    }
    std::sort(depth.begin(), depth.end());
    for (size_t i = 1; i < depth.size(); ++i)
      if (depth[i].first > depth[i - 1].first * 1.01) {
        EXPECT_GE(depth[i].second, depth[i - 1].second) << "window z out of order at eye depth " << depth[i].first;
      }
  }
}

// A quad from z = -5 to z = +5 (half behind the eye), a triangle with a
// corner at the eye, points on the eye plane and on the near plane.
TEST(FrameStability, VerticesBehindTheEye) {
  StreamBuilder b(perspectiveView(1.0, 100.0));
  Mesh m;
  m.addPosition(-1, -1, -5);
  m.addPosition(1, -1, -5);
  m.addPosition(1, -1, 5);
  m.addPosition(-1, -1, 5);
  m.addPolygon({0, 1, 2, 3});
  m.addPosition(0, 0, 0);      // 4: the eye
  m.addPosition(1, 0, -3);     // 5
  m.addPosition(0, 1, -3);     // 6
  m.addPosition(2, 0.5, 0);    // 7: on the eye plane
  m.addPosition(0.5, 0.2, -1); // 8: on the near plane
  m.addPosition(3, 3, 10);     // 9: behind
  m.triangles.insert(m.triangles.end(), {4, 5, 6, 7, 8, 9, 9, 5, 7});
  b.addTriangles(m, identity());
  const Frame f = built(b.stream);
  EXPECT_EQ(f.dropped, 0u) << "behind the eye is not NaN: nothing is dropped";
  EXPECT_EQ(f.triangles.size(), 5u);
  EXPECT_EQ(f.locations.size(), 10u);
  ASSERT_EQ(f.screen.size(), f.vertices.size());
  for (size_t i = 0; i < f.vertices.size(); ++i) {
    const Vec3 eye = v3(f.locations[f.vertices[i].location]);
    const auto& s = f.screen[i];
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(s[k])) << i << "," << k;
    if (eye[2] > 0) {
      EXPECT_LT(s[3], 0.0f) << "behind the eye: w < 0, vertex " << i;
    }
    if (eye[2] == 0) {
      EXPECT_LE(s[3], 0.0f) << "on the eye plane: w <= 0, vertex " << i;
    }
    if (eye[2] < -1.0 - 1e-6) {
      EXPECT_NEAR(s[3], -eye[2], 1e-6) << "in front of the near plane: the clip w, vertex " << i;
    }
  }
  // Facing is still defined for the faces that reach behind the eye.
  EXPECT_EQ(f.edges.size(), 5u + 3u + 3u + 2u);
}

// Segments crossing the near plane: clipScreenSegment gives the visible part.
TEST(FrameStability, TrianglesCrossingTheNearPlane) {
  const double near = 1.0;
  StreamBuilder b(perspectiveView(near, 100.0));
  Mesh m;
  m.addPosition(0, 0, -5);   // 0 in front
  m.addPosition(0, 2, 5);    // 1 behind
  m.addPosition(2, 0, -3);   // 2 in front
  m.addPosition(1, 1, 3);    // 3 behind
  m.addPosition(0, 0, 0);    // 4 at the eye
  m.addPosition(-1, 0, -1);  // 5 on the near plane
  m.triangles = {0, 1, 2, 1, 3, 2};
  m.lines = {0, 1, 1, 0, 1, 3, 0, 2, 0, 4, 5, 1};
  b.add(m, identity());
  const Frame f = built(b.stream);
  ASSERT_EQ(f.segments.size(), 6u);
  const Transform& t = b.stream.transforms[0];
  auto clip = [&](size_t seg, std::array<float, 3>& a, std::array<float, 3>& c) {
    return clipScreenSegment(b.stream, f, f.segments[seg].v[0], f.segments[seg].v[1], a, c);
  };
  auto expectAt = [&](const std::array<float, 3>& got, const Vec3& eye, const char* what) {
    const Vec4 w = windowOf(t, eye);
    EXPECT_NEAR(got[0], w[0], 1e-2) << what;
    EXPECT_NEAR(got[1], w[1], 1e-2) << what;
    EXPECT_NEAR(got[2], w[2], 1e-5) << what;
  };
  std::array<float, 3> a{}, c{};
  // 0 -> 1 crosses z = -1 at (0, 0.8, -1).
  ASSERT_TRUE(clip(0, a, c));
  expectAt(a, {0, 0, -5}, "front end");
  expectAt(c, {0, 0.8, -1}, "clipped end");
  EXPECT_NEAR(c[2], t.depth_range[0], 1e-5) << "the clipped end lies on the near plane";
  // The same segment the other way round.
  ASSERT_TRUE(clip(1, a, c));
  expectAt(a, {0, 0.8, -1}, "clipped start");
  expectAt(c, {0, 0, -5}, "front end");
  // Both ends behind the eye: nothing.
  EXPECT_FALSE(clip(2, a, c));
  // Both in front: the vertices' own screen positions.
  ASSERT_TRUE(clip(3, a, c));
  expectAt(a, {0, 0, -5}, "0");
  expectAt(c, {2, 0, -3}, "2");
  // To the eye itself: clipped at the near plane, at (0, 0, -1).
  ASSERT_TRUE(clip(4, a, c));
  expectAt(c, {0, 0, -1}, "clipped at the eye");
  // From the near plane to behind: at most a point, never NaN.
  if (clip(5, a, c))
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(std::isfinite(a[k]) && std::isfinite(c[k]));
    }
  for (const auto& s : f.screen)
    for (float x : s) EXPECT_TRUE(std::isfinite(x));
  EXPECT_EQ(f.dropped, 0u);
  EXPECT_EQ(f.edges.size(), 7u);
}

// Two slivers (aspect 1e6) on a shared long edge: folded at 90 degrees (a
// crease), or flat (none); their normals exact.
TEST(FrameStability, SliversAspect1e6) {
  for (bool folded : {true, false}) {
    SCOPED_TRACE(folded ? "folded" : "flat");
    Mesh m;
    m.addPosition(0, 0, 0);
    m.addPosition(1, 0, 0);
    m.addPosition(0.25, 1e-6, 0);
    if (folded) m.addPosition(0.75, 0, 1e-6);
    else m.addPosition(0.75, -1e-6, 0);
    m.triangles = {0, 1, 2, 1, 0, 3};
    StreamBuilder b(orthoView(2.0));
    b.addTriangles(m, identity());
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 4u);
    EXPECT_EQ(f.degenerate, 0u);
    for (const Triangle& t : f.triangles) EXPECT_FALSE(t.flags & (kTriangleZeroArea | kTriangleDegenerate));
    ASSERT_EQ(f.face_normals.size(), 2u);
    EXPECT_NEAR(f.face_normals[0][2], 1.0, 1e-5);
    if (folded) {
      EXPECT_NEAR(f.face_normals[1][1], 1.0, 1e-5);
    } else {
      EXPECT_NEAR(f.face_normals[1][2], 1.0, 1e-5);
    }
    EXPECT_EQ(f.creases, folded ? 1u : 0u);
    EXPECT_EQ(f.boundary, 4u);
  }
}

TEST(FrameStability, ZeroAreaTriangles) {
  Mesh m = grid(4, 4);
  const size_t grid_tris = m.triangleCount();
  m.triangles.insert(m.triangles.end(), {0, 1, 2});  // collinear along the bottom row
  // Collinear up to float rounding, not axis-aligned.
  const uint32_t a = m.addPosition(0.1, 0.3, 0.7), c = m.addPosition(0.2, 0.6, 1.4), d = m.addPosition(0.3, 0.9, 2.1);
  m.triangles.insert(m.triangles.end(), {a, c, d});
  StreamBuilder b;
  b.addTriangles(m, translate(0, 0, -5) * rotate(20, 1, 0, 0));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.triangles.size(), grid_tris + 2);
  EXPECT_TRUE(f.triangles[grid_tris].flags & kTriangleZeroArea);
  EXPECT_EQ(f.face_normals[grid_tris], (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(f.degenerate, 0u);
  // The flat grid's corner normals are untouched by the zero-area neighbour.
  for (size_t t = 0; t < grid_tris; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_GT(dot(v3(f.corner_normals[3 * t + k]), v3(f.face_normals[t])), 1 - 1e-5);
}

TEST(FrameStability, RepeatedAndDuplicateTriangles) {
  {
    SCOPED_TRACE("quad plus copies of its first triangle");
    Mesh m = quad();
    m.triangles.insert(m.triangles.end(), {0, 1, 2});  // repeated in the same batch
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -5));
    Mesh moved = transformed(quad(), translate(0, 0, -5));
    moved.triangles = {0, 1, 2, 0, 2, 1};  // again under another modelview, once reversed
    b.addTriangles(moved, identity());
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 4u);
    EXPECT_EQ(f.triangles.size(), 5u);
    EXPECT_EQ(f.degenerate, 0u);
    ASSERT_EQ(f.edges.size(), 5u);
    std::multiset<uint32_t> counts;
    for (const Edge& e : f.edges) counts.insert(e.face_count);
    EXPECT_EQ(counts, (std::multiset<uint32_t>{1, 1, 4, 4, 5}));
    EXPECT_EQ(f.boundary, 2u);
    EXPECT_EQ(f.nonmanifold, 3u);
    for (const Edge& e : f.edges)
      if (e.face_count >= 3) {
        EXPECT_FALSE(e.flags & kEdgeSilhouette);
      }
  }
  {
    SCOPED_TRACE("one triangle twice");
    Mesh m;
    m.addPosition(0, 0, 0);
    m.addPosition(1, 0, 0);
    m.addPosition(0, 1, 0);
    m.triangles = {0, 1, 2, 0, 1, 2};
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -4));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.edges.size(), 3u);
    for (const Edge& e : f.edges) EXPECT_EQ(e.face_count, 2u);
    EXPECT_EQ(f.boundary, 0u);
    EXPECT_EQ(f.nonmanifold, 0u);
  }
  {
    SCOPED_TRACE("a closed mesh drawn twice");
    StreamBuilder b;
    b.addTriangles(icosphere(1), translate(0, 0, -5));
    b.addTriangles(icosphere(1), translate(0, 0, -5));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 42u);
    EXPECT_EQ(f.edges.size(), 120u);
    EXPECT_EQ(f.nonmanifold, 120u);
  }
}

// The heightfield with one vertex's position (x, y, z or w) NaN or Inf: the
// triangles using it are dropped and counted, the rest as if they were never
// drawn.
TEST(FrameStability, NaNAndInfPositions) {
  const Mesh clean = heightfield(5, 5, 0.3);
  const uint32_t bad = 8;
  Mesh rest = clean;
  rest.triangles.clear();
  size_t using_bad = 0;
  for (size_t t = 0; t < clean.triangleCount(); ++t) {
    const uint32_t* c = &clean.triangles[3 * t];
    if (c[0] == bad || c[1] == bad || c[2] == bad) ++using_bad;
    else rest.triangles.insert(rest.triangles.end(), c, c + 3);
  }
  ASSERT_GT(using_bad, 0u);
  const Mat4 mv = translate(0, 0, -4) * rotate(-50, 1, 0, 0);
  StreamBuilder rb;
  rb.addTriangles(rest, mv);
  const Frame ref = built(rb.stream);
  for (float value : {kNaN, kInf, -kInf})
    for (int component = 0; component < 4; ++component) {
      SCOPED_TRACE("value " + std::to_string(value) + " in component " + std::to_string(component));
      Mesh m = clean;
      m.w.assign(m.positions.size(), 1.0f);
      if (component < 3) m.positions[bad][component] = value;
      else m.w[bad] = value;
      // Lines and points through the bad vertex are dropped too.
      m.lines = {bad, 0, 30, 31};  // 30-31: a top-row grid edge, far from the bad vertex
      m.points = {bad, 3};
      StreamBuilder b;
      b.add(m, mv);
      const Frame f = built(b.stream);
      EXPECT_EQ(f.dropped, using_bad + 2);
      EXPECT_EQ(f.triangles.size(), rest.triangleCount());
      EXPECT_EQ(f.segments.size(), 1u);
      EXPECT_EQ(f.points.size(), 1u);
      // The segment 30-31 is a grid edge: drawn, the rest as in the reference.
      Frame g = f;
      for (Edge& e : g.edges) e.flags &= ~uint32_t(kEdgeDrawn);
      expectSameEdges(ref, g, 1e-5);
      EXPECT_EQ(f.silhouettes, ref.silhouettes);
      EXPECT_EQ(f.creases, ref.creases);
      EXPECT_EQ(f.boundary, ref.boundary);
    }
}

// w = 0 (a point at infinity) or a finite coordinate that overflows in eye
// space: no Inf reaches the frame; the primitive is dropped.
TEST(FrameStability, PositionsThatOverflowInEyeSpace) {
  const Mesh clean = grid(3, 3);
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(variant);
    Mesh m = clean;
    Mat4 mv = translate(0, 0, -4);
    if (variant == 0) {
      m.w.assign(m.positions.size(), 1.0f);
      m.w[5] = 0.0f;
    } else if (variant == 1) {
      m.positions[5][0] = 3e38f;
      mv = translate(0, 0, -4) * scale(10, 10, 10);
    } else {
      m.positions[5] = {3e38f, 3e38f, 3e38f};
    }
    StreamBuilder b;
    b.addTriangles(m, mv);
    const Frame f = built(b.stream);
    std::string where;
    EXPECT_TRUE(allFinite(f, &where)) << where;
    size_t using5 = 0;
    for (uint32_t i : m.triangles) using5 += i == 5;
    if (variant < 2) {
      EXPECT_EQ(f.dropped, using5);
    }
    EXPECT_EQ(f.triangles.size() + f.dropped, m.triangleCount());
  }
}

// NaN or Inf in a normal: never NaN out; the positions' edges are unaffected.
TEST(FrameStability, NaNAndInfNormals) {
  Mesh clean = heightfield(4, 4, 0.2);
  clean.normals.assign(clean.positions.size(), {0, 0, 1});
  StreamBuilder cb;
  cb.addTriangles(clean, translate(0, 0, -4));
  const Frame ref = built(cb.stream);
  for (float value : {kNaN, kInf, -kInf}) {
    SCOPED_TRACE(value);
    Mesh m = clean;
    m.normals[6] = {value, 0, 1};
    m.normals[7] = {value, value, value};
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -4));
    const Frame f = built(b.stream);
    std::string where;
    EXPECT_TRUE(allFinite(f, &where)) << where;
    EXPECT_EQ(f.triangles.size() + f.dropped, clean.triangleCount());
    if (f.dropped == 0) {
      expectSameEdges(ref, f, 1e-5);
    }
  }
}

TEST(FrameStability, SingularModelview) {
  {
    SCOPED_TRACE("z collapsed");
    StreamBuilder b;
    b.addTriangles(coloredCube(), translate(0, 0, -5) * scale(1, 1, 0));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 4u);
    EXPECT_EQ(f.degenerate, 8u);
    EXPECT_EQ(f.edges.size(), 5u);
    EXPECT_EQ(f.nonmanifold, 1u);
    EXPECT_EQ(f.boundary, 0u);
    // Side normals collapse to zero; the caps' stay along z (or zero).
    for (const Vertex& v : f.vertices) {
      ASSERT_LT(v.normal, f.normals.size());
      const auto& n = f.normals[v.normal];
      EXPECT_EQ(n[0], 0.0f);
      EXPECT_EQ(n[1], 0.0f);
    }
    for (size_t t = 0; t < f.triangles.size(); ++t)
      if (!(f.triangles[t].flags & kTriangleDegenerate)) {
        EXPECT_NEAR(std::fabs(f.face_normals[t][2]), 1.0, 1e-6);
      }
  }
  {
    SCOPED_TRACE("all to one point");
    Mat4 mv{};
    mv[14] = -5;
    mv[15] = 1;
    StreamBuilder b;
    b.addTriangles(coloredCube(), mv);
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), 1u);
    EXPECT_EQ(f.degenerate, 12u);
    EXPECT_TRUE(f.edges.empty());
    for (const auto& n : f.normals) EXPECT_EQ(n, (std::array<float, 3>{0, 0, 0}));
  }
  {
    SCOPED_TRACE("the zero matrix (w = 0)");
    StreamBuilder b;
    b.addTriangles(coloredCube(), Mat4{});
    const Frame f = built(b.stream);
    std::string where;
    EXPECT_TRUE(allFinite(f, &where)) << where;
    EXPECT_EQ(f.dropped, 12u);
  }
}

// Mirrored data under a mirroring modelview gives the clean eye-space
// geometry with every winding reversed: the same edges, silhouettes and
// creases as the clean mesh. A plain mirror of the (mirror-symmetric)
// icosphere gives the same eye-space mesh reversed: the same again.
TEST(FrameStability, MirroredModelview) {
  const Mat4 view = translate(0.3, -0.2, -6) * rotate(33, 1, 0.5, 0.1);
  struct Case {
    const char* name;
    Mesh mesh;
  };
  for (const Case& c : {Case{"cube", cube()}, Case{"icosphere", icosphere(2)}, Case{"torus", torus(24, 12)},
                        Case{"heightfield", heightfield(10, 8, 0.5)}})
    for (const Vec3& mirror : {Vec3{-1, 1, 1}, Vec3{1, 1, -1}, Vec3{-1, -1, -1}}) {
      SCOPED_TRACE(std::string(c.name) + " mirrored " + std::to_string(mirror[0]) + "," + std::to_string(mirror[1]) +
                   "," + std::to_string(mirror[2]));
      StreamBuilder clean;
      clean.addTriangles(c.mesh, view);
      const Frame ref = built(clean.stream, options(kNeedAll, 30.0));
      if (std::string(c.name) != "heightfield") {
        EXPECT_GT(ref.silhouettes, 0u);
      }
      const Mat4 m = scale(mirror[0], mirror[1], mirror[2]);
      StreamBuilder mirrored;
      mirrored.addTriangles(transformed(c.mesh, m), view * m);
      const Frame f = built(mirrored.stream, options(kNeedAll, 30.0));
      expectSameEdges(ref, f, 1e-5);
      EXPECT_EQ(f.silhouettes, ref.silhouettes);
      EXPECT_EQ(f.creases, ref.creases);
    }
  {
    SCOPED_TRACE("icosphere under a plain mirror");
    StreamBuilder clean;
    clean.addTriangles(icosphere(2), view);
    const Frame ref = built(clean.stream, options(kNeedAll, 30.0));
    StreamBuilder mirrored;
    mirrored.addTriangles(icosphere(2), view * scale(-1, 1, 1));
    expectSameEdges(ref, built(mirrored.stream, options(kNeedAll, 30.0)), 1e-5);
  }
}

// Normals under a non-uniform scale: the cofactor (inverse transpose up to
// scale), normalized; face normals follow the transformed geometry.
TEST(FrameStability, NonUniformlyScaledModelview) {
  for (const Vec3& sc : {Vec3{3, 1, 0.2}, Vec3{1e3, 1, 1e-3}, Vec3{-2, 0.5, 1}}) {
    SCOPED_TRACE(std::to_string(sc[0]) + "," + std::to_string(sc[1]) + "," + std::to_string(sc[2]));
    const Mesh m = icosphere(2);
    const Mat4 mv = translate(0, 0, -8) * rotate(25, 0.2, 1, 0) * scale(sc[0], sc[1], sc[2]);
    StreamBuilder b(perspectiveView(0.01, 1e4));
    b.addTriangles(m, mv);
    const Frame f = built(b.stream);
    // A 1e6:1 squash brings the sphere's front and back corners within the
    // eye-space welding tolerance (1e-6 of the extent, and a few float ulps
    // of the coordinates), where they weld, as eye-space welding should:
    // its per-vertex normals are no longer one corner's.
    if (sc[0] == 1e3) {
      EXPECT_LT(f.locations.size(), m.positions.size());
      continue;
    }
    EXPECT_EQ(f.locations.size(), m.positions.size());
    const Frame& f_checked = f;
    // The expected normal of each object-space vertex.
    const Mesh expected = transformed(m, mv);
    for (size_t i = 0; i < m.positions.size(); ++i) {
      const Vec3 eye = eyeOfVertex(b.stream, 0, uint32_t(i));
      uint32_t best = kNone;
      double best_d = 1e300;
      for (size_t l = 0; l < f_checked.locations.size(); ++l) {
        const double d = norm(sub(v3(f_checked.locations[l]), eye));
        if (d < best_d) {
          best_d = d;
          best = uint32_t(l);
        }
      }
      ASSERT_NE(best, kNone);
      for (const Vertex& v : f_checked.vertices)
        if (v.location == best) {
          ASSERT_LT(v.normal, f_checked.normals.size());
          EXPECT_LT(angleBetween(v3(f_checked.normals[v.normal]), v3(expected.normals[i])), 1e-5) << "vertex " << i;
        }
    }
    if (sc[0] == 1e3) continue;  // a 1e6:1 squash: float locations cannot pin its face normals
    // Face normals from the eye-space corners.
    for (size_t t = 0; t < f.triangles.size(); ++t) {
      Vec3 p[3];
      for (int k = 0; k < 3; ++k) p[k] = v3(f.locations[f.vertices[f.triangles[t].v[k]].location]);
      const Vec3 n = normalized(cross(sub(p[1], p[0]), sub(p[2], p[0])));
      EXPECT_GT(std::fabs(dot(n, v3(f.face_normals[t]))), 1 - 1e-5) << "triangle " << t;
    }
    const Reference r = bruteForce(b.stream, 60.0, 1e-5 * extentOf(f));
    const std::vector<uint32_t> map = matchToReference(r, f, 1e-5 * extentOf(f));
    std::set<EdgeKey> sil = edgeSet(f, kEdgeSilhouette, &map), want = r.silhouettes;
    for (const EdgeKey& e : r.ambiguous_silhouette) {
      sil.erase(e);
      want.erase(e);
    }
    EXPECT_EQ(sil, want);
  }
}

// The frame location nearest an eye-space point.
uint32_t nearestLocation(const Frame& f, const Vec3& p) {
  uint32_t best = kNone;
  double best_d = 1e300;
  for (size_t l = 0; l < f.locations.size(); ++l) {
    const double d = norm(sub(v3(f.locations[l]), p));
    if (d < best_d) {
      best_d = d;
      best = uint32_t(l);
    }
  }
  return best;
}

// Zero, tiny, huge and denormal normals: unit or zero, never NaN; zero stays zero.
TEST(FrameStability, ZeroNormals) {
  Mesh m;
  for (int i = 0; i < 6; ++i) m.addPosition(i, (i % 2) * 1.0, 0);
  m.triangles = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
  m.normals = {{0, 0, 0}, {1e-30f, 0, 0}, {1e30f, 1e30f, 0}, {1e-40f, 0, 0}, {0, 0, 1}, {-0.0f, 0, -0.0f}};
  for (const Vec3& sc : {Vec3{1, 1, 1}, Vec3{2, 1, 1e-6}, Vec3{1e7, 1e7, 1e7}, Vec3{1e-6, 1e-6, 1e-6}}) {
    SCOPED_TRACE("scale " + std::to_string(sc[0]) + "," + std::to_string(sc[1]) + "," + std::to_string(sc[2]));
    const double u = std::max({sc[0], sc[1], sc[2]});
    const Mat4 mv = translate(-2 * u, 0, -6 * u) * scale(sc[0], sc[1], sc[2]);
    StreamBuilder b;
    b.addTriangles(m, mv);
    const Frame f = built(b.stream);
    std::string where;
    EXPECT_TRUE(allFinite(f, &where)) << where;
    EXPECT_EQ(f.triangles.size(), 4u);
    EXPECT_EQ(f.dropped, 0u);
    const Mesh expected = transformed(m, mv);
    for (uint32_t i = 0; i < 6; ++i) {
      const uint32_t l = nearestLocation(f, eyeOfVertex(b.stream, 0, i));
      for (const Vertex& v : f.vertices) {
        if (v.location != l) continue;
        ASSERT_LT(v.normal, f.normals.size());
        const Vec3 n = v3(f.normals[v.normal]);
        if (i == 0 || i == 5) {
          EXPECT_EQ(norm(n), 0.0) << "a zero normal stays zero (vertex " << i << ")";
        } else if (i == 4 || i == 2) {
          EXPECT_LT(angleBetween(n, v3(expected.normals[i])), 1e-5) << "vertex " << i;
        } else if (norm(n) != 0.0) {
          EXPECT_LT(angleBetween(n, v3(expected.normals[i])), 1e-5) << "vertex " << i;
        }
      }
    }
  }
}

// Dihedral angles within 1e-6 rad of 0 and of pi, against thresholds on
// either side: atan2 resolves them, acos would not.
TEST(FrameStability, DihedralAnglesNear0AndPi) {
  const double eps = 1e-6;
  // Shared edge O-Y along the y axis; tri1 (O, Y, A) in z = 0, normal -z.
  auto stream = [&](double fold, bool flip) {
    Mesh m;
    m.addPosition(0, 0, 0);
    m.addPosition(0, 1, 0);
    m.addPosition(1, 0.5, 0);
    m.addPosition(2 * std::cos(fold), 0.5, fold == kPi ? 0.0 : 2 * std::sin(fold));
    m.triangles = {0, 1, 2, 1, 0, 3};
    if (flip) flipTriangle(m, 1);
    StreamBuilder b(orthoView(3.0));
    b.addTriangles(m, identity());
    return b.stream;
  };
  auto crease = [&](double fold, bool flip, double threshold_rad) {
    const Stream s = stream(fold, flip);
    const Frame f = built(s, options(kNeedAll, degrees(threshold_rad)));
    EXPECT_EQ(f.locations.size(), 4u);
    EXPECT_EQ(f.edges.size(), 5u);
    for (const Edge& e : f.edges)
      if (e.face_count == 2) return bool(e.flags & kEdgeCrease);
    ADD_FAILURE() << "no shared edge";
    return false;
  };
  for (bool flip : {false, true}) {
    SCOPED_TRACE(flip ? "inconsistent winding" : "consistent winding");
    // Nearly flat: the dihedral angle is eps (B on the far side of the edge, tilted by eps).
    EXPECT_TRUE(crease(kPi - eps, flip, eps / 2));
    EXPECT_FALSE(crease(kPi - eps, flip, 2 * eps));
    EXPECT_TRUE(crease(kPi - eps, flip, 0.0));
    EXPECT_FALSE(crease(kPi, flip, 0.0)) << "exactly flat is not above a zero threshold";
    // Nearly folded onto itself: the dihedral angle is pi - eps.
    EXPECT_TRUE(crease(eps, flip, kPi - 2 * eps));
    EXPECT_FALSE(crease(eps, flip, kPi - eps / 2));
    EXPECT_TRUE(crease(eps, flip, kPi / 2));
  }
}

// Points on (and straddling) hash-cell boundaries of many candidate cell
// sizes: pairs at half the tolerance weld, pairs at 10x never do.
TEST(FrameStability, PointsOnHashCellBoundaries) {
  for (double tol : {1e-6, 1e-4}) {
    SCOPED_TRACE("tolerance " + std::to_string(tol));
    // The cube [-1,1]^3 sets the extent (2 per axis, 2*sqrt(3) diagonally).
    const double near_d = 0.5 * tol * 2.0;               // 0.5 * tolerance * extent (per axis)
    const double far_d = 10.0 * tol * 2.0 * std::sqrt(3.0);  // 10x, for any reading of "extent"
    Mesh pts;
    std::vector<bool> should_weld;
    auto pair = [&](const Vec3& c, const Vec3& dir, double d, bool weld) {
      const Vec3 u = normalized(dir);
      pts.addPosition(c[0] - u[0] * d / 2, c[1] - u[1] * d / 2, c[2] - u[2] * d / 2);
      pts.addPosition(c[0] + u[0] * d / 2, c[1] + u[1] * d / 2, c[2] + u[2] * d / 2);
      should_weld.push_back(weld);
    };
    int slot = 0;
    // Distinct, well separated places on a coarse lattice (multiples of 1/8),
    // each offset by a multiple of 2^-j: a boundary of every power-of-two
    // cell size up to 2^-j in every axis.
    auto place = [&](int j) {
      const int s = slot++;
      const double h = std::ldexp(1.0, -j);
      return Vec3{-0.875 + 0.125 * (s % 15) + h, -0.875 + 0.125 * ((s / 15) % 15) + h, -0.875 + 0.125 * (s / 225) + h};
    };
    const Vec3 dirs[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {1, -1, 0}};
    for (int j = 4; j <= 24; ++j)
      for (const Vec3& dir : dirs) {
        pair(place(j), dir, near_d, true);
        pair(place(j), dir, far_d, false);
      }
    // Exactly on a boundary, against its float neighbour.
    for (int j = 4; j <= 24; ++j) {
      const Vec3 c = place(j);
      pts.addPosition(c[0], c[1], c[2]);
      pts.positions.push_back({std::nextafter(float(c[0]), 2.0f), float(c[1]), std::nextafter(float(c[2]), -2.0f)});
      should_weld.push_back(true);
    }
    // Random pairs, anywhere relative to any grid.
    Rng rng(uint64_t(tol * 1e9));
    for (int i = 0; i < 150; ++i) {
      const Vec3 dir{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1) + 1e-3};
      pair(place(4) , dir, (i % 2) ? far_d : near_d, !(i % 2));
    }
    ASSERT_LT(slot, 15 * 15 * 15);
    for (uint32_t i = 0; i < pts.positions.size(); ++i) pts.points.push_back(i);
    StreamBuilder b(orthoView(2.0));
    b.addTriangles(cube(), identity());
    b.add(pts, identity());
    const Frame f = built(b.stream, options(kNeedLocations, 60.0, tol));
    ASSERT_EQ(f.points.size(), pts.positions.size());
    int wrong_weld = 0, wrong_split = 0;
    for (size_t i = 0; i < should_weld.size(); ++i) {
      const bool welded = f.vertices[f.points[2 * i]].location == f.vertices[f.points[2 * i + 1]].location;
      if (welded != should_weld[i]) {
        (should_weld[i] ? wrong_split : wrong_weld)++;
        if (wrong_split + wrong_weld <= 10)
          ADD_FAILURE() << "pair " << i << " at (" << pts.positions[2 * i][0] << ", " << pts.positions[2 * i][1] << ", "
                        << pts.positions[2 * i][2] << ") " << (should_weld[i] ? "did not weld" : "welded");
      }
    }
    EXPECT_EQ(wrong_split, 0) << "pairs within half the tolerance left apart";
    EXPECT_EQ(wrong_weld, 0) << "pairs at 10x the tolerance welded";
    EXPECT_EQ(f.locations.size(), 8 + 2 * std::count(should_weld.begin(), should_weld.end(), false) +
                                      std::count(should_weld.begin(), should_weld.end(), true));
  }
}

// The same scene scaled by 1e-4 and 1e+6 (in the data or in the modelview)
// welds identically.
TEST(FrameStability, WeldIsScaleInvariant) {
  for (double tol : {1e-6, 1e-4}) {
    Mesh m = cube();
    Rng rng(7);
    for (int i = 0; i < 60; ++i) {
      const Vec3 c{rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9)};
      const Vec3 u = normalized({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      const double d = (i % 2) ? 30 * tol * 2 * std::sqrt(3.0) : 0.4 * tol * 2;
      const uint32_t a = m.addPosition(c[0], c[1], c[2]);
      const uint32_t q = m.addPosition(c[0] + u[0] * d, c[1] + u[1] * d, c[2] + u[2] * d);
      m.points.insert(m.points.end(), {a, q});
    }
    auto partition = [&](double s, bool in_data) {
      StreamBuilder b(orthoView(2.0 * s, -100 * s, 100 * s));
      if (in_data) b.add(transformed(m, scale(s, s, s)), identity());
      else b.add(m, scale(s, s, s));
      const Frame f = built(b.stream, options(kNeedLocations | kNeedEdges, 60.0, tol));
      return std::make_pair(locationPartition(f), f.edges.size());
    };
    const auto ref = partition(1.0, false);
    for (bool in_data : {false, true})
      for (double s : {1e-4, 1e6, 1.0 / 3.0, 1e-6, 1e7}) {
        SCOPED_TRACE("tolerance " + std::to_string(tol) + (in_data ? " data" : " modelview") + " scale " + std::to_string(s));
        EXPECT_EQ(partition(s, in_data), ref);
      }
  }
}

// 10 million triangles in one frame (1 million under AddressSanitizer): a
// flat grid, counts asserted.
TEST(FrameStability, TenMillionTriangles) {
#if defined(__SANITIZE_ADDRESS__)
  const uint32_t n = 708;  // 1,002,528 triangles
#else
  const uint32_t n = 2237;  // 10,008,338 triangles
#endif
  StreamBuilder b;
  b.stream.states.push_back(RenderState{});
  Batch batch;
  batch.primitive = Primitive::Triangles;
  batch.vertex_count = (n + 1) * (n + 1);
  batch.index_count = 6 * n * n;
  batch.transform = b.transform(translate(0, 0, -2.5));
  b.stream.data.resize(size_t(4) * batch.vertex_count);
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= n; ++i) {
      float* v = &b.stream.data[size_t(4) * (j * (n + 1) + i)];
      v[0] = -1.0f + 2.0f * float(i) / float(n);
      v[1] = -1.0f + 2.0f * float(j) / float(n);
      v[2] = 0.0f;
      v[3] = 1.0f;
    }
  b.stream.indices.resize(batch.index_count);
  uint32_t* idx = b.stream.indices.data();
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, c = a + 1, d = a + n + 2, e = a + n + 1;
      *idx++ = a;
      *idx++ = c;
      *idx++ = d;
      *idx++ = a;
      *idx++ = d;
      *idx++ = e;
    }
  b.stream.batches.push_back(batch);
  const BuildOptions o = options(kNeedAll & ~uint32_t(kNeedSmoothNormals | kNeedVertexNormals));
  Frame f;
  const auto start = std::chrono::steady_clock::now();
  buildFrame(b.stream, o, f);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("%u triangles built in %.0f ms:", 2 * n * n, ms);
  for (const StepTime& t : f.times) std::printf(" %s %.0f", t.step.c_str(), t.ms);
  std::printf("\n");
  const uint64_t nn = uint64_t(n) * n;
  EXPECT_EQ(f.triangles.size(), 2 * nn);
  EXPECT_EQ(f.locations.size(), uint64_t(n + 1) * (n + 1));
  EXPECT_EQ(f.edges.size(), 3 * nn + 2 * n);
  EXPECT_EQ(f.boundary, 4u * n);
  EXPECT_EQ(f.nonmanifold, 0u);
  EXPECT_EQ(f.silhouettes, 0u);
  EXPECT_EQ(f.creases, 0u);
  EXPECT_EQ(f.degenerate, 0u);
  EXPECT_EQ(f.dropped, 0u);
  EXPECT_EQ(f.objects.size(), 1u);
  EXPECT_EQ(f.screen.size(), f.vertices.size());
  EXPECT_EQ(checkFrame(f), "");
}

}  // namespace
}  // namespace restyle::scene
