// End-to-end tests of GLSL programs under the layer, with app_glsl under a
// private Xvfb (the overlay's cases are in overlay_e2e_test.cpp):
//   - a draw through a GLSL program is captured after its vertex stage
//     (intercept/glsl/capture.h): the captured positions, through the
//     projection restyle found, are the program's clip positions as a CPU
//     reference computes them, with the colour output of the vertex shader
//     (through a geometry shader, and loaded again from its binary too);
//     one scene drawn both ways is the same scene; a GLSL and a
//     fixed-function draw in one frame are both styled;
//   - never blank (intercept/empty.h), with draws restyle does not
//     capture (a program pipeline): headless still writes every image, and
//     each stats line says "empty": true with the reason and counts the
//     draws not captured; inplace leaves the program's image as it drew it: the pixels it reads
//     from its front buffer after the swap and its glGetError are the same
//     as without the layer, where a
//     fixed-function frame's pixels are the style's;
//   - `restyle capture` keeps the counts in the .rsf (version 3), and
//     `restyle info` reports them.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "scene/rsf.h"
#include "tests/e2e/process.h"

namespace restyle::e2e {
namespace {

constexpr double kTimeout = 60.0;

std::vector<nlohmann::json> statsLines(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::string text;
  if (!readFile(path, text)) return lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line, nullptr, false));
  return lines;
}

size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// "frame K hash H" of app_glsl.
std::string hashLine(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("frame ", 0) == 0) return line;
  return "";
}

class GlslE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { x_.start(); }
  static void TearDownTestSuite() { x_.stop(); }
  void SetUp() override {
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
    ASSERT_FALSE(tmp_.path().empty());
  }
  void TearDown() override {
    if (HasFailure()) tmp_.keep();
  }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    return e;
  }
  std::vector<std::string> app(const std::string& mode, int frames, int read = -1) const {
    std::vector<std::string> a = {binPath("app_glsl"), tmp_.path(), mode, std::to_string(frames)};
    if (read >= 0) a.push_back(std::to_string(read));
    return a;
  }
  // `restyle capture -o RSF [--frames N] -- argv` (N 0: until it exits), its
  // frames loaded into frames (a load error is added to the result's err).
  ProcResult capture(const std::string& rsf, int n, const std::vector<std::string>& argv,
                     std::vector<scene::Stream>& frames) const {
    std::vector<std::string> a = {cliPath(), "capture", "-o", rsf};
    if (n) a.insert(a.end(), {"--frames", std::to_string(n)});
    a.push_back("--");
    a.insert(a.end(), argv.begin(), argv.end());
    ProcResult r = run(a, env(), kTimeout);
    std::string error;
    frames.clear();
    if (r.ok() && !scene::loadCapture(rsf, frames, error)) r.err += "\nloading " + rsf + ": " + error;
    return r;
  }
  ProcResult restyled(const std::vector<std::string>& options, const std::vector<std::string>& argv) const {
    std::vector<std::string> a = {cliPath(), "run"};
    a.insert(a.end(), options.begin(), options.end());
    a.push_back("--");
    a.insert(a.end(), argv.begin(), argv.end());
    return run(a, env(), kTimeout);
  }

  static SuiteXvfb x_;
  TempDir tmp_;
};
SuiteXvfb GlslE2E::x_;

