// GPU-ready buffers from a Frame: the layout shared with GLSL, filled from a
// hand-built quad pair.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/gpu.h"

namespace rs = restyle::scene;

namespace {

//  3 --- 2
//  | \ B |     two triangles sharing the diagonal 0-2, at z = -2,
//  | A \ |     normals +z (towards the eye at the origin)
//  0 --- 1
rs::Stream quad() {
  rs::Stream s;
  s.states.push_back({});
  rs::Transform t;
  t.modelview = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  t.projection = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, -1, 0, 0, -0.2f, 0};
  t.viewport = {0, 0, 64, 64};
  s.transforms.push_back(t);
  rs::Batch b;
  b.primitive = rs::Primitive::Triangles;
  b.vertex_count = 4;
  b.index_count = 6;
  s.data = {0, 0, -2, 1, 1, 0, -2, 1, 1, 1, -2, 1, 0, 1, -2, 1};
  s.indices = {0, 1, 2, 0, 2, 3};
  s.batches.push_back(b);
  return s;
}

}  // namespace

TEST(GpuBuffers, QuadPairLayout) {
  const rs::Stream s = quad();
  rs::Frame f;
  rs::buildFrame(s, {}, f);
  ASSERT_EQ(rs::checkFrame(f), "");
  rs::GpuBuffers g;
  rs::buildGpuBuffers(s, f, g);
  ASSERT_EQ(g.vertices.size(), 4u);
  EXPECT_EQ(g.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_FLOAT_EQ(g.vertices[2].position.x, 1);
  EXPECT_FLOAT_EQ(g.vertices[2].position.z, -2);
  EXPECT_FLOAT_EQ(g.vertices[0].normal.z, 1) << "no program normal: the smooth normal";
  EXPECT_EQ(g.vertices[0].normal.w, 0) << "not given by the program";
  EXPECT_FLOAT_EQ(g.vertices[0].color.x, 1) << "no colour: white";
  ASSERT_EQ(g.edges.size(), 5u);
  int two_faces = 0, boundary = 0;
  for (const auto& e : g.edges) {
    if (e.info.w & RS_EDGE_TWO_FACES) {
      ++two_faces;
      // The diagonal: both normals +z, oriented consistently.
      EXPECT_FLOAT_EQ(e.n0.z, 1);
      EXPECT_FLOAT_EQ(e.n1.z, 1);
      EXPECT_EQ(std::min(e.info.x, e.info.y), 0u);
      EXPECT_EQ(std::max(e.info.x, e.info.y), 2u);
    }
    if (e.info.w & RS_EDGE_BOUNDARY) ++boundary;
  }
  EXPECT_EQ(two_faces, 1);
  EXPECT_EQ(boundary, 4);
  ASSERT_EQ(g.batches.size(), 1u);
  EXPECT_FLOAT_EQ(g.batches[0].projection.m[11], -1);
  EXPECT_FLOAT_EQ(g.batches[0].viewport.z, 64);
  EXPECT_EQ(g.batches[0].info.z, 2u);
}

TEST(GpuBuffers, FlippedSecondFaceIsReoriented) {
  rs::Stream s = quad();
  s.indices = {0, 1, 2, 0, 3, 2};  // triangle B wound the other way
  rs::Frame f;
  rs::buildFrame(s, {}, f);
  rs::GpuBuffers g;
  rs::buildGpuBuffers(s, f, g);
  for (const auto& e : g.edges)
    if (e.info.w & RS_EDGE_TWO_FACES) {
      EXPECT_FLOAT_EQ(e.n0.z * e.n1.z, 1) << "after reorientation the normals agree";
      EXPECT_FALSE(e.info.w & RS_EDGE_SILHOUETTE) << "mixed winding is not a silhouette";
    }
  EXPECT_EQ(f.silhouettes, 0u);
}

namespace {
// Column-major m * (x, y, z, w).
std::array<float, 4> apply(const restyle::gpu::mat4& m, const restyle::gpu::vec4& p) {
  std::array<float, 4> r{};
  const float v[4] = {p.x, p.y, p.z, p.w};
  for (int row = 0; row < 4; ++row)
    for (int k = 0; k < 4; ++k) r[row] += m.m[4 * k + row] * v[k];
  return r;
}
}  // namespace

// The geometry is in the batch's object space: to_eye takes it back to the
// Frame's eye space, normal_to_eye the normals; moving the camera keeps it.
TEST(GpuBuffers, ObjectSpaceGeometryIsKeptWhileTheModelviewMoves) {
  rs::Stream s = quad();
  // Scaled by 2 in x (not a rotation: normals need the inverse transpose),
  // turned about z, moved.
  const float c = std::cos(0.5f), sn = std::sin(0.5f);
  s.transforms[0].modelview = {2 * c, 2 * sn, 0, 0, -sn, c, 0, 0, 0, 0, 1, 0, 0.5f, -0.25f, -1, 1};
  rs::FrameCache cache;
  rs::Frame f;
  rs::buildFrame(s, {}, f, &cache);
  rs::GpuBuffers g;
  rs::buildGpuBuffers(s, f, g);
  EXPECT_TRUE(g.geometry_rebuilt);
  EXPECT_FALSE(g.view_dependent);
  ASSERT_EQ(g.vertices.size(), f.vertices.size());
  auto expectEye = [&](const rs::Frame& frame, const rs::GpuBuffers& b) {
    for (size_t v = 0; v < frame.vertices.size(); ++v) {
      const auto e = apply(b.batches[0].to_eye, b.vertices[v].position);
      const auto& want = frame.locations[frame.vertices[v].location];
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k] / e[3], want[k], 1e-5) << "vertex " << v;
      const auto& n = b.vertices[v].normal;
      const auto ne = apply(b.batches[0].normal_to_eye, {n.x, n.y, n.z, 0});
      const float len = std::sqrt(ne[0] * ne[0] + ne[1] * ne[1] + ne[2] * ne[2]);
      EXPECT_NEAR(ne[2] / len, 1, 1e-5) << "the quad faces the eye: +z";
    }
  };
  expectEye(f, g);
  const uint64_t version = g.geometry_version;
  const auto first = g.vertices[2].position;
  s.transforms[0].modelview[12] += 0.75f;  // the camera moves
  rs::buildFrame(s, {}, f, &cache);
  rs::buildGpuBuffers(s, f, g);
  EXPECT_FALSE(g.geometry_rebuilt);
  EXPECT_EQ(g.geometry_version, version);
  EXPECT_EQ(g.vertices[2].position.x, first.x);
  expectEye(f, g);
  // A singular modelview (a planar projection): eye space in the buffer,
  // the identity as to_eye, and rebuilt every frame.
  s.transforms[0].modelview = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, -2, 1};
  rs::buildFrame(s, {}, f, &cache);
  rs::buildGpuBuffers(s, f, g);
  EXPECT_TRUE(g.view_dependent);
  EXPECT_EQ(g.batches[0].to_eye.m[10], 1);
  expectEye(f, g);
  rs::buildFrame(s, {}, f, &cache);
  rs::buildGpuBuffers(s, f, g);
  EXPECT_TRUE(g.geometry_rebuilt);
}
