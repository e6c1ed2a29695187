// Tests of the Frame builder (scene/frame.h, scene/build.cpp) on hand-built
// meshes with the expected arrays written out: needs, welding, vertices,
// degenerate triangles, edges and their flags, segments, normals, screen
// positions, objects and the cache. Every built frame goes through
// checkFrame() and our own invariant checker (frame_testing.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "scene/frame.h"
#include "tests/unit/frame_expect.h"
#include "tests/unit/frame_testing.h"

namespace restyle::scene {
namespace {

using namespace restyle::scene::testing;

// Builds and checks the frame's soundness.
Frame built(const Stream& s, const BuildOptions& o = options(), FrameCache* cache = nullptr) {
  EXPECT_EQ(validate(s), "") << "the test built a bad stream";
  Frame f;
  buildFrame(s, o, f, cache);
  EXPECT_EQ(soundness(s, f, o), "");
  return f;
}

// The index of the location nearest p (kNone if none within tol).
uint32_t locationAt(const Frame& f, const Vec3& p, double tol = 1e-4) {
  uint32_t best = kNone;
  double best_d = tol;
  for (size_t i = 0; i < f.locations.size(); ++i) {
    const double d = norm(sub(v3(f.locations[i]), p));
    if (d <= best_d) {
      best_d = d;
      best = uint32_t(i);
    }
  }
  return best;
}

// The edge joining the locations nearest a and b, or null.
const Edge* edgeAt(const Frame& f, const Vec3& a, const Vec3& b) {
  const uint32_t la = locationAt(f, a), lb = locationAt(f, b);
  if (la == kNone || lb == kNone) return nullptr;
  for (const Edge& e : f.edges)
    if (e.location[0] == std::min(la, lb) && e.location[1] == std::max(la, lb)) return &e;
  return nullptr;
}

Vec3 eyeOf(const Mat4& mv, const Vec3& p) {
  const Vec4 q = apply(mv, {p[0], p[1], p[2], 1.0});
  return {q[0] / q[3], q[1] / q[3], q[2] / q[3]};
}

// Window coordinates of an eye-space point under a view (double).
Vec4 windowOf(const View& v, const Vec3& eye) {
  const Vec4 c = apply(v.projection, {eye[0], eye[1], eye[2], 1.0});
  const double x = c[0] / c[3], y = c[1] / c[3], z = c[2] / c[3];
  return {v.viewport[0] + (x + 1) * 0.5 * v.viewport[2], v.viewport[1] + (y + 1) * 0.5 * v.viewport[3],
          v.depth_range[0] + (z + 1) * 0.5 * (v.depth_range[1] - v.depth_range[0]), c[3]};
}

// ---------------------------------------------------------------------------
// Needs

TEST(FrameNeeds, NamesRoundTrip) {
  std::set<std::string> names;
  for (uint32_t i = 0; i < kNeedCount; ++i) {
    const char* n = needName(i);
    ASSERT_NE(n, nullptr) << i;
    EXPECT_STRNE(n, "") << i;
    names.insert(n);
    uint32_t needs = 0;
    std::string error;
    EXPECT_TRUE(parseNeeds(n, needs, error)) << n << ": " << error;
    EXPECT_EQ(needs & (1u << i), 1u << i) << n;
    EXPECT_EQ(closeNeeds(needs), closeNeeds(1u << i)) << n;
  }
  EXPECT_EQ(names.size(), kNeedCount) << "need names are not distinct";
  uint32_t needs = 0;
  std::string error;
  EXPECT_TRUE(parseNeeds("all", needs, error)) << error;
  EXPECT_EQ(needs, uint32_t(kNeedAll));
  const std::string pair = std::string(needName(1)) + "," + needName(3);  // edges,silhouettes
  needs = 0;
  EXPECT_TRUE(parseNeeds(pair, needs, error)) << error;
  EXPECT_EQ(closeNeeds(needs), closeNeeds(kNeedEdges | kNeedSilhouettes));
  error.clear();
  EXPECT_FALSE(parseNeeds("edges,no-such-step", needs, error));
  EXPECT_NE(error, "");
}

TEST(FrameNeeds, CloseNeedsAddsWhatStepsAreComputedFrom) {
  for (uint32_t n = 0; n <= kNeedAll; ++n) {
    const uint32_t c = closeNeeds(n);
    EXPECT_EQ(c & n, n) << n;
    EXPECT_TRUE(c & kNeedLocations) << n;
    EXPECT_EQ(closeNeeds(c), c) << "not idempotent for " << n;
    EXPECT_EQ(c & ~uint32_t(kNeedAll), 0u) << n;
  }
  for (uint32_t need : {kNeedSilhouettes, kNeedCreases}) {
    EXPECT_TRUE(closeNeeds(need) & kNeedEdges) << need;
    EXPECT_TRUE(closeNeeds(need) & kNeedFaceNormals) << need;
  }
  EXPECT_TRUE(closeNeeds(kNeedSmoothNormals) & kNeedFaceNormals);
  EXPECT_EQ(closeNeeds(kNeedLocations), uint32_t(kNeedLocations));
}

TEST(FrameNeeds, LocationsOnlyBuildsNoEdges) {
  StreamBuilder b;
  addCubeOfQuads(b, genericView());
  const BuildOptions o = options(kNeedLocations);
  const Frame f = built(b.stream, o);
  EXPECT_EQ(f.computed, uint32_t(kNeedLocations));
  EXPECT_EQ(f.locations.size(), 8u);
  EXPECT_EQ(f.triangles.size(), 12u);
  EXPECT_TRUE(f.edges.empty());
  EXPECT_TRUE(f.edge_faces.empty());
  EXPECT_TRUE(f.face_normals.empty());
  EXPECT_TRUE(f.corner_normals.empty());
  EXPECT_TRUE(f.screen.empty());
  EXPECT_TRUE(f.objects.empty());
  for (const Triangle& t : f.triangles) EXPECT_EQ(t.edge, (std::array<uint32_t, 3>{kNone, kNone, kNone}));
  EXPECT_FALSE(f.times.empty()) << "the frame should list how long its steps took";
  for (const StepTime& t : f.times) {
    EXPECT_NE(t.step, "");
    EXPECT_TRUE(std::isfinite(t.ms) && t.ms >= 0) << t.step;
  }
}

// Every need alone computes what the full build computes, and nothing else.
TEST(FrameNeeds, EachNeedAloneAgreesWithAll) {
  StreamBuilder b;
  addCubeOfQuads(b, genericView());
  Mesh lines;
  lines.addPosition(0, 0, 0);
  lines.addPosition(1, 1, 1);
  lines.lines = {0, 1};
  lines.points = {1};
  b.add(lines, genericView());
  b.addTriangles(icosphere(1), translate(3, 0, -8));
  const Frame all = built(b.stream);
  EXPECT_EQ(all.computed, uint32_t(kNeedAll));
  for (uint32_t i = 0; i < kNeedCount; ++i) {
    SCOPED_TRACE(needName(i));
    const BuildOptions o = options(1u << i);
    const Frame f = built(b.stream, o);
    const uint32_t c = f.computed;
    EXPECT_EQ(c, closeNeeds(1u << i));
    expectSameAsFullBuild(f, all);
  }
}

// ---------------------------------------------------------------------------
// A single quad, everything written out.
//
//   3 (-1, 1) ------ 2 (1, 1)
//      |          /  |
//      |       /     |         triangles (0 1 2) (0 2 3), facing the eye
//      |    /        |         at z = -5 (perspective)
//   0 (-1,-1) ------ 1 (1,-1)

TEST(FrameMeshes, SingleQuad) {
  StreamBuilder b;
  b.addTriangles(quad(), translate(0, 0, -5));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.locations.size(), 4u);
  EXPECT_EQ(f.vertices.size(), 4u);
  ASSERT_EQ(f.triangles.size(), 2u);
  const Vec3 p[4] = {{-1, -1, -5}, {1, -1, -5}, {1, 1, -5}, {-1, 1, -5}};
  uint32_t l[4];
  for (int i = 0; i < 4; ++i) {
    l[i] = locationAt(f, p[i], 1e-6);
    EXPECT_NE(l[i], kNone) << "no location at corner " << i;
  }
  // Triangles reference the corners in the program's winding.
  const uint32_t expected_tris[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(f.vertices[f.triangles[t].v[k]].location, l[expected_tris[t][k]]) << t << "," << k;
  // Edges: the four sides with one face, the diagonal 0-2 with two.
  struct {
    int a, b;
    uint32_t faces;
  } const expected_edges[] = {{0, 1, 1}, {1, 2, 1}, {2, 3, 1}, {0, 3, 1}, {0, 2, 2}};
  ASSERT_EQ(f.edges.size(), 5u);
  for (const auto& e : expected_edges) {
    const Edge* edge = edgeAt(f, p[e.a], p[e.b]);
    ASSERT_NE(edge, nullptr) << e.a << "-" << e.b;
    EXPECT_EQ(edge->face_count, e.faces) << e.a << "-" << e.b;
    EXPECT_EQ(bool(edge->flags & kEdgeBoundary), e.faces == 1) << e.a << "-" << e.b;
    EXPECT_FALSE(edge->flags & (kEdgeSilhouette | kEdgeCrease | kEdgeNonManifold | kEdgeDrawn)) << e.a << "-" << e.b;
  }
  EXPECT_EQ(f.edge_faces.size(), 6u);
  EXPECT_EQ(f.boundary, 4u);
  EXPECT_EQ(f.nonmanifold, 0u);
  EXPECT_EQ(f.silhouettes, 0u);
  EXPECT_EQ(f.creases, 0u);
  EXPECT_EQ(f.degenerate, 0u);
  EXPECT_EQ(f.dropped, 0u);
  // Triangle 0's edges: 0-1, 1-2, 2-0.
  EXPECT_EQ(f.triangles[0].edge[0], uint32_t(edgeAt(f, p[0], p[1]) - f.edges.data()));
  EXPECT_EQ(f.triangles[0].edge[1], uint32_t(edgeAt(f, p[1], p[2]) - f.edges.data()));
  EXPECT_EQ(f.triangles[0].edge[2], uint32_t(edgeAt(f, p[0], p[2]) - f.edges.data()));
  // Face normals towards +z (towards the eye), both front.
  ASSERT_EQ(f.face_normals.size(), 2u);
  for (int t = 0; t < 2; ++t) {
    EXPECT_NEAR(f.face_normals[t][0], 0.0, 1e-6);
    EXPECT_NEAR(f.face_normals[t][1], 0.0, 1e-6);
    EXPECT_NEAR(f.face_normals[t][2], 1.0, 1e-6);
    EXPECT_TRUE(f.triangles[t].flags & kTriangleFront) << t;
  }
  // Corner normals of a flat quad: the face normal.
  ASSERT_EQ(f.corner_normals.size(), 6u);
  for (const auto& n : f.corner_normals) EXPECT_NEAR(n[2], 1.0, 1e-6);
  // Screen positions.
  ASSERT_EQ(f.screen.size(), 4u);
  for (size_t v = 0; v < 4; ++v) {
    const Vec4 w = windowOf(b.view, v3(f.locations[f.vertices[v].location]));
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(f.screen[v][k], w[k], 1e-3 * std::max(1.0, std::fabs(w[k]))) << v << "," << k;
  }
  ASSERT_EQ(f.objects.size(), 1u);
  EXPECT_EQ(f.objects[0].first_batch, 0u);
  EXPECT_EQ(f.objects[0].batch_count, 1u);
  EXPECT_EQ(f.objects[0].triangle_count, 2u);
  EXPECT_EQ(f.triangles[0].object, 0u);
}

// The cube drawn as six quads, each under its own rotation: 8 locations, 18
// edges (12 cube edges + 6 face diagonals), 12 creases, 6 objects.
TEST(FrameMeshes, CubeOfSixQuads) {
  StreamBuilder b;
  const Mat4 view = genericView();
  addCubeOfQuads(b, view);
  ASSERT_EQ(b.stream.transforms.size(), 6u);
  const Frame f = built(b.stream);
  ASSERT_EQ(f.locations.size(), 8u);
  EXPECT_EQ(f.vertices.size(), 8u) << "no attributes: one vertex per location, across batches";
  EXPECT_EQ(f.triangles.size(), 12u);
  ASSERT_EQ(f.edges.size(), 18u);
  EXPECT_EQ(f.edge_faces.size(), 36u);
  EXPECT_EQ(f.boundary, 0u);
  EXPECT_EQ(f.nonmanifold, 0u);
  EXPECT_EQ(f.creases, 12u);
  EXPECT_EQ(f.silhouettes, 6u) << "three faces face the eye: the silhouette is a hexagon";
  EXPECT_EQ(f.degenerate, 0u);
  EXPECT_EQ(f.objects.size(), 6u);
  EXPECT_EQ(euler(f), 2);
  // The eight corners, in eye space.
  uint32_t corner_loc[8];
  for (int i = 0; i < 8; ++i) {
    const Vec3 c{(i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0};
    corner_loc[i] = locationAt(f, eyeOf(view, c), 1e-5);
    EXPECT_NE(corner_loc[i], kNone) << "corner " << i;
  }
  // Creases: exactly the 12 cube edges (corners differing in one coordinate);
  // diagonals (two coordinates) have 2 coplanar faces.
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      const int bits = __builtin_popcount(unsigned(i ^ j));
      if (bits == 3) continue;
      const Vec3 a = v3(f.locations[corner_loc[i]]), c = v3(f.locations[corner_loc[j]]);
      const Edge* e = edgeAt(f, a, c);
      if (bits == 1) {
        ASSERT_NE(e, nullptr) << "cube edge " << i << "-" << j;
        EXPECT_EQ(e->face_count, 2u);
        EXPECT_TRUE(e->flags & kEdgeCrease) << i << "-" << j;
      } else if (e) {
        EXPECT_EQ(e->face_count, 2u);
        EXPECT_FALSE(e->flags & kEdgeCrease) << "diagonal " << i << "-" << j;
        EXPECT_FALSE(e->flags & kEdgeSilhouette) << "diagonal " << i << "-" << j;
      }
    }
  // Face normals point outwards (the program winds the quads CCW seen from outside).
  const Vec3 centre = eyeOf(view, {0, 0, 0});
  int front = 0;
  for (size_t t = 0; t < f.triangles.size(); ++t) {
    Vec3 c{0, 0, 0};
    for (uint32_t v : f.triangles[t].v) c = add(c, v3(f.locations[f.vertices[v].location]));
    c = mul(c, 1.0 / 3.0);
    const Vec3 n = v3(f.face_normals[t]);
    EXPECT_GT(dot(n, normalized(sub(c, centre))), 0.9) << "triangle " << t;  // 0.905 outwards, -0.905 inwards
    const bool faces_eye = dot(n, mul(c, -1.0)) > 0;
    EXPECT_EQ(bool(f.triangles[t].flags & kTriangleFront), faces_eye) << "triangle " << t;
    front += faces_eye;
    // Every neighbour is either coplanar or at 90 degrees: corner normals are face normals.
    for (int k = 0; k < 3; ++k) EXPECT_GT(dot(v3(f.corner_normals[3 * t + k]), n), 1.0 - 1e-5) << t << "," << k;
  }
  EXPECT_EQ(front, 6);
  // Objects: one per quad, with its own transform, each two triangles.
  for (size_t i = 0; i < f.objects.size(); ++i) {
    EXPECT_EQ(f.objects[i].first_batch, i);
    EXPECT_EQ(f.objects[i].batch_count, 1u);
    EXPECT_EQ(f.objects[i].triangle_count, 2u);
    EXPECT_EQ(f.objects[i].transform, b.stream.batches[i].transform);
  }
  // Ids come from object-space data: the same in another view.
  StreamBuilder b2;
  addCubeOfQuads(b2, translate(0, 0, -6) * rotate(77, 0.3, 1, 0.2));
  const Frame g = built(b2.stream);
  ASSERT_EQ(g.objects.size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(g.objects[i].id, f.objects[i].id) << i;
}

// One batch, one colour (and normal) per face: 24 vertices on 8 locations.
TEST(FrameMeshes, ColoredCube) {
  StreamBuilder b;
  b.addTriangles(coloredCube(), genericView());
  const Frame f = built(b.stream);
  EXPECT_EQ(f.vertices.size(), 24u);
  EXPECT_EQ(f.locations.size(), 8u);
  EXPECT_EQ(f.colors.size(), 6u) << "colours are deduplicated";
  EXPECT_EQ(f.normals.size(), 6u) << "normals are deduplicated";
  EXPECT_EQ(f.edges.size(), 18u);
  EXPECT_EQ(f.creases, 12u);
  EXPECT_EQ(f.boundary, 0u);
  // The vertices of one location have three different colours.
  std::vector<std::set<uint32_t>> colours(f.locations.size());
  for (const Vertex& v : f.vertices) colours[v.location].insert(v.color);
  for (const auto& c : colours) EXPECT_EQ(c.size(), 3u);
  for (const Vertex& v : f.vertices) {
    ASSERT_LT(v.color, f.colors.size());
    EXPECT_EQ(f.colors[v.color][3], 1.0f);
  }
}

// The same cube as an unindexed soup (36 corners): equal vertices merge.
TEST(FrameMeshes, ColoredCubeSoupDedupsVertices) {
  StreamBuilder b;
  b.addTriangles(soup(coloredCube()), genericView());
  ASSERT_EQ(b.stream.batches[0].vertex_count, 36u);
  const Frame f = built(b.stream);
  EXPECT_EQ(f.vertices.size(), 24u);
  EXPECT_EQ(f.locations.size(), 8u);
  EXPECT_EQ(f.edges.size(), 18u);
  EXPECT_EQ(f.creases, 12u);
}

TEST(FrameMeshes, VerticesDifferWhenAnyAttributeDiffers) {
  // Two triangles sharing an edge; the shared corners come twice, differing
  // only in one texcoord component (and, for the second pair, only in alpha).
  Mesh m;
  for (int k = 0; k < 6; ++k) m.texcoords.push_back({0, 0, 0, 1});
  for (int k = 0; k < 6; ++k) m.colors.push_back({1, 1, 1, 1});
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.triangles = {0, 1, 2, 3, 4, 5};
  m.texcoords[3][1] = 0.5f;  // vertex 3 differs from vertex 1 by t
  m.colors[5][3] = 0.5f;     // vertex 5 differs from vertex 2 by alpha
  StreamBuilder b;
  b.addTriangles(m, translate(0, 0, -3));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 4u);
  EXPECT_EQ(f.vertices.size(), 6u);
  EXPECT_EQ(f.colors.size(), 2u);
  EXPECT_EQ(f.texcoords.size(), 2u);
  EXPECT_EQ(f.edges.size(), 5u) << "attributes do not split edges";
  EXPECT_EQ(f.boundary, 4u);
}

TEST(FrameMeshes, IcosphereEulerIsTwo) {
  for (int s = 0; s <= 3; ++s) {
    SCOPED_TRACE("subdivisions " + std::to_string(s));
    StreamBuilder b;
    b.addTriangles(icosphere(s), translate(0.2, -0.1, -4));
    const Frame f = built(b.stream, options(kNeedAll, 30.0));
    const size_t p = size_t(1) << (2 * s);
    EXPECT_EQ(f.locations.size(), 10 * p + 2);
    EXPECT_EQ(f.triangles.size(), 20 * p);
    EXPECT_EQ(f.edges.size(), 30 * p);
    EXPECT_EQ(f.boundary, 0u);
    EXPECT_EQ(f.nonmanifold, 0u);
    EXPECT_EQ(euler(f), 2);
    // The icosahedron's faces meet at 41.8 degrees: all creases at 30; a
    // subdivided sphere is smooth.
    if (s == 0) {
      EXPECT_EQ(f.creases, 30u);
    }
    if (s >= 2) {
      EXPECT_EQ(f.creases, 0u);
    }
    EXPECT_GT(f.silhouettes, 0u);
  }
}

TEST(FrameMeshes, TorusEulerIsZero) {
  StreamBuilder b;
  b.addTriangles(torus(24, 12), translate(0, 0, -4) * rotate(60, 1, 0, 0));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 288u);
  EXPECT_EQ(f.triangles.size(), 576u);
  EXPECT_EQ(f.edges.size(), 864u);
  EXPECT_EQ(f.boundary, 0u);
  EXPECT_EQ(f.nonmanifold, 0u);
  EXPECT_EQ(euler(f), 0);
  EXPECT_GT(f.silhouettes, 0u);
  EXPECT_EQ(f.creases, 0u);
}

TEST(FrameMeshes, OpenGridBoundary) {
  for (auto [nx, ny] : {std::pair{1, 1}, std::pair{7, 5}, std::pair{20, 3}}) {
    SCOPED_TRACE(std::to_string(nx) + "x" + std::to_string(ny));
    StreamBuilder b;
    b.addTriangles(grid(nx, ny), translate(0, 0, -4));
    const Frame f = built(b.stream);
    EXPECT_EQ(f.locations.size(), size_t((nx + 1) * (ny + 1)));
    EXPECT_EQ(f.edges.size(), size_t(3 * nx * ny + nx + ny));
    EXPECT_EQ(f.boundary, uint64_t(2 * (nx + ny)));
    EXPECT_EQ(euler(f), 1);
    EXPECT_EQ(f.silhouettes, 0u) << "boundary edges have one face: no silhouette";
    EXPECT_EQ(f.creases, 0u);
  }
}

TEST(FrameMeshes, CylinderCreasesAtTheRims) {
  StreamBuilder b;
  b.addTriangles(cylinder(16), translate(0, 0, -6) * rotate(70, 1, 0.2, 0));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 34u);
  EXPECT_EQ(f.triangles.size(), 64u);
  EXPECT_EQ(euler(f), 2);
  EXPECT_EQ(f.creases, 32u) << "the two rims, at 90 degrees; the 22.5 degree seams are not creases";
}

