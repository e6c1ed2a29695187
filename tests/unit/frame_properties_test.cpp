// Properties of the Frame builder (STYLE.md "Tests"): welding twice equals
// welding once, shuffling triangles leaves edges and silhouettes unchanged,
// splitting a vertex's attributes leaves position-welded edges unchanged;
// and comparisons against an independent O(n^2) brute-force reference
// (frame_testing.h) for edges, facing, silhouettes, creases, face, vertex and
// corner normals and screen positions on random views. And the builder's
// shortcuts (objects that can weld with nothing taken one to one, a frame
// built again into the same Frame keeping what did not change) against the
// full eye-space weld, array for array.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "scene/build_hooks.h"
#include "scene/frame.h"
#include "tests/unit/frame_expect.h"
#include "tests/unit/frame_testing.h"

namespace restyle::scene {
namespace {

using namespace restyle::scene::testing;

constexpr double kPi = 3.14159265358979323846;

Frame built(const Stream& s, const BuildOptions& o = options(), FrameCache* cache = nullptr) {
  EXPECT_EQ(validate(s), "") << "the test built a bad stream";
  Frame f;
  buildFrame(s, o, f, cache);
  EXPECT_EQ(soundness(s, f, o), "");
  return f;
}

// A closed, bumpy mesh: an icosphere with every vertex at a random radius.
Mesh bumpySphere(uint64_t seed, int subdiv = 2) {
  Mesh m = icosphere(subdiv);
  Rng rng(seed);
  for (auto& p : m.positions) {
    const float r = float(rng.uniform(0.8, 1.2));
    for (float& x : p) x *= r;
  }
  m.normals.clear();
  return m;
}

struct NamedMesh {
  std::string name;
  Mesh mesh;
};

std::vector<NamedMesh> testMeshes() {
  return {{"bumpy sphere", bumpySphere(1)},
          {"torus", torus(24, 12)},
          {"heightfield", heightfield(12, 10, 0.5)},
          {"cylinder", cylinder(12)},
          {"cube", cube()},
          {"coarse bumpy sphere", bumpySphere(2, 1)}};
}

// Random rigid view: perspective half the time, orthographic otherwise.
struct RandomView {
  Mat4 modelview;
  View view;
  double crease;
};

RandomView randomView(Rng& rng, int i) {
  RandomView v;
  v.modelview = testing::randomView(rng, rng.uniform(3.5, 8.0)) * translate(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0);
  v.view = (i % 2) ? orthoView(rng.uniform(1.5, 3.0)) : perspectiveView(0.1, 100, rng.uniform(30, 70));
  v.crease = rng.uniform(10, 80);
  return v;
}

// Canonical (smallest first, winding kept) location triple of a triangle.
std::array<uint32_t, 3> canonical(std::array<uint32_t, 3> l) {
  while (l[0] > l[1] || l[0] > l[2]) std::rotate(l.begin(), l.begin() + 1, l.end());
  return l;
}

// Compares a frame with the brute-force reference. With `clean` (consistent
// windings, non-mirrored view) facing and corner normals are compared too.
void compareWithReference(const Stream& s, const Frame& f, double crease, bool clean) {
  const double ext = extentOf(f);
  const Reference r = bruteForce(s, crease, 1e-5 * ext);
  EXPECT_EQ(f.locations.size(), r.locations.size());
  EXPECT_EQ(f.dropped, r.dropped);
  const std::vector<uint32_t> map = matchToReference(r, f, 1e-5 * ext);
  for (size_t l = 0; l < map.size(); ++l) ASSERT_NE(map[l], kNone) << "frame location " << l << " not in the reference";

  std::map<EdgeKey, uint32_t> want_faces;
  for (const auto& [e, faces] : r.edge_faces) want_faces[e] = uint32_t(faces.size());
  EXPECT_EQ(edgeFaceCounts(f, &map), want_faces);
  EXPECT_EQ(edgeSet(f, kEdgeBoundary, &map), r.boundary);
  EXPECT_EQ(edgeSet(f, kEdgeNonManifold, &map), r.nonmanifold);

  auto without = [](std::set<EdgeKey> a, const std::set<EdgeKey>& skip) {
    for (const EdgeKey& e : skip) a.erase(e);
    return a;
  };
  EXPECT_EQ(without(edgeSet(f, kEdgeSilhouette, &map), r.ambiguous_silhouette), without(r.silhouettes, r.ambiguous_silhouette))
      << "silhouettes differ from the brute-force reference";
  EXPECT_EQ(without(edgeSet(f, kEdgeCrease, &map), r.ambiguous_crease), without(r.creases, r.ambiguous_crease))
      << "creases differ from the brute-force reference";

  // Triangles, matched by their location triples.
  std::map<std::array<uint32_t, 3>, uint32_t> ref_tri;
  for (size_t t = 0; t < r.tris.size(); ++t)
    if (!r.tris[t].degenerate) ref_tri[canonical(r.tris[t].loc)] = uint32_t(t);
  ASSERT_EQ(f.triangles.size(), r.tris.size());
  int bad_front = 0, bad_normal = 0, bad_corner = 0;
  for (size_t t = 0; t < f.triangles.size(); ++t) {
    const Triangle& tr = f.triangles[t];
    std::array<uint32_t, 3> l;
    for (int k = 0; k < 3; ++k) l[k] = map[f.vertices[tr.v[k]].location];
    const auto it = ref_tri.find(canonical(l));
    if (it == ref_tri.end()) {
      EXPECT_TRUE(tr.flags & kTriangleDegenerate) << "triangle " << t << " not in the reference";
      continue;
    }
    const Reference::Tri& rt = r.tris[it->second];
    if (angleBetween(v3(f.face_normals[t]), rt.normal) > 1e-4 && ++bad_normal <= 5)
      ADD_FAILURE() << "face normal of triangle " << t << " is off by " << angleBetween(v3(f.face_normals[t]), rt.normal)
                    << " rad";
    if (!clean) continue;
    if (std::fabs(rt.facing) > 1e-5 && bool(tr.flags & kTriangleFront) != rt.front && ++bad_front <= 5)
      ADD_FAILURE() << "triangle " << t << ": front flag " << bool(tr.flags & kTriangleFront) << ", reference "
                    << rt.front << " (facing " << rt.facing << ")";
    for (int k = 0; k < 3; ++k) {
      int j = 0;
      while (j < 3 && rt.loc[j] != l[k]) ++j;
      ASSERT_LT(j, 3);
      if (rt.corner_ambiguous[j]) continue;
      const double a = angleBetween(v3(f.corner_normals[3 * t + k]), rt.corner_normal[j]);
      if (a > 1e-4 && ++bad_corner <= 5)
        ADD_FAILURE() << "corner normal " << t << "," << k << " is off by " << a << " rad";
    }
  }
  EXPECT_EQ(bad_normal, 0);
  EXPECT_EQ(bad_front, 0);
  EXPECT_EQ(bad_corner, 0);
}

// ---------------------------------------------------------------------------

TEST(FrameReference, RandomViewsOfCleanMeshes) {
  Rng rng(42);
  for (const NamedMesh& nm : testMeshes())
    for (int i = 0; i < 8; ++i) {
      SCOPED_TRACE(nm.name + ", view " + std::to_string(i));
      const RandomView v = randomView(rng, i);
      StreamBuilder b(v.view);
      b.addTriangles(nm.mesh, v.modelview);
      const Frame f = built(b.stream, options(kNeedAll, v.crease));
      compareWithReference(b.stream, f, v.crease, true);
    }
}

TEST(FrameReference, RandomViewsOfTheCubeOfQuads) {
  Rng rng(43);
  for (int i = 0; i < 10; ++i) {
    SCOPED_TRACE("view " + std::to_string(i));
    const RandomView v = randomView(rng, i);
    StreamBuilder b(v.view);
    addCubeOfQuads(b, v.modelview);
    const Frame f = built(b.stream, options(kNeedAll, v.crease));
    EXPECT_EQ(f.locations.size(), 8u);
    compareWithReference(b.stream, f, v.crease, true);
  }
}

// Mixed windings and mirrored modelviews: silhouettes and creases still match
// the reference, which makes windings consistent per edge.
TEST(FrameReference, MixedWindingAndMirroredViews) {
  Rng rng(44);
  for (const NamedMesh& nm : testMeshes())
    for (int i = 0; i < 6; ++i) {
      SCOPED_TRACE(nm.name + ", view " + std::to_string(i));
      Mesh m = nm.mesh;
      for (size_t t = 0; t < m.triangleCount(); ++t)
        if (rng.below(3) == 0) flipTriangle(m, t);
      const RandomView v = randomView(rng, i);
      StreamBuilder b(v.view);
      b.addTriangles(m, (i % 3 == 0) ? v.modelview * scale(-1, 1, 1) : v.modelview);
      const Frame f = built(b.stream, options(kNeedAll, v.crease));
      compareWithReference(b.stream, f, v.crease, false);
    }
}

// Flipping windings does not change the eye-space geometry: the frame's
// silhouettes and creases are the clean mesh's.
TEST(FrameProperties, MixedWindingGivesTheCleanSilhouettes) {
  Rng rng(45);
  for (const NamedMesh& nm : testMeshes()) {
    SCOPED_TRACE(nm.name);
    const RandomView v = randomView(rng, 0);
    StreamBuilder clean(v.view);
    clean.addTriangles(nm.mesh, v.modelview);
    const Frame ref = built(clean.stream, options(kNeedAll, v.crease));
    for (int trial = 0; trial < 3; ++trial) {
      Mesh m = nm.mesh;
      for (size_t t = 0; t < m.triangleCount(); ++t)
        if (rng.below(2) == 0) flipTriangle(m, t);
      StreamBuilder b(v.view);
      b.addTriangles(m, v.modelview);
      const Frame f = built(b.stream, options(kNeedAll, v.crease));
      const std::vector<uint32_t> map = matchLocations(ref, f, 1e-6 * extentOf(ref));
      EXPECT_EQ(edgeSet(f, kEdgeSilhouette, &map), edgeSet(ref, kEdgeSilhouette));
      EXPECT_EQ(edgeSet(f, kEdgeCrease, &map), edgeSet(ref, kEdgeCrease));
      EXPECT_EQ(f.silhouettes, ref.silhouettes);
      EXPECT_EQ(f.creases, ref.creases);
    }
  }
}

// Feeding the welded positions back in welds to the same locations.
TEST(FrameProperties, WeldTwiceIsOnce) {
  Rng rng(46);
  std::vector<std::pair<std::string, Stream>> scenes;
  {
    StreamBuilder b;
    addCubeOfQuads(b, genericView());
    scenes.push_back({"cube of quads", b.stream});
  }
  {
    // A soup whose copies of each corner are jittered well within the tolerance.
    Mesh m = soup(bumpySphere(3));
    for (auto& p : m.positions)
      for (float& x : p) x += float(rng.uniform(-2e-7, 2e-7));
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -5) * rotate(40, 1, 1, 0));
    scenes.push_back({"jittered soup", b.stream});
  }
  {
    StreamBuilder b(orthoView());
    b.addTriangles(soup(torus(20, 10)), randomView(rng, 1).modelview);
    b.addTriangles(heightfield(6, 6, 0.3), translate(0.5, 0, -6));
    scenes.push_back({"torus soup and heightfield", b.stream});
  }
  for (const auto& [name, s] : scenes) {
    SCOPED_TRACE(name);
    const Frame once = built(s);
    // The welded corners, one triangle batch under the identity.
    Mesh again;
    for (const Triangle& t : once.triangles)
      for (uint32_t v : t.v) {
        again.positions.push_back(once.locations[once.vertices[v].location]);
        again.triangles.push_back(uint32_t(again.positions.size() - 1));
      }
    View view;
    view.projection = s.transforms[0].projection;
    view.viewport = s.transforms[0].viewport;
    view.depth_range = s.transforms[0].depth_range;
    StreamBuilder b(view);
    b.addTriangles(again, identity());
    const Frame twice = built(b.stream);
    EXPECT_EQ(twice.locations.size(), once.locations.size());
    EXPECT_EQ(locationPartition(twice), locationPartition(once));
    const std::vector<uint32_t> map = matchLocations(once, twice, 1e-6 * extentOf(once));
    for (uint32_t m : map) EXPECT_NE(m, kNone);
    EXPECT_EQ(edgeFaceCounts(twice, &map), edgeFaceCounts(once));
    EXPECT_EQ(edgeSet(twice, kEdgeCrease, &map), edgeSet(once, kEdgeCrease));
    EXPECT_EQ(twice.boundary, once.boundary);
  }
}