TEST_F(GlslE2E, HeadlessWritesEveryImageAndMarksTheEmptyFrames) {
  const std::string out = tmp_.file("out"), stats = tmp_.file("s.jsonl");
  const ProcResult r = restyled({"--present", "headless", "--style", "toon", "--frames", "5", "--out", out, "--stats",
                                 stats, "--validate"},
                                app("pipeline", 40));
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const auto lines = statsLines(stats);
  ASSERT_EQ(lines.size(), 5u) << r.err;
  for (const auto& j : lines) {
    SCOPED_TRACE(j.dump());
    EXPECT_EQ(j.value("empty", false), true);
    EXPECT_EQ(j.value("empty_reason", ""), "1 draws with program pipelines were not captured");
    EXPECT_EQ(j.value("draws_not_captured", 0), 1);
    EXPECT_EQ(j.value("vertices_not_captured", 0), 36);
    EXPECT_EQ(j["not_captured"].value("program_pipeline", 0), 1);
    EXPECT_EQ(j.value("batches", -1), 0);
    EXPECT_TRUE(fileExists(out + "/" + j.value("image", std::string("?"))));
  }
  EXPECT_EQ(occurrences(r.err, "restyle: frame "), 1u) << r.err;
  EXPECT_NE(r.err.find("restyle: frame 0: 1 draws with program pipelines were not captured; nothing of the frame is "
                       "drawn"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

TEST_F(GlslE2E, GlslAndFixedFunctionDrawsOfOneFrameAreBothStyled) {
  const std::string stats = tmp_.file("s.jsonl");
  const ProcResult r = restyled({"--present", "headless", "--style", "toon", "--frames", "3", "--out", tmp_.file("o"),
                                 "--stats", stats, "--validate"},
                                app("mixed", 40));
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const auto lines = statsLines(stats);
  ASSERT_EQ(lines.size(), 3u) << r.err;
  for (const auto& j : lines) {
    SCOPED_TRACE(j.dump());
    EXPECT_FALSE(j.contains("empty"));
    EXPECT_EQ(j.value("draws_not_captured", -1), 0);
    EXPECT_EQ(j.value("triangles", 0), 12 + 2);  // the fixed-function cube, the GLSL quad
    EXPECT_GT(j.value("silhouettes", 0), 0);
  }
  EXPECT_EQ(r.err.find("restyle: frame "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

TEST_F(GlslE2E, InplaceLeavesTheProgramsImageAsItDrewIt) {
  // Frame 40 is read back: past --skip-app-draws' warm-up, which never
  // engages while restyle's image is not the one seen.
  const ProcResult native = run(app("pipeline", 42, 40), env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  ASSERT_NE(hashLine(native.out), "") << native.out;
  for (const bool skip : {false, true}) {
    std::vector<std::string> options = {"--present", "inplace", "--style", "toon"};
    if (skip) options.push_back("--skip-app-draws");
    const ProcResult r = restyled(options, app("pipeline", 42, 40));
    ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    EXPECT_EQ(r.out, native.out) << "the pixels read back and glGetError" << (skip ? " with --skip-app-draws" : "");
    EXPECT_EQ(occurrences(r.err, "restyle: frame "), 1u) << r.err;
  }
  // The same cube through a GLSL program restyle captures, or drawn the
  // fixed-function way, is styled in place; the program's errors stay its own.
  for (const char* mode : {"glsl", "ff"}) {
    const ProcResult own = run(app(mode, 12, 10), env(), kTimeout);
    const ProcResult styled = restyled({"--present", "inplace", "--style", "toon"}, app(mode, 12, 10));
    ASSERT_TRUE(own.ok() && styled.ok()) << mode << ": " << styled.describe() << "\n" << styled.err;
    EXPECT_NE(hashLine(styled.out), hashLine(own.out)) << mode << ": inplace did not draw the styled frame";
    EXPECT_NE(styled.out.find("glGetError: 0x0000"), std::string::npos) << styled.out;
  }
}

// app_glsl's projection (p) and model-view (mv) of a frame (its cubeMatrices), column-major.
struct Matrices {
  std::array<double, 16> p, mv;
};
Matrices matricesOf(int frame) {
  auto mul = [](const std::array<double, 16>& a, const std::array<double, 16>& b) {
    std::array<double, 16> r{};
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row)
        for (int k = 0; k < 4; ++k) r[c * 4 + row] += a[k * 4 + row] * b[c * 4 + k];
    return r;
  };
  auto rotation = [](double degrees, double x, double y, double z) {
    const double a = degrees * 3.14159265 / 180.0, c = std::cos(a), s = std::sin(a);
    return std::array<double, 16>{x * x * (1 - c) + c, y * x * (1 - c) + z * s, x * z * (1 - c) - y * s, 0,
                                  x * y * (1 - c) - z * s, y * y * (1 - c) + c, y * z * (1 - c) + x * s, 0,
                                  x * z * (1 - c) + y * s, y * z * (1 - c) - x * s, z * z * (1 - c) + c, 0,
                                  0, 0, 0, 1};
  };
  const double aspect = 300.0 / 200.0, n = 2, f = 20;
  Matrices m;
  m.p = {};
  m.p[0] = 2 * n / (2 * aspect);
  m.p[5] = 2 * n / 2;
  m.p[10] = -(f + n) / (f - n);
  m.p[11] = -1;
  m.p[14] = -2 * f * n / (f - n);
  const std::array<double, 16> t{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -5.5, 1};
  m.mv = mul(mul(t, rotation(25, 1, 0, 0)), rotation(2.0 * frame, 0, 1, 0));
  return m;
}

std::array<double, 4> transformed(const std::array<double, 16>& m, const std::array<double, 4>& v) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row)
    for (int k = 0; k < 4; ++k) r[row] += m[k * 4 + row] * v[k];
  return r;
}

// The mvp, split and three modes (one MVP uniform; a projection and a
// model-view; a projection, a view and a model), and the mvp program
// through a geometry shader (its output primitives captured) and loaded
// again from its binary: the captured positions through the projection
// restyle found are the clip positions the CPU computes; where the
// projection is a uniform (split, three), they are the eye positions too.
TEST_F(GlslE2E, CapturedPositionsAreTheProgramsClipPositions) {
  static const float kCorners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                       {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  static const int kFaces[6][4] = {{4, 5, 6, 7}, {1, 0, 3, 2}, {5, 1, 2, 6}, {0, 4, 7, 3}, {7, 6, 2, 3}, {0, 1, 5, 4}};
  static const int kTri[6] = {0, 1, 2, 0, 2, 3};
  for (const char* mode : {"glsl", "split", "three", "gs", "binary"}) {
    SCOPED_TRACE(mode);
    const bool split = std::string(mode) == "split" || std::string(mode) == "three";
    std::vector<scene::Stream> frames;
    const ProcResult r = capture(tmp_.file(std::string(mode) + ".rsf"), 2, app(mode, 40), frames);
    if (r.exit_code == 3) GTEST_SKIP() << "no program binary format: " << r.err;
    ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    ASSERT_EQ(frames.size(), 2u) << r.err;
    for (const scene::Stream& s : frames) {
      SCOPED_TRACE("frame " + std::to_string(s.frame));
      EXPECT_EQ(s.not_captured.total(), 0u);
      ASSERT_EQ(s.batches.size(), 1u);
      const scene::Batch& b = s.batches[0];
      EXPECT_EQ(b.eye_space, split ? scene::EyeSpace::Uniform : scene::EyeSpace::Fit);
      ASSERT_EQ(b.vertex_count, 36u);
      ASSERT_EQ(b.index_count, 36u);
      const scene::Transform& t = s.transforms[b.transform];
      EXPECT_EQ(t.modelview, (std::array<float, 16>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
      const Matrices m = matricesOf(int(s.frame));
      std::array<double, 16> projection;
      for (int i = 0; i < 16; ++i) projection[size_t(i)] = t.projection[size_t(i)];
      double worst_clip = 0, worst_eye = 0;
      for (uint32_t v = 0; v < 36; ++v) {
        const float* c = kCorners[kFaces[v / 6][kTri[v % 6]]];
        const std::array<double, 4> eye_want = transformed(m.mv, {c[0], c[1], c[2], 1});
        const std::array<double, 4> clip_want = transformed(m.p, eye_want);
        const float* e = s.vertices(b) + size_t(scene::layoutOf(b.attribs).stride) * v;
        const std::array<double, 4> eye{e[0], e[1], e[2], e[3]};
        const std::array<double, 4> clip = transformed(projection, eye);
        for (int k = 0; k < 4; ++k) {
          worst_clip = std::max(worst_clip, std::fabs(clip[k] - clip_want[k]) / std::max(1.0, std::fabs(clip_want[k])));
          worst_eye = std::max(worst_eye, std::fabs(eye[k] - eye_want[k]) / std::max(1.0, std::fabs(eye_want[k])));
        }
      }
      EXPECT_LT(worst_clip, 1e-5) << "the captured positions through the found projection against the CPU's";
      // The colour output (v_colour) came along: each face's colour.
      ASSERT_EQ(b.attribs, scene::kAttribColor);
      static const float kColours[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
      for (uint32_t v = 0; v < 36; ++v) {
        const float* col = s.vertices(b) + size_t(scene::layoutOf(b.attribs).stride) * v + 4;
        EXPECT_EQ((std::array<float, 4>{col[0], col[1], col[2], col[3]}),
                  (std::array<float, 4>{kColours[v / 6][0], kColours[v / 6][1], kColours[v / 6][2], 1}))
            << "vertex " << v;
      }
      if (split) {
        EXPECT_LT(worst_eye, 1e-5) << "the eye positions against the CPU's";
      }
      // The draw's own connectivity: each triangle's vertices in the program's order.
      for (uint32_t i = 0; i < 36; ++i) EXPECT_EQ(s.batchIndices(b)[i], i);
    }
  }
}

// One scene drawn both ways: the same locations, edges, silhouettes and
// creases (the eye space of the mvp mode is fitted with an assumed field of
// view: its creases are still the cube's twelve).
TEST_F(GlslE2E, OneSceneDrawnBothWaysGivesTheSameScene) {
  std::vector<nlohmann::json> got;
  for (const char* mode : {"ff", "split", "glsl"}) {
    const std::string rsf = tmp_.file(std::string(mode) + ".rsf");
    std::vector<scene::Stream> frames;
    const ProcResult r = capture(rsf, 1, app(mode, 40), frames);
    ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    const ProcResult info = run({cliPath(), "info", "--json", rsf}, testEnvironment(), kTimeout);
    ASSERT_TRUE(info.ok()) << info.err;
    const auto j = nlohmann::json::parse(info.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << info.out;
    got.push_back(j["frames"][0]);
  }
  for (const char* key : {"locations", "triangles", "edges", "boundary", "silhouettes", "creases"})
    for (size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i][key], got[0][key]) << key << " of mode " << i;
  EXPECT_EQ(got[0]["locations"], 8);
  EXPECT_EQ(got[0]["creases"], 12);
  EXPECT_EQ(got[1]["eye_space"], (nlohmann::json{{"uniform", 1}}));
  EXPECT_EQ(got[2]["eye_space"], (nlohmann::json{{"fit", 1}}));
}

// app_glsl_core's camera of frame f (its camera()): projection, model-view.
Matrices coreMatricesOf(int f) {
  Matrices m;
  const double n = 1, far = 50, aspect = 200.0 / 150.0, t = 1.0 / std::tan(0.5 * 50.0 * 3.14159265 / 180.0);
  m.p = {};
  m.p[0] = t / aspect;
  m.p[5] = t;
  m.p[10] = -(far + n) / (far - n);
  m.p[11] = -1;
  m.p[14] = -2 * far * n / (far - n);
  const double a = 3.0 * f * 3.14159265 / 180.0, c = std::cos(a), s = std::sin(a);
  m.mv = {c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, -1.5, -0.5, -14, 1};
  return m;
}

// A core-profile program: matrices in a uniform block, an element buffer,
// an instanced base-vertex draw, primitive restart, an indirect draw with a
// base instance; its own transform feedback and its primitives query see
// what they see without the layer.
TEST_F(GlslE2E, CoreProfileDrawsAreCapturedExactlyAndTheProgramsResultsAreItsOwn) {
  const ProcResult native = run({binPath("app_glsl_core"), "6"}, env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  ASSERT_NE(native.out.find("primitives 1\n"), std::string::npos) << native.out;
  ASSERT_NE(native.out.find("indirect: yes\n"), std::string::npos) << "Mesa gives OpenGL 4.2 or later\n" << native.out;
  const ProcResult styled = restyled({"--present", "headless", "--style", "toon", "--out", tmp_.file("o"), "--validate"},
                                     {binPath("app_glsl_core"), "6"});
  ASSERT_TRUE(styled.ok()) << styled.describe() << "\n" << styled.err;
  EXPECT_EQ(styled.out, native.out) << "the program's transform feedback, query result and glGetError";
  EXPECT_EQ(styled.err.find("validation"), std::string::npos) << styled.err;

  std::vector<scene::Stream> frames;
  const ProcResult r = capture(tmp_.file("core.rsf"), 2, {binPath("app_glsl_core"), "6"}, frames);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  ASSERT_EQ(frames.size(), 2u) << r.err;
  // The program's vertices (app_glsl_core's v) and the x offset its shader adds.
  auto corner = [](uint32_t i) {
    std::array<double, 4> p{};
    if (i < 16) {
      const uint32_t k = i % 8;
      p = {(k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0, 1};
    } else {
      const uint32_t q = (i - 16) / 4, k = (i - 16) % 4;
      p = {-4.0 + (k & 1), double(k >> 1) + 1.5 * q, 0, 1};
    }
    return p;
  };
  // The captured vertices in order: draw 1 (0..7), draw 2's instances 0 and
  // 1 (8..15 twice), draw 3 (16..23), the indirect draw 5 (8..15 as
  // instance 0).
  std::vector<std::array<double, 4>> want_object;
  for (uint32_t i = 0; i < 8; ++i) want_object.push_back(corner(i));
  for (int inst = 0; inst < 2; ++inst)
    for (uint32_t i = 8; i < 16; ++i) {
      auto p = corner(i);
      p[0] += 3.0 * (inst + 1);
      want_object.push_back(p);
    }
  for (uint32_t i = 16; i < 24; ++i) {
    auto p = corner(i);
    p[0] += 3.0;
    want_object.push_back(p);
  }
  for (uint32_t i = 8; i < 16; ++i) {
    auto p = corner(i);
    p[0] += 3.0;
    want_object.push_back(p);
  }
  for (const scene::Stream& s : frames) {
    SCOPED_TRACE("frame " + std::to_string(s.frame));
    EXPECT_EQ(s.not_captured.draws[uint32_t(scene::NotCaptured::ShaderProgram)], 1u) << "the draw under the query";
    EXPECT_EQ(s.not_captured.vertices, 3u);
    const Matrices m = coreMatricesOf(int(s.frame));
    uint64_t triangles = 0, vertices = 0;
    double worst = 0;
    for (const scene::Batch& b : s.batches) {
      EXPECT_EQ(b.eye_space, scene::EyeSpace::Uniform) << "the projection found in the uniform block";
      triangles += b.index_count / 3;
      const uint32_t stride = scene::layoutOf(b.attribs).stride;
      for (uint32_t v = 0; v < b.vertex_count && vertices + v < want_object.size(); ++v) {
        const float* e = s.vertices(b) + size_t(stride) * v;
        const auto want = transformed(m.mv, want_object[vertices + v]);
        for (int k = 0; k < 4; ++k) worst = std::max(worst, std::fabs(e[k] - want[k]) / std::max(1.0, std::fabs(want[k])));
      }
      vertices += b.vertex_count;
    }
    EXPECT_EQ(vertices, want_object.size());
    EXPECT_EQ(triangles, 12u + 24u + 4u + 12u);
    EXPECT_EQ(s.batches.size(), 4u) << "a batch per captured draw";
    EXPECT_LT(worst, 1e-5) << "eye positions against the CPU's";
  }
}

// OpenGL ES 2 through EGL: the indices in client memory, the matrices as two
// uniforms; the eye positions are exact and the program's errors its own.
TEST_F(GlslE2E, GlesThroughEglIsCapturedExactly) {
  const ProcResult native = run({binPath("app_gles"), "4"}, env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  std::vector<scene::Stream> frames;
  const ProcResult r = capture(tmp_.file("gles.rsf"), 0, {binPath("app_gles"), "4"}, frames);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  EXPECT_EQ(r.out, native.out) << "glGetError";
  ASSERT_EQ(frames.size(), 4u) << r.err;
  for (const scene::Stream& s : frames) {
    SCOPED_TRACE("frame " + std::to_string(s.frame));
    ASSERT_EQ(s.batches.size(), 1u);
    const scene::Batch& b = s.batches[0];
    EXPECT_EQ(b.eye_space, scene::EyeSpace::Uniform);
    EXPECT_EQ(b.attribs, scene::kAttribColor) << "the color output";
    ASSERT_EQ(b.vertex_count, 8u);
    EXPECT_EQ(b.index_count, 36u);
    const double a = 4.0 * double(s.frame) * 3.14159265 / 180.0, c = std::cos(a), sn = std::sin(a);
    const std::array<double, 16> mv{c, 0, -sn, 0, 0, 1, 0, 0, sn, 0, c, 0, 0, 0, -6, 1};
    double worst = 0;
    for (uint32_t v = 0; v < 8; ++v) {
      const std::array<double, 4> corner{(v & 1) ? 1.0 : -1.0, (v & 2) ? 1.0 : -1.0, (v & 4) ? 1.0 : -1.0, 1};
      const auto want = transformed(mv, corner);
      const float* e = s.vertices(b) + size_t(scene::layoutOf(b.attribs).stride) * v;
      for (int k = 0; k < 4; ++k) worst = std::max(worst, std::fabs(e[k] - want[k]));
    }
    EXPECT_LT(worst, 1e-5) << "eye positions against the CPU's";
  }
}

// --skip-app-draws skips a GLSL draw restyle captures (its pixels are
// replaced), never one it does not capture.
TEST_F(GlslE2E, SkipAppDrawsSkipsCapturedGlslDrawsOnly) {
  auto statsOf = [&](const std::string& mode, bool skip) {
    const std::string stats = tmp_.file(mode + (skip ? "-skip" : "") + ".jsonl");
    std::vector<std::string> options = {"--present", "inplace", "--style", "toon", "--stats", stats};
    if (skip) options.push_back("--skip-app-draws");
    const ProcResult r = restyled(options, app(mode, 60, 50));
    EXPECT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    const auto lines = statsLines(stats);
    return std::make_pair(r, lines.empty() ? nlohmann::json() : lines.back());
  };
  const auto [skipped_run, skipped] = statsOf("glsl", true);
  ASSERT_TRUE(skipped.is_object());
  EXPECT_EQ(skipped.value("skip_app_draws", ""), "skipping");
  EXPECT_EQ(skipped.value("app_draws_skipped", 0), 60 - 30);  // one draw a frame past the warm-up
  // The styled image is the same whether the program's draw was rasterized or not.
  const auto [plain_run, plain] = statsOf("glsl", false);
  EXPECT_EQ(hashLine(skipped_run.out), hashLine(plain_run.out));
  EXPECT_NE(hashLine(skipped_run.out), "");
  // A program restyle does not capture keeps every draw.
  const auto [piped_run, piped] = statsOf("pipeline", true);
  EXPECT_EQ(piped_run.out, run(app("pipeline", 60, 50), env(), kTimeout).out) << "the program's own pixels";
}

TEST_F(GlslE2E, CapturesKeepTheCountsAndInfoReportsThem) {
  const std::string rsf = tmp_.file("c.rsf");
  std::vector<scene::Stream> frames;
  const ProcResult r = capture(rsf, 2, app("pipeline", 40), frames);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  ASSERT_EQ(frames.size(), 2u) << r.err;
  for (const auto& f : frames) {
    EXPECT_EQ(f.not_captured.draws[uint32_t(scene::NotCaptured::ProgramPipeline)], 1u);
    EXPECT_EQ(f.not_captured.vertices, 36u);
    EXPECT_EQ(scene::emptyReason(f), "1 draws with program pipelines were not captured");
  }
  const ProcResult info = run({cliPath(), "info", rsf}, testEnvironment(), kTimeout);
  ASSERT_TRUE(info.ok()) << info.err;
  EXPECT_NE(info.out.find("not captured 1 draws with program pipelines (36 vertices)"), std::string::npos) << info.out;
  const ProcResult json = run({cliPath(), "info", "--json", rsf}, testEnvironment(), kTimeout);
  ASSERT_TRUE(json.ok()) << json.err;
  const auto j = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << json.out;
  EXPECT_EQ(j["version"], scene::kRsfVersion);
  EXPECT_EQ(j["frames"][0]["draws_not_captured"], 1);
  EXPECT_EQ(j["frames"][0]["empty"], true);
}

}  // namespace
}  // namespace restyle::e2e