// ---------------------------------------------------------------------------
// Welding

TEST(FrameWeld, AcrossBatchesWithDifferentModelviews) {
  // The same triangle twice: data at z = 0 under a translation, and data at
  // z = -5 under the identity.
  Mesh a;
  a.addPosition(0, 0, 0);
  a.addPosition(1, 0, 0);
  a.addPosition(0, 1, 0);
  a.triangles = {0, 1, 2};
  StreamBuilder b;
  b.addTriangles(a, translate(0, 0, -5));
  b.addTriangles(transformed(a, translate(0, 0, -5)), identity());
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 3u);
  EXPECT_EQ(f.vertices.size(), 3u) << "same location, same (no) attributes: the same vertex";
  EXPECT_EQ(f.edges.size(), 3u);
  for (const Edge& e : f.edges) EXPECT_EQ(e.face_count, 2u);
  EXPECT_EQ(f.objects.size(), 2u);
}

// Closed meshes drawn at the same eye-space place under different
// modelviews share their locations like open ones do.
TEST(FrameWeld, ClosedMeshesWeldAcrossObjects) {
  StreamBuilder b;
  b.addTriangles(cube(), translate(0, 0, -6) * rotate(30, 1, 1, 0));
  b.addTriangles(transformed(cube(), rotate(30, 1, 1, 0)), translate(0, 0, -6));
  b.addTriangles(transformed(icosphere(1), translate(3, 0, 0)), translate(0, 0, -6));
  b.addTriangles(icosphere(1), translate(3, 0, -6));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.objects.size(), 3u);
  EXPECT_EQ(f.locations.size(), 8u + 42u);
  EXPECT_EQ(f.edges.size(), 18u + 120u);
  EXPECT_EQ(f.nonmanifold, 18u + 120u) << "every edge has two copies of each face";
}