// Shuffling the triangles (and their corners, cyclically, and the vertex
// buffer) leaves the edges, their faces and every flag unchanged.
TEST(FrameProperties, ShuffleInvariance) {
  Rng rng(47);
  for (const NamedMesh& nm : testMeshes())
    for (int i = 0; i < 3; ++i) {
      SCOPED_TRACE(nm.name + ", view " + std::to_string(i));
      const RandomView v = randomView(rng, i);
      StreamBuilder clean(v.view);
      clean.addTriangles(nm.mesh, v.modelview);
      const Frame ref = built(clean.stream, options(kNeedAll, v.crease));

      const Mesh& m = nm.mesh;
      std::vector<uint32_t> perm(m.positions.size());  // old vertex -> new
      std::iota(perm.begin(), perm.end(), 0u);
      for (size_t k = perm.size(); k > 1; --k) std::swap(perm[k - 1], perm[rng.below(uint32_t(k))]);
      Mesh sh = m;
      for (size_t k = 0; k < perm.size(); ++k) {
        sh.positions[perm[k]] = m.positions[k];
        if (!m.normals.empty()) sh.normals[perm[k]] = m.normals[k];
      }
      std::vector<uint32_t> order(m.triangleCount());
      std::iota(order.begin(), order.end(), 0u);
      for (size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[rng.below(uint32_t(k))]);
      sh.triangles.clear();
      for (uint32_t t : order) {
        const uint32_t r = rng.below(3);
        for (uint32_t k = 0; k < 3; ++k) sh.triangles.push_back(perm[m.triangles[3 * t + (k + r) % 3]]);
      }
      StreamBuilder b(v.view);
      b.addTriangles(sh, v.modelview);
      const Frame f = built(b.stream, options(kNeedAll, v.crease));
      EXPECT_EQ(f.locations.size(), ref.locations.size());
      EXPECT_EQ(f.edges.size(), ref.edges.size());
      EXPECT_EQ(f.boundary, ref.boundary);
      EXPECT_EQ(f.nonmanifold, ref.nonmanifold);
      EXPECT_EQ(f.silhouettes, ref.silhouettes);
      EXPECT_EQ(f.creases, ref.creases);
      EXPECT_EQ(f.degenerate, ref.degenerate);
      const std::vector<uint32_t> map = matchLocations(ref, f, 1e-6 * extentOf(ref));
      EXPECT_EQ(edgeFaceCounts(f, &map), edgeFaceCounts(ref));
      for (uint32_t flag : {kEdgeBoundary, kEdgeSilhouette, kEdgeCrease, kEdgeNonManifold})
        EXPECT_EQ(edgeSet(f, flag, &map), edgeSet(ref, flag)) << "flag " << flag;
    }
  // The cube's six quads in another batch order.
  StreamBuilder a, b;
  addCubeOfQuads(a, genericView());
  const Mesh q = transformed(quad(), translate(0, 0, 1));
  const auto rot = cubeFaceRotations();
  for (int k : {3, 0, 5, 1, 4, 2}) b.addTriangles(q, genericView() * rot[k]);
  const Frame fa = built(a.stream), fb = built(b.stream);
  const std::vector<uint32_t> map = matchLocations(fa, fb, 1e-5);
  EXPECT_EQ(edgeFaceCounts(fb, &map), edgeFaceCounts(fa));
  EXPECT_EQ(edgeSet(fb, kEdgeSilhouette, &map), edgeSet(fa, kEdgeSilhouette));
  EXPECT_EQ(edgeSet(fb, kEdgeCrease, &map), edgeSet(fa, kEdgeCrease));
}

