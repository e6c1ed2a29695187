// GPU-ready buffers from a Frame: the layout shared with GLSL, filled from a
// hand-built quad pair.
#include <gtest/gtest.h>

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