// A cube touching a grid at one corner and along one edge: the shared
// places weld although the cube's corners are not on any boundary.
TEST(FrameWeld, ClosedMeshTouchingAnOpenOne) {
  StreamBuilder b;
  b.addTriangles(cube(), translate(0, 0, -6));
  // The grid [1,3] x [-1,1] in the plane of the cube's front face (z = -5):
  // its corners (1, -1) and (1, 1) are the cube's.
  b.addTriangles(grid(2, 2), translate(2, 0, -5));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 8u + 9u - 2u) << "the grid's two corners on the cube's edge weld to it";
}

TEST(FrameWeld, NotAcrossProjectionsOrViewports) {
  Mesh a = quad();
  StreamBuilder b;
  b.addTriangles(a, translate(0, 0, -5));
  View other = b.view;
  other.projection = ortho(-2, 2, -2, 2, -10, 10);
  b.addBatch(Primitive::Triangles, a, a.triangles, b.transform(translate(0, 0, -5), other));
  View viewport = b.view;
  viewport.viewport = {0, 0, 320, 240};
  b.addBatch(Primitive::Triangles, a, a.triangles, b.transform(translate(0, 0, -5), viewport));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 12u);
  EXPECT_EQ(f.edges.size(), 15u);
  EXPECT_EQ(f.boundary, 12u);
}