// Giving every corner its own colour (or texcoord, or normal) splits
// vertices, never locations or edges.
TEST(FrameProperties, AttributeSplitInvariance) {
  Rng rng(48);
  for (const NamedMesh& nm : testMeshes()) {
    SCOPED_TRACE(nm.name);
    const RandomView v = randomView(rng, 0);
    Mesh white = nm.mesh;
    white.normals.clear();
    white.colors.assign(white.positions.size(), {1, 1, 1, 1});
    StreamBuilder clean(v.view);
    clean.addTriangles(white, v.modelview);
    const Frame ref = built(clean.stream, options(kNeedAll, v.crease));
    EXPECT_EQ(ref.vertices.size(), white.positions.size());
    for (int attr = 0; attr < 3; ++attr) {
      SCOPED_TRACE(attr == 0 ? "colours" : attr == 1 ? "texcoords" : "normals");
      Mesh split = soup(white);
      for (size_t k = 0; k < split.positions.size(); ++k) {
        if (attr == 0) split.colors[k] = {float(rng.uniform()), float(rng.uniform()), float(rng.uniform()), 1};
        if (attr == 1) split.texcoords.push_back({float(k), 0, 0, 1});
        if (attr == 2) split.normals.push_back({float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 1});
      }
      StreamBuilder b(v.view);
      b.addTriangles(split, v.modelview);
      const Frame f = built(b.stream, options(kNeedAll, v.crease));
      EXPECT_EQ(f.vertices.size(), split.positions.size());
      EXPECT_EQ(f.locations.size(), ref.locations.size());
      const std::vector<uint32_t> map = matchLocations(ref, f, 1e-6 * extentOf(ref));
      EXPECT_EQ(edgeFaceCounts(f, &map), edgeFaceCounts(ref));
      for (uint32_t flag : {kEdgeBoundary, kEdgeSilhouette, kEdgeCrease})
        EXPECT_EQ(edgeSet(f, flag, &map), edgeSet(ref, flag)) << "flag " << flag;
      // Corner normals are built from face normals, not the program's.
      ASSERT_EQ(f.corner_normals.size(), ref.corner_normals.size());
    }
  }
}

