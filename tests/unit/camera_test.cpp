// Eye space for captured clip positions (intercept/glsl/camera.h): the
// program's projection found among its mat4 uniforms only when it explains
// the positions, a fit otherwise, and the mirror's batch of a captured draw.
#include <gtest/gtest.h>

#include <cmath>

#include "intercept/glsl/camera.h"
#include "intercept/mirror.h"
#include "tests/unit/fake_sink.h"

namespace ri = restyle::intercept;
namespace rs = restyle::scene;
using ri::glsl::Mat4;

namespace {

Mat4 perspective(float fov_degrees, float aspect, float n, float f) {
  const float t = 1.0f / std::tan(fov_degrees * 3.14159265f / 360.0f);
  Mat4 p{};
  p[0] = t / aspect;
  p[5] = t;
  p[10] = -(f + n) / (f - n);
  p[11] = -1;
  p[14] = -2 * f * n / (f - n);
  return p;
}

Mat4 ortho(float l, float r, float b, float t, float n, float f) {
  Mat4 p{};
  p[0] = 2 / (r - l);
  p[5] = 2 / (t - b);
  p[10] = -2 / (f - n);
  p[12] = -(r + l) / (r - l);
  p[13] = -(t + b) / (t - b);
  p[14] = -(f + n) / (f - n);
  p[15] = 1;
  return p;
}

// Eye-space points of a box in front of the camera, and their clip positions under p.
struct Points {
  std::vector<float> eye, clip;
};
Points box(const Mat4& p) {
  Points pts;
  for (int i = 0; i < 27; ++i) {
    const float e[4] = {float(i % 3) - 1.0f, float(i / 3 % 3) - 1.0f, -5.0f - float(i / 9), 1.0f};
    pts.eye.insert(pts.eye.end(), e, e + 4);
    for (int row = 0; row < 4; ++row) {
      float c = 0;
      for (int k = 0; k < 4; ++k) c += p[k * 4 + row] * e[k];
      pts.clip.push_back(c);
    }
  }
  return pts;
}

TEST(Camera, TheProgramsProjectionIsFoundAmongItsUniforms) {
  const Mat4 p = perspective(50, 1.5f, 0.5f, 100);
  Points pts = box(p);
  // A model-view and a light's projection of another shape come first.
  const Mat4 model{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 3, 4, 1};
  const Mat4 light = perspective(90, 1, 1, 10);
  const ri::glsl::Camera cam = ri::glsl::findCamera({model, light, p}, pts.clip.data(), 27, 4, 1.5f, 60);
  EXPECT_EQ(cam.way, rs::EyeSpace::Uniform);
  EXPECT_EQ(cam.projection, p);
  ASSERT_TRUE(ri::glsl::toEye(cam.projection, pts.clip.data(), 27, 4));
  for (size_t i = 0; i < pts.eye.size(); ++i) EXPECT_NEAR(pts.clip[i], pts.eye[i], 1e-4) << i;
}

TEST(Camera, AProjectionThatDoesNotExplainThePositionsIsRefused) {
  const Mat4 p = perspective(50, 1.5f, 0.5f, 100);
  const Points pts = box(p);
  EXPECT_TRUE(ri::glsl::explains(p, pts.clip.data(), 27, 4));
  EXPECT_FALSE(ri::glsl::explains(perspective(50, 1.5f, 2.0f, 100), pts.clip.data(), 27, 4)) << "another near plane";
  EXPECT_FALSE(ri::glsl::explains(perspective(50, 1.5f, 0.5f, 20), pts.clip.data(), 27, 4)) << "another far plane";
  Mat4 mvp = p;  // a projection times a model-view that turns: no projection's bottom row
  mvp[2] = 0.3f;
  EXPECT_FALSE(ri::glsl::explains(mvp, pts.clip.data(), 27, 4));
  // What clip positions cannot tell: the horizontal and vertical scale. A
  // projection with the positions' near and far but another field of view
  // explains them too (the screen stays exact; eye-space angles follow it).
  EXPECT_TRUE(ri::glsl::explains(perspective(70, 1.5f, 0.5f, 100), pts.clip.data(), 27, 4));
}

TEST(Camera, WithoutTheProjectionNearAndFarAreFittedAndTheScreenIsExact) {
  const Mat4 p = perspective(50, 1.5f, 0.5f, 100);
  Points pts = box(p);
  const std::vector<float> clip = pts.clip;
  const ri::glsl::Camera cam = ri::glsl::findCamera({}, pts.clip.data(), 27, 4, 1.5f, 60);
  EXPECT_EQ(cam.way, rs::EyeSpace::Fit);
  EXPECT_NEAR(cam.projection[10], p[10], 1e-4);  // near and far
  EXPECT_NEAR(cam.projection[14], p[14], 1e-4);
  EXPECT_EQ(cam.projection[11], -1);
  EXPECT_NEAR(cam.projection[5], 1.0 / std::tan(30 * 3.14159265 / 180), 1e-5);  // the assumed 60 degrees
  ASSERT_TRUE(ri::glsl::toEye(cam.projection, pts.clip.data(), 27, 4));
  for (size_t i = 0; i < 27; ++i) {
    const float* e = &pts.clip[4 * i];
    EXPECT_NEAR(e[2], pts.eye[4 * i + 2], 1e-3) << "eye z is exact";
    for (int row = 0; row < 4; ++row) {  // P * eye is the program's clip position
      float c = 0;
      for (int k = 0; k < 4; ++k) c += cam.projection[k * 4 + row] * e[k];
      EXPECT_NEAR(c, clip[4 * i + row], 1e-4);
    }
  }
}

TEST(Camera, OrthographicProjectionsAndConstantW) {
  const Mat4 o = ortho(0, 640, 0, 480, -1, 1);
  const Points pts = box(o);
  EXPECT_EQ(ri::glsl::findCamera({o}, pts.clip.data(), 27, 4, 1.33f, 60).way, rs::EyeSpace::Uniform);
  // Not among the uniforms: w is 1 everywhere, clip space serves as eye space.
  const ri::glsl::Camera cam = ri::glsl::findCamera({}, pts.clip.data(), 27, 4, 1.33f, 60);
  EXPECT_EQ(cam.way, rs::EyeSpace::Fit);
  EXPECT_EQ(cam.projection, (Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
}

TEST(CapturedDraw, ElementsKeepTheConnectivityAndRestartSplitsStrips) {
  ri::fakeFrames().clear();
  ri::fakeConfig().max_frame_vertices = 1000;
  ri::g_fake_recording = true;
  ri::Context ctx(1, std::make_shared<ri::ShareGroup>(), ri::Context::Api::Glx);
  ctx.initDrawable(0, 0, 64, 48, false);
  ctx.vertexStage().program = 3;
  // Vertices 10..15 of the draw, a strip of 3 then (restart) a strip of 3.
  std::vector<float> eye;
  for (int i = 0; i < 6; ++i) eye.insert(eye.end(), {float(i), float(i % 2), -5, 1});
  const uint32_t elements[] = {10, 11, 12, UINT32_MAX, 13, 14, 15};
  const Mat4 p = perspective(60, 1, 1, 10);
  constexpr uint32_t kTriangleStrip = 5;
  ctx.drawCaptured(kTriangleStrip, elements, 7, 10, eye.data(), 6, 0, p, rs::EyeSpace::Uniform, true, UINT32_MAX);
  ctx.drawCaptured(kTriangleStrip, elements, 3, 11, eye.data(), 6, 0, p, rs::EyeSpace::Uniform, false, 0);  // 10 < 11
  ctx.endFrame(rs::FrameEnd::SwapBuffers, true);
  ASSERT_EQ(ri::fakeFrames().size(), 1u);
  const rs::Stream& s = ri::fakeFrames().back();
  EXPECT_EQ(rs::validate(s), "");
  ASSERT_EQ(s.batches.size(), 1u) << "the second draw's elements are out of its range: nothing recorded";
  const rs::Batch& b = s.batches[0];
  EXPECT_EQ(b.eye_space, rs::EyeSpace::Uniform);
  EXPECT_EQ(b.vertex_count, 6u);
  const std::vector<uint32_t> idx(s.batchIndices(b), s.batchIndices(b) + b.index_count);
  EXPECT_EQ(idx, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(s.transforms[b.transform].projection, p);
  EXPECT_EQ(s.not_captured.total(), 0u);
}

}  // namespace