TEST(FrameWeld, HomogeneousPositionsAreDivided) {
  Mesh a;
  a.addPosition(0, 0, -5);
  a.addPosition(1, 0, -5);
  a.addPosition(0, 1, -5);
  a.triangles = {0, 1, 2};
  Mesh c = a;
  for (auto& p : c.positions)
    for (float& x : p) x *= 4.0f;
  c.w = {4, 4, 4};
  StreamBuilder b;
  b.addTriangles(a, identity());
  b.addTriangles(c, identity());
  const Frame f = built(b.stream);
  ASSERT_EQ(f.locations.size(), 3u);
  EXPECT_NE(locationAt(f, {1, 0, -5}, 1e-6), kNone);
  for (const Edge& e : f.edges) EXPECT_EQ(e.face_count, 2u);
}

TEST(FrameWeld, ToleranceOption) {
  // Two quads 1e-3 apart (extent ~2): weld with tolerance 1e-2, not with the default.
  Mesh a = quad();
  StreamBuilder b(orthoView());
  b.addTriangles(a, identity());
  b.addTriangles(a, translate(1e-3, 0, 0));
  EXPECT_EQ(built(b.stream).locations.size(), 8u);
  EXPECT_EQ(built(b.stream, options(kNeedAll, 60.0, 1e-2)).locations.size(), 4u);
}