// The program's normals under random affine modelviews (shears, mirrors,
// non-uniform scales): sign(det) * cofactor, normalized.
TEST(FrameProperties, VertexNormalsFollowTheCofactor) {
  Rng rng(49);
  const Mesh m = icosphere(1);
  for (int i = 0; i < 20; ++i) {
    SCOPED_TRACE(i);
    Mat4 a = identity();
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) a[col * 4 + row] = float(rng.uniform(-1.5, 1.5));
    if (std::fabs(det3(a)) < 0.05) continue;
    const Mat4 mv = translate(0, 0, -10) * a;
    StreamBuilder b;
    b.addTriangles(m, mv);
    const Frame f = built(b.stream);
    const Mesh expected = transformed(m, mv);
    ASSERT_EQ(f.locations.size(), m.positions.size());
    for (size_t k = 0; k < m.positions.size(); ++k) {
      const Vec3 eye = v3(expected.positions[k]);
      uint32_t l = kNone;
      for (size_t j = 0; j < f.locations.size(); ++j)
        if (norm(sub(v3(f.locations[j]), eye)) < 1e-4) l = uint32_t(j);
      ASSERT_NE(l, kNone) << "vertex " << k;
      for (const Vertex& v : f.vertices)
        if (v.location == l) {
          ASSERT_LT(v.normal, f.normals.size());
          EXPECT_LT(angleBetween(v3(f.normals[v.normal]), v3(expected.normals[k])), 1e-5) << "vertex " << k;
        }
    }
  }
}

TEST(FrameProperties, ScreenMatchesTheProjection) {
  Rng rng(50);
  for (int i = 0; i < 10; ++i) {
    SCOPED_TRACE(i);
    RandomView v = randomView(rng, i);
    v.view.viewport = {int32_t(rng.below(100)), int32_t(rng.below(100)), 200 + int32_t(rng.below(800)),
                       200 + int32_t(rng.below(600))};
    v.view.depth_range = {float(rng.uniform(0, 0.4)), float(rng.uniform(0.6, 1))};
    StreamBuilder b(v.view);
    b.addTriangles(torus(16, 8), v.modelview);
    const Frame f = built(b.stream);
    ASSERT_EQ(f.screen.size(), f.vertices.size());
    for (size_t k = 0; k < f.vertices.size(); ++k) {
      const Vec3 eye = v3(f.locations[f.vertices[k].location]);
      const Vec4 c = apply(v.view.projection, {eye[0], eye[1], eye[2], 1.0});
      const auto& vp = v.view.viewport;
      const auto& dr = v.view.depth_range;
      const double x = vp[0] + (c[0] / c[3] + 1) * 0.5 * vp[2], y = vp[1] + (c[1] / c[3] + 1) * 0.5 * vp[3],
                   z = dr[0] + (c[2] / c[3] + 1) * 0.5 * (dr[1] - dr[0]);
      EXPECT_NEAR(f.screen[k][0], x, 1e-2) << k;
      EXPECT_NEAR(f.screen[k][1], y, 1e-2) << k;
      EXPECT_NEAR(f.screen[k][2], z, 1e-5) << k;
      EXPECT_NEAR(f.screen[k][3], c[3], 1e-5 * std::max(1.0, std::fabs(c[3]))) << k;
    }
  }
}

