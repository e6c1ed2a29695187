// Shared gtest expectations for Frame tests.
#pragma once

#include <gtest/gtest.h>

#include "scene/frame.h"

namespace restyle::scene {

// A frame built with fewer needs agrees with the full build `all` of the
// same stream in everything it computed (f.computed), and leaves the flags
// of steps it did not compute unset. ASSERTs return from this function only.
inline void expectSameAsFullBuild(const Frame& f, const Frame& all) {
  const uint32_t c = f.computed;
  EXPECT_TRUE(f.locations == all.locations);
  ASSERT_EQ(f.vertices.size(), all.vertices.size());
  ASSERT_EQ(f.triangles.size(), all.triangles.size());
  for (size_t t = 0; t < f.triangles.size(); ++t) {
    EXPECT_EQ(f.triangles[t].v, all.triangles[t].v) << t;
    const uint32_t mask = kTriangleDegenerate | kTriangleZeroArea | ((c & kNeedSilhouettes) ? kTriangleFront : 0u);
    EXPECT_EQ(f.triangles[t].flags, all.triangles[t].flags & mask) << t;
  }
  EXPECT_EQ(f.segments.size(), all.segments.size());
  EXPECT_EQ(f.points, all.points);
  if (c & kNeedEdges) {
    ASSERT_EQ(f.edges.size(), all.edges.size());
    const uint32_t mask = kEdgeBoundary | kEdgeNonManifold | kEdgeDrawn | ((c & kNeedSilhouettes) ? kEdgeSilhouette : 0u) |
                          ((c & kNeedCreases) ? kEdgeCrease : 0u);
    for (size_t e = 0; e < f.edges.size(); ++e) {
      EXPECT_EQ(f.edges[e].location, all.edges[e].location) << e;
      EXPECT_EQ(f.edges[e].face_count, all.edges[e].face_count) << e;
      EXPECT_EQ(f.edges[e].flags, all.edges[e].flags & mask) << e;
    }
    EXPECT_EQ(f.boundary, all.boundary);
    EXPECT_EQ(f.nonmanifold, all.nonmanifold);
  }
  if (c & kNeedSilhouettes) {
    EXPECT_EQ(f.silhouettes, all.silhouettes);
  }
  if (c & kNeedCreases) {
    EXPECT_EQ(f.creases, all.creases);
  }
  if (c & kNeedFaceNormals) {
    EXPECT_TRUE(f.face_normals == all.face_normals);
  }
  if (c & kNeedVertexNormals) {
    EXPECT_TRUE(f.normals == all.normals);
  }
  if (c & kNeedSmoothNormals) {
    EXPECT_TRUE(f.corner_normals == all.corner_normals);
  }
  if (c & kNeedScreen) {
    EXPECT_EQ(f.screen, all.screen);
  }
  if (c & kNeedObjects) {
    ASSERT_EQ(f.objects.size(), all.objects.size());
    for (size_t k = 0; k < f.objects.size(); ++k) EXPECT_EQ(f.objects[k].id, all.objects[k].id);
  }
}

}  // namespace restyle::scene