// ---------------------------------------------------------------------------
// Degenerate and zero-area triangles, segments, points

Mesh triangleWithNormal(const std::array<float, 3>& n);

TEST(FrameTriangles, Degenerate) {
  Mesh m = quad();
  m.addPosition(1, 1, 1e-9);  // 4: welds to corner 2
  m.triangles.insert(m.triangles.end(), {0, 1, 1,    // repeated index
                                         1, 2, 4,    // corners 2 and 4 weld
                                         3, 3, 3});  // one location
  StreamBuilder b;
  b.addTriangles(m, translate(0, 0, -5));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 4u);
  ASSERT_EQ(f.triangles.size(), 5u);
  EXPECT_EQ(f.degenerate, 3u);
  for (size_t t = 2; t < 5; ++t) {
    EXPECT_TRUE(f.triangles[t].flags & kTriangleDegenerate) << t;
    EXPECT_EQ(f.triangles[t].edge, (std::array<uint32_t, 3>{kNone, kNone, kNone})) << t;
    EXPECT_EQ(f.face_normals[t], (std::array<float, 3>{0, 0, 0})) << t;
  }
  EXPECT_EQ(f.edges.size(), 5u);
  EXPECT_EQ(f.boundary, 4u);
  EXPECT_EQ(f.edge_faces.size(), 6u);
}

// A tiny triangle in a scene a million times its size: its corners weld
// (the tolerance is relative to the scene) and it becomes degenerate, though
// it is fine in its own object.
TEST(FrameTriangles, DegenerateAfterTheEyeSpaceWeld) {
  StreamBuilder b;
  b.addTriangles(triangleWithNormal({0, 0, 1}), translate(0, 0, -5) * scale(1e-4, 1e-4, 1e-4));
  b.addTriangles(triangleWithNormal({0, 0, 1}), translate(0, 0, -5e3) * scale(1e3, 1e3, 1e3));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.triangles.size(), 2u);
  EXPECT_TRUE(f.triangles[0].flags & kTriangleDegenerate);
  EXPECT_EQ(f.degenerate, 1u);
  EXPECT_EQ(f.locations.size(), 4u);
  EXPECT_EQ(f.edges.size(), 3u);
}

TEST(FrameTriangles, ZeroArea) {
  Mesh m;
  m.addPosition(0, 0, 0);
  m.addPosition(1, 0, 0);
  m.addPosition(2, 0, 0);
  m.addPosition(1, 1, 0);
  m.triangles = {0, 1, 2, 0, 2, 3};  // a zero-area sliver on the long edge of a real triangle
  StreamBuilder b;
  b.addTriangles(m, translate(-1, 0, -5));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.triangles.size(), 2u);
  EXPECT_TRUE(f.triangles[0].flags & kTriangleZeroArea);
  EXPECT_FALSE(f.triangles[0].flags & kTriangleDegenerate);
  EXPECT_FALSE(f.triangles[1].flags & (kTriangleZeroArea | kTriangleDegenerate));
  EXPECT_EQ(f.face_normals[0], (std::array<float, 3>{0, 0, 0}));
  EXPECT_NEAR(f.face_normals[1][2], 1.0, 1e-6);
  EXPECT_EQ(f.degenerate, 0u);
  EXPECT_EQ(f.edges.size(), 5u);
  const Edge* e02 = edgeAt(f, {-1, 0, -5}, {1, 0, -5});
  ASSERT_NE(e02, nullptr);
  EXPECT_EQ(e02->face_count, 2u);
}

TEST(FrameSegments, LinesMakeDrawnEdges) {
  Mesh m = quad();
  m.addPosition(3, 3, 0);  // 4
  m.lines = {0, 1,   // along the quad's side 0-1
             2, 4,   // a new edge
             4, 4};  // both ends at one location: no edge
  m.points = {4, 3};
  StreamBuilder b;
  b.add(m, translate(0, 0, -5));
  ASSERT_EQ(b.stream.batches.size(), 3u);
  const Frame f = built(b.stream);
  EXPECT_EQ(f.triangles.size(), 2u);
  ASSERT_EQ(f.segments.size(), 3u);
  ASSERT_EQ(f.points.size(), 2u);
  EXPECT_EQ(f.edges.size(), 6u);
  const Edge* side = edgeAt(f, {-1, -1, -5}, {1, -1, -5});
  const Edge* line = edgeAt(f, {1, 1, -5}, {3, 3, -5});
  ASSERT_NE(side, nullptr);
  ASSERT_NE(line, nullptr);
  EXPECT_EQ(side->face_count, 1u);
  EXPECT_EQ(side->flags & (kEdgeDrawn | kEdgeBoundary), kEdgeDrawn | kEdgeBoundary);
  EXPECT_EQ(line->face_count, 0u);
  EXPECT_EQ(line->flags, uint32_t(kEdgeDrawn));
  EXPECT_EQ(f.segments[0].edge, uint32_t(side - f.edges.data()));
  EXPECT_EQ(f.segments[1].edge, uint32_t(line - f.edges.data()));
  EXPECT_EQ(f.segments[2].edge, kNone);
  EXPECT_EQ(f.boundary, 4u);
  EXPECT_EQ(f.vertices[f.points[0]].location, locationAt(f, {3, 3, -5}));
  EXPECT_EQ(f.vertices[f.points[1]].location, locationAt(f, {-1, 1, -5}));
  for (const Edge& e : f.edges)
    if (&e != side && &e != line) {
      EXPECT_FALSE(e.flags & kEdgeDrawn);
    }
}

TEST(FrameSegments, LinesOnlyNeedEdges) {
  Mesh m;
  m.addPosition(0, 0, 0);
  m.addPosition(1, 0, 0);
  m.addPosition(1, 1, 0);
  m.lines = {0, 1, 1, 2, 2, 0, 0, 1};  // a triangle outline, one side twice
  StreamBuilder b;
  b.add(m, translate(0, 0, -3));
  const Frame f = built(b.stream);
  EXPECT_EQ(f.locations.size(), 3u);
  EXPECT_EQ(f.segments.size(), 4u);
  EXPECT_EQ(f.edges.size(), 3u);
  EXPECT_EQ(f.boundary, 0u);
  EXPECT_EQ(f.silhouettes, 0u);
  EXPECT_TRUE(f.edge_faces.empty());
  EXPECT_EQ(f.segments[0].edge, f.segments[3].edge);
}