// Random subsets of needs compute the same things as the full build.
TEST(FrameProperties, RandomNeedsAgreeWithAll) {
  Rng rng(51);
  StreamBuilder b;
  b.addTriangles(bumpySphere(5), translate(-1, 0, -6));
  b.addTriangles(torus(12, 8), translate(1.5, 0, -6) * rotate(50, 1, 0, 0));
  Mesh l;
  l.addPosition(0, 0, 0);
  l.addPosition(0, 1, 0);
  l.lines = {0, 1};
  b.add(l, translate(-1, 0, -6));
  const Frame all = built(b.stream);
  for (int i = 0; i < 30; ++i) {
    const uint32_t needs = rng.below(kNeedAll + 1);
    SCOPED_TRACE("needs " + std::to_string(needs));
    const BuildOptions o = options(needs);
    const Frame f = built(b.stream, o);
    const uint32_t c = f.computed;
    EXPECT_EQ(c & closeNeeds(needs), closeNeeds(needs));  // exactness: FrameNeeds tests
    expectSameAsFullBuild(f, all);
  }
}

// A random sequence of frames through one cache: lists recompiled, buffers
// rewritten, modelviews turning, needs changing; every cached frame equals an
// uncached build.
TEST(FrameProperties, CachedFramesEqualUncachedOnes) {
  Rng rng(52);
  FrameCache cache(size_t(1) << 20);
  uint32_t versions[4] = {1, 1, 1, 1};
  float bumps[4] = {0, 0, 0, 0};
  const Mesh meshes[4] = {bumpySphere(6, 1), torus(12, 6), cylinder(9), heightfield(5, 4, 0.3)};
  const SourceKind kinds[4] = {SourceKind::DisplayList, SourceKind::BufferObject, SourceKind::Immediate,
                               SourceKind::ClientArray};
  uint64_t hits = 0;
  for (int frame = 0; frame < 40; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const uint32_t k = rng.below(4);
    if (rng.below(3) == 0) {
      ++versions[k];
      bumps[k] += 0.01f;
    }
    StreamBuilder b;
    b.stream.frame = uint64_t(frame);
    for (uint32_t j = 0; j < 4; ++j) {
      if (rng.below(5) == 0) continue;  // sometimes not drawn
      Mesh m = meshes[j];
      m.positions[0][0] += bumps[j];
      const Source src{kinds[j], (kinds[j] == SourceKind::Immediate || kinds[j] == SourceKind::ClientArray) ? 0u : j + 1,
                       (kinds[j] == SourceKind::Immediate || kinds[j] == SourceKind::ClientArray) ? 0u : versions[j]};
      b.addTriangles(m, translate(2.0 * j - 3, 0, -8) * rotate(frame * 7.0 * (j + 1), 0.3, 1, 0.1), src);
    }
    if (b.stream.batches.empty()) continue;
    const BuildOptions o = options(rng.below(4) ? uint32_t(kNeedAll) : rng.below(kNeedAll + 1), rng.below(2) ? 60.0 : 25.0);
    const Frame f = built(b.stream, o, &cache);
    hits += f.cache_hits;
    Frame fresh;
    buildFrame(b.stream, o, fresh);
    EXPECT_EQ(diffFrames(fresh, f), "");
    EXPECT_LE(cache.bytes(), size_t(1) << 20);
  }
  EXPECT_GT(hits, 0u) << "nothing was ever reused";
}

// ---------------------------------------------------------------------------
// The shortcuts against the full eye-space weld

// A frame built with every shortcut turned off: every range welded in eye
// space, nothing kept from an earlier frame.
Frame fullWeld(const Stream& s, const BuildOptions& o) {
  setBuildShortcuts(false);
  Frame f;
  buildFrame(s, o, f);
  setBuildShortcuts(true);
  return f;
}

// Builds with and without the shortcuts; every array must agree.
void expectShortcutsAgree(const Stream& s, const BuildOptions& o = options()) {
  const Frame fast = built(s, o);
  EXPECT_EQ(diffFrames(fullWeld(s, o), fast), "");
}

struct Stats {
  uint64_t one_to_one = 0, welded = 0, kept_frames = 0, kept_topologies = 0;
};
Stats statsSince(const BuildStats& before) {
  const BuildStats& now = buildStats();
  return {now.one_to_one_ranges - before.one_to_one_ranges, now.welded_ranges - before.welded_ranges,
          now.kept_frames - before.kept_frames, now.kept_topologies - before.kept_topologies};
}

TEST(FrameShortcuts, IsolatedObjectsAreTakenOneToOne) {
  Rng rng(60);
  for (const NamedMesh& nm : testMeshes())
    for (int i = 0; i < 3; ++i) {
      SCOPED_TRACE(nm.name + ", view " + std::to_string(i));
      const RandomView v = randomView(rng, i);
      for (const Mesh& m : {nm.mesh, soup(nm.mesh)}) {
        StreamBuilder b(v.view);
        b.addTriangles(m, v.modelview);
        const BuildStats before = buildStats();
        expectShortcutsAgree(b.stream, options(kNeedAll, v.crease));
        EXPECT_EQ(statsSince(before).one_to_one, 1u) << "one object alone: nothing to weld it to";
      }
    }
}