// ---------------------------------------------------------------------------
// Normals

// The frame's normal of the vertex at eye-space position p.
std::array<float, 3> normalAt(const Frame& f, const Vec3& p) {
  const uint32_t l = locationAt(f, p, 1e-4);
  for (const Vertex& v : f.vertices)
    if (v.location == l && v.normal != kNone && v.normal < f.normals.size()) return f.normals[v.normal];
  ADD_FAILURE() << "no vertex with a normal at " << p[0] << "," << p[1] << "," << p[2];
  return {NAN, NAN, NAN};
}

Mesh triangleWithNormal(const std::array<float, 3>& n) {
  Mesh m;
  m.addPosition(0, 0, 0);
  m.addPosition(1, 0, 0);
  m.addPosition(0, 1, 0);
  m.triangles = {0, 1, 2};
  m.normals = {n, n, n};
  return m;
}

void expectNormal(const std::array<float, 3>& got, const Vec3& want) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-6) << "component " << k;
}

TEST(FrameNormals, RotatedWithTheModelview) {
  StreamBuilder b;
  const Mat4 mv = translate(0, 0, -5) * rotate(90, 0, 0, 1);
  b.addTriangles(triangleWithNormal({1, 0, 0}), mv);
  const Frame f = built(b.stream);
  ASSERT_EQ(f.normals.size(), 1u);
  expectNormal(f.normals[0], {0, 1, 0});
}

TEST(FrameNormals, NonUniformScaleUsesTheCofactor) {
  const float r = float(1 / std::sqrt(2.0));
  StreamBuilder b;
  b.addTriangles(triangleWithNormal({r, r, 0}), translate(0, 0, -5) * scale(2, 1, 1));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.normals.size(), 1u);
  expectNormal(f.normals[0], normalized({1, 2, 0}));
}

TEST(FrameNormals, UniformScaleIsNormalized) {
  for (double s : {1e-3, 1e3}) {
    StreamBuilder b;
    b.addTriangles(triangleWithNormal({0, 0, 3}), translate(0, 0, -5 * s) * scale(s, s, s));
    const Frame f = built(b.stream);
    ASSERT_EQ(f.normals.size(), 1u);
    expectNormal(f.normals[0], {0, 0, 1});
  }
}

TEST(FrameNormals, MirroredModelviewFlipsWithTheGeometry) {
  StreamBuilder b;
  b.addTriangles(triangleWithNormal({1, 0, 0}), translate(0, 0, -5) * scale(-1, 1, 1));
  b.addTriangles(triangleWithNormal({0, 0, 1}), translate(0, 0, -7) * scale(-1, 1, 1));
  const Frame f = built(b.stream);
  expectNormal(normalAt(f, {-1, 0, -5}), {-1, 0, 0});
  expectNormal(normalAt(f, {-1, 0, -7}), {0, 0, 1});
}

TEST(FrameNormals, SmoothNormalsOfASphereAreRadial) {
  StreamBuilder b;
  const Mat4 mv = translate(0.5, 0, -5) * rotate(20, 1, 1, 0);
  b.addTriangles(icosphere(3), mv);
  const Frame f = built(b.stream);
  const Vec3 centre = eyeOf(mv, {0, 0, 0});
  ASSERT_EQ(f.corner_normals.size(), 3 * f.triangles.size());
  double worst = 0;
  for (size_t t = 0; t < f.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = v3(f.locations[f.vertices[f.triangles[t].v[k]].location]);
      worst = std::max(worst, angleBetween(v3(f.corner_normals[3 * t + k]), sub(p, centre)));
    }
  EXPECT_LT(worst, 1.5 * 3.14159265 / 180) << "radians";
  // The program's normals, radial too, come through in eye space.
  for (const Vertex& v : f.vertices) {
    ASSERT_LT(v.normal, f.normals.size());
    EXPECT_LT(angleBetween(v3(f.normals[v.normal]), sub(v3(f.locations[v.location]), centre)), 1e-5);
  }
}

// ---------------------------------------------------------------------------
// Screen positions

TEST(FrameScreen, ViewportAndDepthRange) {
  View v = perspectiveView(1.0, 20.0);
  v.viewport = {100, 50, 640, 480};
  v.depth_range = {0.25f, 0.75f};
  StreamBuilder b(v);
  Mesh m;
  m.addPosition(0, 0, -5);
  m.addPosition(1, 0.5, -2);
  m.addPosition(-3, 2, -19);
  m.triangles = {0, 1, 2};
  b.addTriangles(m, identity());
  const Frame f = built(b.stream);
  ASSERT_EQ(f.screen.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const Vec4 w = windowOf(v, v3(f.locations[f.vertices[i].location]));
    EXPECT_NEAR(f.screen[i][0], w[0], 1e-3) << i;
    EXPECT_NEAR(f.screen[i][1], w[1], 1e-3) << i;
    EXPECT_NEAR(f.screen[i][2], w[2], 1e-6) << i;
    EXPECT_NEAR(f.screen[i][3], w[3], 1e-5) << i;
    EXPECT_GE(f.screen[i][2], 0.25f);
    EXPECT_LE(f.screen[i][2], 0.75f);
  }
  const uint32_t centre = uint32_t(std::find_if(f.vertices.begin(), f.vertices.end(), [&](const Vertex& x) {
                                     return x.location == locationAt(f, {0, 0, -5});
                                   }) - f.vertices.begin());
  ASSERT_LT(centre, f.screen.size());
  EXPECT_NEAR(f.screen[centre][0], 420.0, 1e-3);
  EXPECT_NEAR(f.screen[centre][1], 290.0, 1e-3);
  EXPECT_NEAR(f.screen[centre][3], 5.0, 1e-6);
}

TEST(FrameScreen, OrthographicW) {
  StreamBuilder b(orthoView(2.0));
  b.addTriangles(quad(), translate(0, 0, -5));
  const Frame f = built(b.stream);
  for (const auto& s : f.screen) EXPECT_FLOAT_EQ(s[3], 1.0f);
  for (size_t i = 0; i < f.vertices.size(); ++i) {
    const Vec4 w = windowOf(b.view, v3(f.locations[f.vertices[i].location]));
    EXPECT_NEAR(f.screen[i][0], w[0], 1e-3);
    EXPECT_NEAR(f.screen[i][1], w[1], 1e-3);
  }
}