TEST(FrameShortcuts, OverlappingObjectsAreWelded) {
  {
    SCOPED_TRACE("two cubes sharing a face");
    StreamBuilder b;
    b.addTriangles(cube(), translate(-1, 0, -8) * rotate(20, 0, 1, 0));
    b.addTriangles(cube(), translate(-1, 0, -8) * rotate(20, 0, 1, 0) * translate(2, 0, 0));
    const BuildStats before = buildStats();
    const Frame f = built(b.stream);
    EXPECT_EQ(statsSince(before).welded, 2u);
    EXPECT_EQ(f.locations.size(), 12u) << "the shared face's four corners weld";
    EXPECT_EQ(f.nonmanifold, 5u) << "the shared face's sides and diagonal have four faces each";
    expectShortcutsAgree(b.stream);
  }
  {
    SCOPED_TRACE("the cube of six quads");
    StreamBuilder b;
    addCubeOfQuads(b, genericView());
    const BuildStats before = buildStats();
    const Frame f = built(b.stream);
    EXPECT_EQ(statsSince(before).welded, 6u);
    EXPECT_EQ(f.locations.size(), 8u);
    EXPECT_EQ(f.edges.size(), 18u);
    expectShortcutsAgree(b.stream);
  }
  {
    SCOPED_TRACE("a sphere apart, a torus and a cube whose boxes overlap, a grid with lines apart");
    StreamBuilder b;
    b.addTriangles(icosphere(2), translate(-4, 0, -10));
    b.addTriangles(torus(16, 8), translate(0.5, 0, -10) * rotate(30, 1, 0, 0));
    b.addTriangles(coloredCube(), translate(1.2, 0.2, -10) * scale(0.5, 0.5, 0.5));
    Mesh g = grid(4, 3);
    g.lines = {0, 1, 1, 2, 2, 7, 5, 5};
    g.points = {3, 8};
    b.add(g, translate(4, 0, -10));
    const BuildStats before = buildStats();
    built(b.stream);
    const Stats st = statsSince(before);
    // The torus and the cube share no location: one to one as well.
    EXPECT_EQ(st.one_to_one, 4u);
    EXPECT_EQ(st.welded, 0u);
    for (uint32_t needs : {uint32_t(kNeedAll), uint32_t(kNeedEdges), uint32_t(kNeedLocations),
                           uint32_t(kNeedSilhouettes | kNeedScreen)})
      expectShortcutsAgree(b.stream, options(needs));
  }
}

// Boxes that overlap are not enough to weld two objects: only locations
// within the tolerance of each other's are. A cube standing on a floor and
// one in a torus's hole are taken one to one (and keep their topology when
// only the view turns); a cube with a corner on a floor's vertex welds.
TEST(FrameShortcuts, OverlappingBoxesWeldOnlyWhereLocationsMeet) {
  const Mat4 floor = translate(0, -1, -10) * rotate(-70, 1, 0, 0) * scale(3, 3, 3);
  struct Case {
    const char* name;
    Mesh other;
    Mat4 other_mv, cube_mv;
    bool one_to_one;
    size_t locations;
  };
  const Case cases[] = {
      {"a cube standing on a floor between its vertices", grid(4, 3), floor,
       floor * translate(0.1, 0.15, 0.2) * scale(0.2, 0.2, 0.2), true, 20 + 8},
      {"a cube with a corner on a floor's vertex", grid(4, 3), floor,
       floor * translate(0.7, 1.0 / 3.0 + 0.2, 0.2) * scale(0.2, 0.2, 0.2), false, 20 + 8 - 1},
      {"a cube in a torus's hole", torus(16, 8), translate(0, 0, -8) * rotate(30, 1, 0, 0),
       translate(0, 0, -8) * rotate(30, 1, 0, 0) * scale(0.3, 0.3, 0.3), true, 16 * 8 + 8},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    StreamBuilder b;
    b.addTriangles(c.other, c.other_mv, {SourceKind::DisplayList, 1, 1});
    b.addTriangles(cube(), c.cube_mv, {SourceKind::DisplayList, 2, 1});
    const BuildStats before = buildStats();
    const Frame f = built(b.stream);
    const Stats st = statsSince(before);
    EXPECT_EQ(st.one_to_one, c.one_to_one ? 2u : 0u);
    EXPECT_EQ(st.welded, c.one_to_one ? 0u : 2u);
    EXPECT_EQ(f.locations.size(), c.locations);
    expectShortcutsAgree(b.stream);

    // The whole scene turned: the same topology, kept.
    FrameCache cache(size_t(4) << 20);
    Frame reused;
    buildFrame(b.stream, options(), reused, &cache);
    StreamBuilder turned;
    turned.addTriangles(c.other, rotate(3, 0, 0, 1) * c.other_mv, {SourceKind::DisplayList, 1, 1});
    turned.addTriangles(cube(), rotate(3, 0, 0, 1) * c.cube_mv, {SourceKind::DisplayList, 2, 1});
    const BuildStats mid = buildStats();
    buildFrame(turned.stream, options(), reused, &cache);
    EXPECT_EQ(statsSince(mid).kept_topologies, c.one_to_one ? 1u : 0u);
    EXPECT_EQ(diffFrames(fullWeld(turned.stream, options()), reused), "");
  }
}