TEST(FrameScreen, ClipScreenSegmentInFront) {
  StreamBuilder b;
  Mesh m;
  m.addPosition(-1, 0, -5);
  m.addPosition(1, 1, -3);
  m.lines = {0, 1};
  b.add(m, identity());
  const Frame f = built(b.stream);
  ASSERT_EQ(f.segments.size(), 1u);
  std::array<float, 3> a{}, c{};
  ASSERT_TRUE(clipScreenSegment(b.stream, f, f.segments[0].v[0], f.segments[0].v[1], a, c));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a[k], f.screen[f.segments[0].v[0]][k], 1e-3);
    EXPECT_NEAR(c[k], f.screen[f.segments[0].v[1]][k], 1e-3);
  }
}

// ---------------------------------------------------------------------------
// Objects

TEST(FrameObjects, SplitWhereTheModelviewChanges) {
  StreamBuilder b;
  const Mat4 m1 = translate(0, 0, -5), m2 = translate(1, 0, -5);
  b.addTriangles(quad(), m1);
  b.addTriangles(transformed(quad(), translate(0, 3, 0)), m1);
  b.addTriangles(quad(), m2);
  b.addTriangles(quad(), m1);
  // A projection change alone does not start an object.
  View other = b.view;
  other.projection = perspective(40, 1.0, 0.5, 50);
  b.addBatch(Primitive::Triangles, quad(), quad().triangles, b.transform(m1, other));
  const Frame f = built(b.stream);
  ASSERT_EQ(f.objects.size(), 3u);
  EXPECT_EQ(f.objects[0].first_batch, 0u);
  EXPECT_EQ(f.objects[0].batch_count, 2u);
  EXPECT_EQ(f.objects[0].triangle_count, 4u);
  EXPECT_EQ(f.objects[1].first_batch, 2u);
  EXPECT_EQ(f.objects[1].batch_count, 1u);
  EXPECT_EQ(f.objects[2].first_batch, 3u);
  EXPECT_EQ(f.objects[2].batch_count, 2u);
  EXPECT_EQ(f.objects[2].first_triangle, 6u);
  EXPECT_EQ(f.objects[2].triangle_count, 4u);
  EXPECT_NE(f.objects[0].id, f.objects[1].id) << "different object-space data";
}

Stream gearStream(double degrees, int teeth, uint64_t frame_number) {
  StreamBuilder b;
  b.stream.frame = frame_number;
  b.addTriangles(cylinder(teeth), translate(-1, 0, -8) * rotate(degrees, 0, 0, 1));
  b.addTriangles(torus(16, 8), translate(2, 0, -8) * rotate(-2 * degrees, 0, 0, 1));
  return b.stream;
}

TEST(FrameObjects, IdsStableWhileTheGearTurns) {
  const Frame f0 = built(gearStream(0, 12, 0)), f1 = built(gearStream(17, 12, 1)), f2 = built(gearStream(123, 12, 2));
  ASSERT_EQ(f0.objects.size(), 2u);
  ASSERT_EQ(f1.objects.size(), 2u);
  ASSERT_EQ(f2.objects.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(f0.objects[i].id, f1.objects[i].id) << i;
    EXPECT_EQ(f0.objects[i].id, f2.objects[i].id) << i;
  }
  EXPECT_NE(f0.objects[0].id, f0.objects[1].id);
  // A different gear gets a different id.
  const Frame g = built(gearStream(0, 13, 0));
  EXPECT_NE(g.objects[0].id, f0.objects[0].id);
  EXPECT_EQ(g.objects[1].id, f0.objects[1].id);
  // So does the same shape with one vertex moved.
  Stream moved = gearStream(0, 12, 0);
  moved.data[0] += 0.01f;
  EXPECT_NE(built(moved).objects[0].id, f0.objects[0].id);
}

// ---------------------------------------------------------------------------
// The cache

// Three display lists under their own modelviews.
Stream listsStream(double turn, uint32_t version2 = 1, float bump = 0) {
  StreamBuilder b;
  b.addTriangles(icosphere(2), translate(-2, 0, -8) * rotate(turn, 0, 1, 0), {SourceKind::DisplayList, 1, 1});
  Mesh c = cylinder(10);
  c.positions[0][2] += bump;
  b.addTriangles(c, translate(0, 0, -8) * rotate(2 * turn, 1, 0, 0), {SourceKind::DisplayList, 2, version2});
  b.addTriangles(torus(12, 6), translate(2, 0, -8) * rotate(3 * turn, 0, 0, 1), {SourceKind::DisplayList, 3, 1});
  return b.stream;
}

void expectSameAsUncached(const Stream& s, const Frame& cached, const BuildOptions& o = options()) {
  Frame fresh;
  buildFrame(s, o, fresh, nullptr);
  EXPECT_EQ(diffFrames(fresh, cached), "") << "a cached build differs from an uncached one";
}

TEST(FrameCache, HitsOnUnchangedDisplayLists) {
  FrameCache cache;
  const Stream s = listsStream(0);
  const Frame f1 = built(s, options(), &cache);
  EXPECT_EQ(f1.cache_hits, 0u);
  for (const Object& o : f1.objects) EXPECT_FALSE(o.cached);
  EXPECT_GT(cache.entries(), 0u);
  EXPECT_GT(cache.bytes(), 0u);
  const Frame f2 = built(s, options(), &cache);
  EXPECT_EQ(f2.cache_hits, 3u);
  for (const Object& o : f2.objects) EXPECT_TRUE(o.cached);
  expectSameAsUncached(s, f2);
  EXPECT_EQ(diffFrames(f1, f2), "");
}

TEST(FrameCache, HitsWhileTheModelviewsChange) {
  FrameCache cache;
  built(listsStream(0), options(), &cache);
  for (double turn : {10.0, 45.0, 200.0}) {
    SCOPED_TRACE(turn);
    const Stream s = listsStream(turn);
    const Frame f = built(s, options(), &cache);
    EXPECT_EQ(f.cache_hits, 3u);
    expectSameAsUncached(s, f);
  }
}

TEST(FrameCache, MissesOnANewListVersion) {
  FrameCache cache;
  built(listsStream(0), options(), &cache);
  const Stream s = listsStream(5, 2, 0.25f);  // list 2 recompiled with a moved vertex
  const Frame f = built(s, options(), &cache);
  EXPECT_EQ(f.cache_hits, 2u);
  ASSERT_EQ(f.objects.size(), 3u);
  EXPECT_TRUE(f.objects[0].cached);
  EXPECT_FALSE(f.objects[1].cached);
  EXPECT_TRUE(f.objects[2].cached);
  expectSameAsUncached(s, f);
  // And the new version is cached in turn.
  EXPECT_EQ(built(s, options(), &cache).cache_hits, 3u);
}