// Where the eye-space tolerance could merge an object's own locations, the
// object is welded in eye space even when it is alone.
TEST(FrameShortcuts, ObjectsTheModelviewSquashesAreWelded) {
  struct Case {
    const char* name;
    Mat4 modelview;
    bool one_to_one;
  };
  for (const Case& c : {Case{"rotated", translate(0, 0, -6) * rotate(40, 1, 2, 0), true},
                        Case{"scaled 1e-3 uniformly", translate(0, 0, -6) * scale(1e-3, 1e-3, 1e-3), true},
                        Case{"squashed 1e6:1", translate(0, 0, -8) * scale(1e3, 1, 1e-3), false},
                        Case{"z collapsed", translate(0, 0, -5) * scale(1, 1, 0), false},
                        Case{"far from the origin", translate(0, 0, -1e6) * translate(-1e6, 0, 0), false}}) {
    SCOPED_TRACE(c.name);
    StreamBuilder b(perspectiveView(0.001, 1e7));
    b.addTriangles(icosphere(3), c.modelview);
    const BuildStats before = buildStats();
    built(b.stream);
    EXPECT_EQ(statsSince(before).one_to_one, c.one_to_one ? 1u : 0u);
    expectShortcutsAgree(b.stream);
  }
  // A tiny object in a huge scene: the scene's tolerance is larger than
  // the gaps between its locations.
  StreamBuilder b;
  b.addTriangles(icosphere(2), translate(0, 0, -5) * scale(1e-4, 1e-4, 1e-4));
  b.addTriangles(icosphere(2), translate(0, 0, -5e3) * scale(1e3, 1e3, 1e3));
  const BuildStats before = buildStats();
  const Frame f = built(b.stream);
  EXPECT_EQ(statsSince(before).one_to_one, 1u);
  EXPECT_LT(f.locations.size(), 2 * icosphere(2).positions.size());
  expectShortcutsAgree(b.stream);
}

TEST(FrameShortcuts, StabilityScenesAgree) {
  Rng rng(62);
  std::vector<std::pair<std::string, Stream>> scenes;
  {
    StreamBuilder b(perspectiveView(1e3, 1e8));
    b.addTriangles(transformed(cube(), translate(1e6, 1e6, 1e6) * scale(1e3, 1e3, 1e3)),
                   translate(0, 0, -1e6) * rotate(30, 1, 0, 0) * translate(-1e6, -1e6, -1e6));
    scenes.push_back({"data at 1e6", b.stream});
  }
  {
    Mesh m = soup(bumpySphere(3));
    for (auto& p : m.positions)
      for (float& x : p) x += float(rng.uniform(-2e-7, 2e-7));
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -5) * rotate(40, 1, 1, 0));
    scenes.push_back({"jittered soup", b.stream});
  }
  {
    Mesh m = icosphere(2);
    m.positions[5] = {NAN, 0, 0};
    m.positions[9] = {INFINITY, 1, 0};
    m.positions[11] = {3e38f, 3e38f, 0};
    StreamBuilder b;
    b.addTriangles(m, translate(0, 0, -5) * scale(10, 10, 10));
    b.addTriangles(cube(), translate(3, 0, -9));
    scenes.push_back({"NaN, Inf and overflowing positions", b.stream});
  }
  {
    StreamBuilder b;
    b.addTriangles(transformed(torus(20, 10), scale(-1, 1, 1)), translate(0, 0, -6) * scale(-1, 1, 1));
    b.addTriangles(cylinder(9), translate(0, 3, -6) * rotate(90, 1, 0, 0) * scale(1, 1, -1));
    scenes.push_back({"mirrored", b.stream});
  }
  {
    StreamBuilder b(orthoView(3));
    Mesh h = heightfield(30, 20, 0.4);
    b.addTriangles(h, rotate(-60, 1, 0, 0));
    b.addTriangles(h, rotate(-60, 1, 0, 0) * translate(2, 0, 0));  // shares an edge with the first
    scenes.push_back({"two heightfields sharing an edge", b.stream});
  }
  for (const auto& [name, s] : scenes) {
    SCOPED_TRACE(name);
    expectShortcutsAgree(s);
    expectShortcutsAgree(s, options(kNeedEdges | kNeedCreases, 30.0));
  }
}

// One Frame built again and again through one cache (as a frame loop
// does): objects turning, moving into and out of each other, lists
// recompiled, frames repeated unchanged, needs changing. Every frame equals
// a fresh build with no shortcuts, and so does the same Frame built again
// without a cache.
TEST(FrameShortcuts, OneFrameBuiltAgainAndAgain) {
  Rng rng(63);
  FrameCache cache(size_t(4) << 20);
  Frame reused, reused_uncached;
  const Mesh meshes[3] = {bumpySphere(7, 2), torus(16, 8), coloredCube()};
  uint32_t versions[3] = {1, 1, 1};
  float bumps[3] = {0, 0, 0};
  const BuildStats before = buildStats();
  Stream s;
  BuildOptions o = options();
  for (int frame = 0; frame < 80; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const uint32_t what = rng.below(10);
    if (frame == 0 || what >= 2) {
      // 0, 1: the same stream again; else move (and sometimes recompile).
      if (what == 9) {
        const uint32_t k = rng.below(3);
        ++versions[k];
        bumps[k] += 0.05f;
      }
      StreamBuilder b;
      const double gap = 2.5 * std::cos(frame * 0.2);  // the objects meet and part
      for (uint32_t j = 0; j < 3; ++j) {
        if (frame > 0 && rng.below(20) == 0) continue;  // sometimes not drawn
        Mesh m = meshes[j];
        m.positions[0][1] += bumps[j];
        b.addTriangles(m, translate((j - 1.0) * gap, 0, -9) * rotate(frame * 5.0 * (j + 1), 0.3, 1, 0.2),
                       {SourceKind::DisplayList, j + 1, versions[j]});
      }
      if (b.stream.batches.empty()) continue;
      s = b.stream;
      if (rng.below(6) == 0) o = options(rng.below(kNeedAll + 1), rng.below(2) ? 60.0 : 25.0);
      else if (rng.below(4) == 0) o = options();
    }
    buildFrame(s, o, reused, &cache);
    EXPECT_EQ(soundness(s, reused, o), "");
    buildFrame(s, o, reused_uncached);
    const Frame reference = fullWeld(s, o);
    EXPECT_EQ(diffFrames(reference, reused), "");
    EXPECT_EQ(diffFrames(reference, reused_uncached), "");
    if (frame % 7 == 3) {
      // Edited by its user: cleared, then built again.
      reused.triangles.clear();
      reused.clear();
    }
  }
  const Stats st = statsSince(before);
  EXPECT_GT(st.kept_frames, 3u) << "unchanged frames were rebuilt";
  EXPECT_GT(st.kept_topologies, 0u) << "frames where only matrices changed rebuilt their topology";
  EXPECT_GT(st.one_to_one, 10u);
  EXPECT_GT(st.welded, 10u);
}

// The static frame of the benchmark's cached build: built again, it keeps
// everything, and says so only in its times and cache fields.
TEST(FrameShortcuts, AnUnchangedFrameIsKept) {
  StreamBuilder b;
  addCubeOfQuads(b, genericView(), {SourceKind::DisplayList, 5, 1});
  b.addTriangles(torus(20, 10), translate(4, 0, -9), {SourceKind::DisplayList, 6, 1});
  FrameCache cache;
  Frame f;
  buildFrame(b.stream, options(), f, &cache);
  const Frame first = f;
  EXPECT_EQ(f.cache_hits, 5u) << "the six quads are one quad's data: the first misses, the others find it";
  const BuildStats before = buildStats();
  buildFrame(b.stream, options(), f, &cache);
  EXPECT_EQ(statsSince(before).kept_frames, 1u);
  EXPECT_EQ(f.cache_hits, 7u);
  for (const Object& o : f.objects) EXPECT_TRUE(o.cached);
  EXPECT_EQ(diffFrames(first, f), "");
  EXPECT_EQ(diffFrames(fullWeld(b.stream, options()), f), "");
  // A list recompiled: rebuilt.
  Stream changed = b.stream;
  changed.data[changed.batches.back().data_offset] += 0.5f;
  changed.batches.back().source.version = 2;
  buildFrame(changed, options(), f, &cache);
  EXPECT_EQ(f.cache_hits, 6u);
  EXPECT_EQ(diffFrames(fullWeld(changed, options()), f), "");
  // The view turned: everything but the topology redone.
  Stream turned = changed;
  for (Transform& t : turned.transforms) t.modelview = rotate(10, 0, 1, 0) * t.modelview;
  const BuildStats before2 = buildStats();
  buildFrame(turned, options(), f, &cache);
  EXPECT_EQ(statsSince(before2).kept_frames, 0u);
  EXPECT_EQ(diffFrames(fullWeld(turned, options()), f), "");
}

// Objects large enough for the second thread (edges built while the rest of
// the frame is assembled), drawn once and twice, through a cache and not.
TEST(FrameShortcuts, LargeObjectsAgree) {
  const Mesh big = soup(torus(220, 120));  // 158,400 corners
  ASSERT_GE(big.positions.size(), 150000u);
  StreamBuilder once, twice;
  once.addTriangles(big, translate(0, 0, -6) * rotate(35, 1, 0.4, 0), {SourceKind::DisplayList, 1, 1});
  once.addTriangles(cube(), translate(3, 0, -7), {SourceKind::DisplayList, 2, 1});
  twice.addTriangles(big, translate(-1.5, 0, -7) * rotate(35, 1, 0.4, 0), {SourceKind::DisplayList, 1, 1});
  twice.addTriangles(big, translate(1.5, 0, -7) * rotate(-35, 1, 0.4, 0), {SourceKind::DisplayList, 1, 1});
  for (const Stream* s : {&once.stream, &twice.stream}) {
    SCOPED_TRACE(s == &once.stream ? "drawn once" : "drawn twice, overlapping");
    const BuildOptions o = options(kNeedEdges | kNeedSilhouettes | kNeedCreases | kNeedObjects);
    const Frame reference = fullWeld(*s, o);
    EXPECT_EQ(diffFrames(reference, built(*s, o)), "");
    FrameCache cache;
    Frame f;
    for (int round = 0; round < 3; ++round) {
      Stream turned = *s;
      for (Transform& t : turned.transforms) t.modelview = rotate(round * 3.0, 0, 1, 0) * t.modelview;
      buildFrame(turned, o, f, &cache);
      EXPECT_EQ(diffFrames(fullWeld(turned, o), f), "") << "round " << round;
    }
  }
}

}  // namespace
}  // namespace restyle::scene