TEST(FrameCache, MissesOnARewrittenBuffer) {
  auto stream = [](uint32_t version, float z) {
    StreamBuilder b;
    Mesh m = heightfield(6, 6, 0.3);
    m.positions[10][2] = z;
    b.addTriangles(m, translate(0, 0, -4), {SourceKind::BufferObject, 7, version});
    return b.stream;
  };
  FrameCache cache;
  built(stream(1, 0.0f), options(), &cache);
  const Frame same = built(stream(1, 0.0f), options(), &cache);
  EXPECT_EQ(same.cache_hits, 1u);
  const Stream rewritten = stream(2, 0.7f);
  const Frame f = built(rewritten, options(), &cache);
  EXPECT_EQ(f.cache_hits, 0u);
  expectSameAsUncached(rewritten, f);
}

TEST(FrameCache, ImmediateModeByContent) {
  auto stream = [](float bump) {
    StreamBuilder b;
    Mesh m = torus(10, 6);
    m.positions[3][0] += bump;
    b.addTriangles(m, translate(0, 0, -4));
    b.addTriangles(cube(), translate(0, 2, -6));
    return b.stream;
  };
  FrameCache cache;
  built(stream(0), options(), &cache);
  EXPECT_EQ(built(stream(0), options(), &cache).cache_hits, 2u);
  const Stream changed = stream(0.125f);
  const Frame f = built(changed, options(), &cache);
  EXPECT_EQ(f.cache_hits, 1u);
  ASSERT_EQ(f.objects.size(), 2u);
  EXPECT_FALSE(f.objects[0].cached);
  EXPECT_TRUE(f.objects[1].cached);
  expectSameAsUncached(changed, f);
}

TEST(FrameCache, OptionsChangesGiveUncachedResults) {
  FrameCache cache;
  const Stream s = listsStream(30);
  built(s, options(kNeedEdges), &cache);
  for (const BuildOptions& o : {options(), options(kNeedAll, 20.0), options(kNeedAll, 20.0, 1e-3),
                                options(kNeedLocations), options(kNeedCreases | kNeedObjects, 100.0)}) {
    SCOPED_TRACE("needs " + std::to_string(o.needs) + " crease " + std::to_string(o.crease_degrees));
    const Frame f = built(s, o, &cache);
    expectSameAsUncached(s, f, o);
  }
}

TEST(FrameCache, OneListDrawnTwiceInAFrame) {
  StreamBuilder b;
  b.addTriangles(icosphere(1), translate(-1, 0, -6), {SourceKind::DisplayList, 4, 1});
  b.addTriangles(icosphere(1), translate(1, 0, -6), {SourceKind::DisplayList, 4, 1});
  FrameCache cache;
  const Frame f1 = built(b.stream, options(), &cache);
  ASSERT_EQ(f1.objects.size(), 2u);
  expectSameAsUncached(b.stream, f1);
  const Frame f2 = built(b.stream, options(), &cache);
  EXPECT_EQ(f2.cache_hits, 2u);
  expectSameAsUncached(b.stream, f2);
}

// One buffer object drawn in two parts (glDrawArrays(0, n), then (n, n)):
// the same source id and version, the same counts, different vertices.
TEST(FrameCache, OneBufferDrawnInTwoParts) {
  Mesh first = transformed(icosphere(1), translate(-1, 0, 0)), second = torus(10, 4);
  second.positions.resize(first.positions.size(), {0, 0, 0});
  second.triangles.resize(first.triangles.size());
  for (size_t k = 0; k < second.triangles.size(); ++k) second.triangles[k] = uint32_t((k * 7) % second.positions.size());
  second.normals.clear();
  first.normals.clear();
  StreamBuilder b;
  b.addTriangles(first, translate(0, 0, -6), {SourceKind::BufferObject, 9, 3});
  b.addTriangles(second, translate(0.5, 0, -6), {SourceKind::BufferObject, 9, 3});
  FrameCache cache;
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE(round);
    const Frame f = built(b.stream, options(), &cache);
    expectSameAsUncached(b.stream, f);
  }
}

TEST(FrameCache, BoundedLeastRecentlyUsedFirst) {
  // Spheres of different radii: the same size in the cache, different content.
  auto sphere = [](double r) {
    StreamBuilder b;
    b.addTriangles(icosphere(2, r), translate(0, 0, -6));
    return b.stream;
  };
  size_t one = 0;
  {
    FrameCache big;
    built(sphere(1.0), options(), &big);
    one = big.bytes();
    ASSERT_GT(one, 0u);
    EXPECT_EQ(big.entries(), 1u);
  }
  FrameCache cache(one * 5 / 2);  // room for two
  auto hits = [&](double r) { return built(sphere(r), options(), &cache).cache_hits; };
  EXPECT_EQ(hits(1.0), 0u);
  EXPECT_EQ(hits(1.1), 0u);
  EXPECT_EQ(hits(1.0), 1u);  // refreshes 1.0
  EXPECT_EQ(hits(1.2), 0u);  // evicts 1.1, the least recently used
  EXPECT_LE(cache.bytes(), one * 5 / 2);
  EXPECT_LE(cache.entries(), 2u);
  EXPECT_EQ(hits(1.0), 1u);
  EXPECT_EQ(hits(1.1), 0u);
  EXPECT_LE(cache.bytes(), one * 5 / 2);
  // Many distinct objects never grow it past its budget.
  for (int i = 0; i < 20; ++i) {
    hits(2.0 + i);
    EXPECT_LE(cache.bytes(), one * 5 / 2);
  }
  cache.clear();
  EXPECT_EQ(cache.bytes(), 0u);
  EXPECT_EQ(cache.entries(), 0u);
  EXPECT_EQ(hits(1.0), 0u);
}

TEST(FrameCache, TinyBudgetStillCorrect) {
  FrameCache cache(16);
  const Stream s = listsStream(3);
  for (int i = 0; i < 3; ++i) {
    const Frame f = built(s, options(), &cache);
    expectSameAsUncached(s, f);
    // One mesh larger than the whole budget may stay (the newest); no more.
    EXPECT_TRUE(cache.bytes() <= 16u || cache.entries() <= 1u) << cache.bytes() << " bytes in " << cache.entries();
  }
}

}  // namespace
}  // namespace restyle::scene
