// The Vulkan renderer on lavapipe, validation layers on (zero messages
// allowed): golden images of every built-in style on captured scenes, the
// per-batch projection / viewport / depth range, MSAA, the GL/Vulkan flip,
// style errors that keep the last good style, and the ring's reuse.
//
// Golden images live in tests/golden/<scene>/<style>.png. On a mismatch the
// actual image and a diff are written to <build>/golden-out/. To approve new
// goldens run tests/golden/approve.sh (RESTYLE_GOLDEN_UPDATE=1).
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <unistd.h>

#include "image_compare.h"
#include "scene/rsf.h"
#include "tests/unit/frame_testing.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
using restyle::scene::Stream;
namespace rt = restyle::scene::testing;
using restyle::scene::testing::operator*;
namespace vk = restyle::vk;

namespace {

// The Vulkan loader unloads lavapipe when the instance goes, and what the
// driver keeps for the process's life then looks leaked to LeakSanitizer
// (from "<unknown module>"). Keeping the driver loaded keeps it reachable.
[[maybe_unused]] void* const kKeepDriver = ::dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);

// What a golden image may differ by: lavapipe is deterministic on one
// machine, but LLVM versions and CPU features may move a few edge pixels.
constexpr uint32_t kChannelThreshold = 40;
constexpr double kAllowedShare = 0.005;  // of the pixels

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    vk::RestylerOptions o;
    o.device.validate = true;
    o.spirv_cache = "";  // compile every shader here: the test exercises the compiler too
    auto r = vk::Restyler::create(o);
    ASSERT_TRUE(r) << r.error().str();
    restyler_ = r->release();
  }
  static void TearDownTestSuite() {
    delete restyler_;
    restyler_ = nullptr;
  }
  void TearDown() override {
    ASSERT_NE(restyler_, nullptr);
    EXPECT_EQ(restyler_->context().validationMessages(), 0u) << restyler_->context().lastValidationMessage();
  }

  static vk::Pixels draw(const Stream& s, const std::string& style, uint32_t w, uint32_t h, uint32_t msaa = 1) {
    std::string error;
    EXPECT_TRUE(restyler_->setStyle(style, error)) << error;
    vk::RenderSettings settings;
    settings.width = w;
    settings.height = h;
    settings.msaa = msaa;
    vk::Pixels p;
    auto st = restyler_->render(s, settings, p);
    EXPECT_TRUE(st) << st.error().str();
    return p;
  }

  static std::array<uint8_t, 4> at(const vk::Pixels& p, uint32_t x, uint32_t y_from_top) {
    const uint8_t* q = &p.rgba[(size_t(y_from_top) * p.width + x) * 4];
    return {q[0], q[1], q[2], q[3]};
  }

  static vk::Restyler* restyler_;
};
vk::Restyler* Render::restyler_ = nullptr;

Stream loadScene(const std::string& name) {
  std::vector<Stream> frames;
  std::string error;
  const std::string path = std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/" + name + ".rsf";
  EXPECT_TRUE(restyle::scene::loadCapture(path, frames, error)) << error;
  return frames.empty() ? Stream{} : frames.back();
}

struct GoldenCase {
  std::string scene;
  uint32_t width, height;
};

GoldenCase goldenCase(const std::string& scene) {
  return scene == "demo" ? GoldenCase{"demo", 256, 192} : GoldenCase{"gears", 160, 160};
}

fs::path goldenPath(const std::string& scene, const std::string& style) {
  return fs::path(RESTYLE_SOURCE_DIR) / "tests/golden" / scene / (style + ".png");
}

// A bound on the whole image, per scene and style, on top of the per-pixel
// rule above: the mean absolute error over RGB (0..255) and the share of
// pixels with some RGB channel off by more than 8/255. The per-pixel rule
// alone passes every lit surface darkened to 0.86x and toon's middle tone
// moved from 0.72 to 0.60 (each under 40/255 a channel); these bounds fail
// both (Golden.RejectsLitSurfacesDarkened, Render.GoldenRejectsToonMiddleTone
// Moved).
//
// Calibration (lavapipe, LLVM 15, December 2026): each bound is three times
// what today's render differs from its approved golden by, and at least 0.25
// mean and 0.5%. The demo's renders drift from their goldens by up to 0.53
// mean and 0.62% (approved on another lavapipe build), the gears' by at most
// 0.08 and 0.16%. The smallest of the two changes above is toon's middle
// tone: 1.34 mean and 5.97% on the demo, 0.16 and 1.68% on the gears, over
// three times the bound's share; surfaces darkened give at least 3.4 mean
// and 11% in every style. Approve goldens again before tightening these.
struct WholeImageBound {
  const char* scene;
  const char* style;
  double mean_abs, share_over_8;
};

constexpr WholeImageBound kWholeImageBounds[] = {
    {"demo", "blueprint", 0.25, 0.007},           {"demo", "colored-pencil", 0.40, 0.015},
    {"demo", "colored-pencil-2001", 0.50, 0.011}, {"demo", "depth-cued", 0.55, 0.012},
    {"demo", "hatching", 1.35, 0.016},            {"demo", "high-contrast", 1.60, 0.015},
    {"demo", "passthrough", 0.30, 0.005},         {"demo", "pencil", 0.35, 0.007},
    {"demo", "sketch", 0.40, 0.019},              {"demo", "toon", 1.45, 0.018},
    {"demo", "wireframe", 1.00, 0.013},           {"demo", "wireframe-features", 1.10, 0.014},
    {"gears", "blueprint", 0.25, 0.005},          {"gears", "colored-pencil", 0.25, 0.005},
    {"gears", "colored-pencil-2001", 0.25, 0.005}, {"gears", "depth-cued", 0.25, 0.005},
    {"gears", "hatching", 0.25, 0.005},           {"gears", "high-contrast", 0.25, 0.005},
    {"gears", "passthrough", 0.25, 0.005},        {"gears", "pencil", 0.25, 0.005},
    {"gears", "sketch", 0.25, 0.005},             {"gears", "toon", 0.25, 0.005},
    {"gears", "wireframe", 0.25, 0.005},          {"gears", "wireframe-features", 0.25, 0.005},
};

// The bound of (scene, style); a style without one fails its golden test
// until it is calibrated and listed above.
const WholeImageBound* wholeImageBound(const std::string& scene, const std::string& style) {
  for (const WholeImageBound& b : kWholeImageBounds)
    if (scene == b.scene && style == b.style) return &b;
  return nullptr;
}

// Why `actual` does not pass as the golden `expected` of (scene, style), or
// "" when it does. Both must be the same size.
std::string goldenMismatch(const vk::Pixels& actual, const vk::Pixels& expected, const std::string& scene,
                           const std::string& style) {
  const auto d = restyle::testing::compareImages(actual, expected, kChannelThreshold);
  if (!d.same_size) return "the images differ in size";
  std::ostringstream why;
  const uint64_t allowed = uint64_t(kAllowedShare * actual.width * actual.height);
  if (d.differing > allowed)
    why << d.differing << " pixels differ by more than " << kChannelThreshold << " (allowed " << allowed << "); ";
  const WholeImageBound* bound = wholeImageBound(scene, style);
  if (!bound) return "no whole-image bound for " + scene + "/" + style + " in kWholeImageBounds";
  if (d.mean_abs > bound->mean_abs) why << "mean error " << d.mean_abs << " over " << bound->mean_abs << "; ";
  if (d.share_over_8 > bound->share_over_8)
    why << 100 * d.share_over_8 << "% of the pixels off by more than 8 (allowed " << 100 * bound->share_over_8
        << "%); ";
  return why.str();
}

bool updatingGoldens() {
  const char* u = std::getenv("RESTYLE_GOLDEN_UPDATE");
  return u && std::string(u) == "1";
}

class Golden : public Render, public ::testing::WithParamInterface<std::tuple<std::string, std::string>> {};

TEST_P(Golden, MatchesTheApprovedImage) {
  const auto& [scene, style] = GetParam();
  const GoldenCase c = goldenCase(scene);
  const Stream s = loadScene(c.scene);
  const vk::Pixels actual = draw(s, style, c.width, c.height);
  ASSERT_EQ(actual.width, c.width);
  const fs::path golden = goldenPath(scene, style);
  std::string error;
  if (updatingGoldens()) {
    fs::create_directories(golden.parent_path());
    ASSERT_TRUE(vk::writePng(golden.string(), actual, error)) << error;
    GTEST_SKIP() << "approved " << golden;
  }
  vk::Pixels expected;
  ASSERT_TRUE(vk::readPng(golden.string(), expected, error))
      << error << " (no golden yet? run tests/golden/approve.sh and look at the images)";
  ASSERT_EQ(actual.width, expected.width);
  ASSERT_EQ(actual.height, expected.height);
  const std::string why = goldenMismatch(actual, expected, scene, style);
  if (!why.empty()) {
    const fs::path out = fs::path(RESTYLE_BINARY_DIR) / "golden-out" / scene;
    fs::create_directories(out);
    vk::writePng((out / (style + ".png")).string(), actual, error);
    vk::writePng((out / (style + "-diff.png")).string(), restyle::testing::diffImage(actual, expected, 8), error);
    FAIL() << why << "actual and diff (channels off by more than 8 in red) in " << out;
  }
}

// The pixels a style draws over its own background (those that differ from
// its image of the same frame with nothing drawn in it), times 0.86: what a
// lighting change that dims every lit surface looks like.
vk::Pixels darkenDrawn(const vk::Pixels& image, const vk::Pixels& background) {
  vk::Pixels out = image;
  for (size_t i = 0; i < size_t(image.width) * image.height; ++i) {
    bool drawn = false;
    for (int ch = 0; ch < 3; ++ch) drawn |= image.rgba[4 * i + ch] != background.rgba[4 * i + ch];
    if (!drawn) continue;
    for (int ch = 0; ch < 3; ++ch) out.rgba[4 * i + ch] = uint8_t(std::lround(0.86 * image.rgba[4 * i + ch]));
  }
  return out;
}

TEST_P(Golden, RejectsLitSurfacesDarkened) {
  if (updatingGoldens()) GTEST_SKIP() << "approving goldens";
  const auto& [scene, style] = GetParam();
  const GoldenCase c = goldenCase(scene);
  const Stream s = loadScene(c.scene);
  Stream nothing = s;
  nothing.batches.clear();
  const vk::Pixels actual = draw(s, style, c.width, c.height);
  const vk::Pixels background = draw(nothing, style, c.width, c.height);
  vk::Pixels expected;
  std::string error;
  ASSERT_TRUE(vk::readPng(goldenPath(scene, style).string(), expected, error)) << error;
  ASSERT_EQ(goldenMismatch(actual, expected, scene, style), "") << "the render itself passes";
  const vk::Pixels darker = darkenDrawn(actual, background);
  ASSERT_NE(darker.rgba, actual.rgba) << "the style draws something over its background";
  EXPECT_NE(goldenMismatch(darker, expected, scene, style), "") << "surfaces darkened to 0.86x pass as the golden";
}

// Toon's middle tone moved from 0.72 to 0.60 (a copy of toon.toml with that
// ramp colour changed) fails the toon goldens of both scenes.
TEST_F(Render, GoldenRejectsToonMiddleToneMoved) {
  if (updatingGoldens()) GTEST_SKIP() << "approving goldens";
  const fs::path dir = fs::temp_directory_path() / ("restyle-toon-tone-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(restyle::styles::resolveStylePath("toon"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string middle = "[0.72, 0.72, 0.75]";
  size_t replaced = 0;
  for (size_t at; (at = text.find(middle)) != std::string::npos; ++replaced) text.replace(at, middle.size(), "[0.60, 0.60, 0.63]");
  ASSERT_EQ(replaced, 2u) << "toon.toml's ramp changed: its middle tone is no longer " << middle;
  std::ofstream(dir / "toon.toml") << text;
  for (const char* scene : {"demo", "gears"}) {
    SCOPED_TRACE(scene);
    const GoldenCase c = goldenCase(scene);
    const Stream s = loadScene(c.scene);
    vk::Pixels expected;
    std::string error;
    ASSERT_TRUE(vk::readPng(goldenPath(scene, "toon").string(), expected, error)) << error;
    const vk::Pixels moved = draw(s, (dir / "toon.toml").string(), c.width, c.height);
    ASSERT_NE(moved.rgba, draw(s, "toon", c.width, c.height).rgba) << "the changed ramp is drawn";
    EXPECT_NE(goldenMismatch(moved, expected, scene, "toon"), "") << "toon with its middle tone at 0.60 passes";
  }
  fs::remove_all(dir);
}

std::vector<std::tuple<std::string, std::string>> goldenCases() {
  std::vector<std::tuple<std::string, std::string>> v;
  for (const char* scene : {"demo", "gears"})
    for (const auto& style : restyle::styles::builtinStyleNames()) v.emplace_back(scene, style);
  return v;
}

INSTANTIATE_TEST_SUITE_P(Styles, Golden, ::testing::ValuesIn(goldenCases()), [](const auto& info) {
  std::string n = std::get<0>(info.param) + "_" + std::get<1>(info.param);
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
});

// Passthrough follows the program's depth state, blending and depth clears
// (scene::ProgramRun): a near red square drawn first; a far green one
// drawn after a depth clear (Batch::layer 1) shows over it; a blue one at
// half alpha with GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA blends over both.
TEST_F(Render, PassthroughFollowsDepthClearsAndBlending) {
  rt::StreamBuilder b(rt::perspectiveView(1.0, 100.0, 60.0));
  b.view.viewport = {0, 0, 200, 100};
  restyle::scene::RenderState depth;
  depth.enables = restyle::scene::kEnableDepthTest;
  restyle::scene::RenderState blend = depth;
  blend.enables |= restyle::scene::kEnableBlend;
  blend.blend_src = 0x0302;  // GL_SRC_ALPHA
  blend.blend_dst = 0x0303;  // GL_ONE_MINUS_SRC_ALPHA
  const uint32_t opaque = b.state(depth), mixed = b.state(blend);
  rt::Mesh red = rt::quad(), green = rt::quad(), blue = rt::quad();
  red.colors.assign(red.positions.size(), {1, 0, 0, 1});
  green.colors.assign(green.positions.size(), {0, 1, 0, 1});
  blue.colors.assign(blue.positions.size(), {0, 0, 1, 0.5f});
  b.addTriangles(red, rt::translate(-0.5, 0, -2), {}, opaque);
  b.addTriangles(green, rt::translate(0, 0, -5) * rt::scale(2.5, 2.5, 1), {}, opaque);
  b.stream.batches.back().layer = 1;
  b.addTriangles(blue, rt::translate(0.5, 0, -3), {}, mixed);
  b.stream.batches.back().layer = 1;
  const vk::Pixels p = draw(b.stream, "passthrough", 200, 100);
  // Where red and green overlap (left of centre), green: the depth clear.
  EXPECT_EQ(at(p, 70, 50), (std::array<uint8_t, 4>{0, 255, 0, 255}));
  // Blue at half alpha over green.
  const auto mix = at(p, 135, 50);
  EXPECT_NEAR(mix[1], 128, 2);
  EXPECT_NEAR(mix[2], 128, 2);
  EXPECT_EQ(mix[0], 0);
  // Without the clear, the red square in front hides the green one.
  b.stream.batches[1].layer = 0;
  b.stream.batches[2].layer = 0;
  const vk::Pixels q = draw(b.stream, "passthrough", 200, 100);
  EXPECT_EQ(at(q, 70, 50), (std::array<uint8_t, 4>{255, 0, 0, 255}));
}

// A red square far away filling the left half of the window, and a "HUD": a
// green square with its own orthographic projection, its own viewport (the
// top-right quarter) and depth range [0, 0.1], drawn before the red one so
// only the depth range puts it in front.
TEST_F(Render, PerBatchProjectionViewportAndDepthRange) {
  rt::StreamBuilder b(rt::perspectiveView(1.0, 100.0, 60.0));
  b.view.viewport = {0, 0, 200, 100};
  restyle::scene::RenderState unlit;
  unlit.enables = restyle::scene::kEnableDepthTest;  // passthrough follows the program's depth test
  const uint32_t st = b.state(unlit);
  rt::Mesh hud = rt::quad();
  hud.colors.assign(hud.positions.size(), {0, 1, 0, 1});
  rt::View hud_view = rt::orthoView(1.0, -1.0, 1.0);
  hud_view.viewport = {100, 50, 100, 50};
  hud_view.depth_range = {0.0f, 0.1f};
  b.addBatch(restyle::scene::Primitive::Triangles, hud, hud.triangles, b.transform(rt::identity(), hud_view), {}, st);
  rt::Mesh wall = rt::quad();
  wall.colors.assign(wall.positions.size(), {1, 0, 0, 1});
  // Covers x in [-1, 1] of a 2-unit-wide... placed so it fills the whole window.
  b.addTriangles(wall, rt::translate(0, 0, -5) * rt::scale(20, 20, 1), {}, st);
  const vk::Pixels p = draw(b.stream, "passthrough", 200, 100);
  // Rows from the top: the HUD's viewport is the top-right quarter in GL's
  // y-up window coordinates.
  EXPECT_EQ(at(p, 150, 25), (std::array<uint8_t, 4>{0, 255, 0, 255}));
  EXPECT_EQ(at(p, 50, 25), (std::array<uint8_t, 4>{255, 0, 0, 255}));
  EXPECT_EQ(at(p, 150, 75), (std::array<uint8_t, 4>{255, 0, 0, 255}));
  EXPECT_EQ(at(p, 50, 75), (std::array<uint8_t, 4>{255, 0, 0, 255}));
}

// A triangle in the lower-left corner in GL window coordinates lands in the
// lower-left of the image (rows run top to bottom in PNGs), and a CCW
// triangle counts as front-facing: with GL_CULL_FACE / GL_BACK it stays.
rt::View squareOrtho(int size) {
  rt::View v;
  v.projection = rt::ortho(-1, 1, -1, 1, -1, 1);
  v.viewport = {0, 0, size, size};
  return v;
}

TEST_F(Render, VerticalFlipAndWindingMatchGl) {
  rt::StreamBuilder b(squareOrtho(100));
  restyle::scene::RenderState cull;
  cull.enables = restyle::scene::kEnableCullFace;
  rt::Mesh tri;
  tri.addPosition(-1, -1, 0);
  tri.addPosition(0, -1, 0);
  tri.addPosition(-1, 0, 0);
  tri.triangles = {0, 1, 2};  // counter-clockwise seen from +z
  tri.colors.assign(3, {1, 1, 1, 1});
  b.addTriangles(tri, rt::identity(), {}, b.state(cull));
  const vk::Pixels p = draw(b.stream, "passthrough", 100, 100);
  EXPECT_EQ(at(p, 10, 90)[0], 255) << "lower left is drawn";
  EXPECT_EQ(at(p, 10, 10)[0], 0) << "upper left is not";
  // The same triangle wound clockwise is culled.
  b.stream.indices = {0, 2, 1};
  const vk::Pixels q = draw(b.stream, "passthrough", 100, 100);
  EXPECT_EQ(at(q, 10, 90)[0], 0);
}

// Four samples per pixel give intermediate values along a slanted edge;
// one sample gives only the two colours.
TEST_F(Render, MultisamplingSmoothsEdges) {
  rt::StreamBuilder b(squareOrtho(64));
  rt::Mesh tri;
  tri.addPosition(-1, -1, 0);
  tri.addPosition(1, -0.7, 0);
  tri.addPosition(-1, 1, 0);
  tri.triangles = {0, 1, 2};
  tri.colors.assign(3, {1, 1, 1, 1});
  b.addTriangles(tri, rt::identity());
  auto levels = [](const vk::Pixels& p) {
    std::set<uint8_t> s;
    for (size_t i = 0; i < p.rgba.size(); i += 4) s.insert(p.rgba[i]);
    return s.size();
  };
  EXPECT_EQ(levels(draw(b.stream, "passthrough", 64, 64, 1)), 2u);
  EXPECT_GE(levels(draw(b.stream, "passthrough", 64, 64, 4)), 4u);
}

// Lines crossing the near plane are clipped before the divide: a segment from
// behind the eye to the far side of the view draws only its visible part.
TEST_F(Render, LinesCrossingTheNearPlaneAreClipped) {
  rt::StreamBuilder b(rt::perspectiveView(0.5, 50.0, 90.0));
  b.view.viewport = {0, 0, 100, 100};
  rt::Mesh line;
  line.addPosition(0.5, 0, 5);    // behind the eye
  line.addPosition(0.5, 0, -10);  // in front, right of centre
  line.lines = {0, 1};
  line.colors.assign(2, {1, 1, 1, 1});
  b.add(line, rt::identity());
  const vk::Pixels p = draw(b.stream, "passthrough", 100, 100);
  uint64_t lit_left = 0, lit_right = 0;
  for (uint32_t y = 0; y < 100; ++y)
    for (uint32_t x = 0; x < 100; ++x)
      if (at(p, x, y)[0] > 100) (x < 50 ? lit_left : lit_right)++;
  EXPECT_GT(lit_right, 10u) << "the visible part is drawn";
  EXPECT_EQ(lit_left, 0u) << "nothing from behind the eye wraps around";
}

// A style whose shader does not compile reports file:line and leaves the last
// good style drawing.
TEST_F(Render, BrokenShaderKeepsTheLastGoodStyle) {
  const fs::path dir = fs::temp_directory_path() / ("restyle-render-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "bad.toml") << "name = \"bad\"\ndescription = \"broken\"\n[[pass]]\nname = \"fill\"\n"
                                     "source = \"triangles\"\nvertex = \"mesh.vert\"\nfragment = \"bad.frag\"\n";
  std::ofstream(dir / "bad.frag") << "#version 450\n#extension GL_GOOGLE_include_directive : require\n"
                                     "#include \"restyle.glsl\"\n#include \"mesh.glsl\"\n"
                                     "layout(location = 0) out vec4 out_color;\n"
                                     "void main() {\n  out_color = vec4(undeclared_thing);\n}\n";
  rt::StreamBuilder b;
  b.add(rt::cube(), rt::genericView());
  const vk::Pixels before = draw(b.stream, "wireframe", 64, 48);
  std::string error;
  EXPECT_FALSE(restyler_->setStyle((dir / "bad.toml").string(), error));
  EXPECT_EQ(error.rfind((fs::canonical(dir) / "bad.frag").string() + ":7:", 0), 0u) << error;
  EXPECT_EQ(restyler_->style()->name, "wireframe");
  vk::Pixels after;
  vk::RenderSettings settings;
  settings.width = 64;
  settings.height = 48;
  ASSERT_TRUE(restyler_->render(b.stream, settings, after));
  EXPECT_EQ(after.rgba, before.rgba);
  fs::remove_all(dir);
}

// Frame data goes through a ring of buffers that only grows: once each slot
// has seen the frame, drawing it again allocates nothing.
TEST_F(Render, TheRingDoesNotGrowInTheSteadyState) {
  const Stream s = loadScene("gears");
  std::string error;
  ASSERT_TRUE(restyler_->setStyle("toon", error)) << error;
  vk::RenderSettings settings;
  settings.width = 64;
  settings.height = 64;
  vk::Pixels p;
  for (int i = 0; i < 6; ++i) {
    vk::FrameTimes t;
    ASSERT_TRUE(restyler_->render(s, settings, p, &t));
    if (i >= 2) {
      EXPECT_FALSE(t.render.ring_grew) << "frame " << i;
    }
  }
}

// The geometry shader's own silhouette test (classify = "gpu": every edge
// with two faces is sent, the shader keeps those whose face normals face
// opposite ways in this view) draws what the CPU's flags draw.
TEST_F(Render, GpuSilhouettesMatchTheCpuClassification) {
  const fs::path dir = fs::temp_directory_path() / ("restyle-gpu-silhouettes-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(restyle::styles::resolveStylePath("wireframe-features"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string key = "source = \"edges\"\n";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), key + "classify = \"gpu\"\n");
  std::ofstream(dir / "wireframe-features.toml") << text;
  for (const char* scene : {"demo", "gears"}) {
    const Stream s = loadScene(scene);
    const vk::Pixels cpu = draw(s, "wireframe-features", 256, 192);
    const vk::Pixels gpu = draw(s, (dir / "wireframe-features.toml").string(), 256, 192);
    const auto d = restyle::testing::compareImages(cpu, gpu, kChannelThreshold);
    EXPECT_LT(double(d.differing), 0.003 * 256 * 192) << scene << ": " << d.differing << " pixels differ";
  }
  fs::remove_all(dir);
}

// Geometry that did not change stays resident: drawing the same frame
// again, or the frame with only its modelviews changed (the camera turned),
// uploads only the per-frame view (matrices, states, edge flags), and the
// image is the one a from-scratch build and upload of that frame draws.
TEST_F(Render, UnchangedGeometryIsNotUploadedAgain) {
  const Stream s = loadScene("demo");
  // The camera turned by 20 degrees about y and moved: R * modelview.
  Stream turned = s;
  const float c = std::cos(0.35f), sn = std::sin(0.35f);
  const std::array<float, 16> r = {c, 0, -sn, 0, 0, 1, 0, 0, sn, 0, c, 0, 0.3f, 0, -0.5f, 1};
  for (auto& t : turned.transforms) {
    std::array<float, 16> m{};
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row)
        for (int k = 0; k < 4; ++k) m[4 * col + row] += r[4 * k + row] * t.modelview[4 * col + k];
    t.modelview = m;
  }
  vk::RenderSettings settings;
  settings.width = 160;
  settings.height = 120;
  for (const char* style : {"toon", "colored-pencil", "blueprint", "hatching", "passthrough"}) {
    SCOPED_TRACE(style);
    std::string error;
    ASSERT_TRUE(restyler_->setStyle(style, error)) << error;
    restyler_->resetCache();
    vk::Pixels first, again, moved, fresh;
    vk::FrameTimes t0, t1, t2, t3;
    ASSERT_TRUE(restyler_->render(s, settings, first, &t0));
    ASSERT_TRUE(restyler_->render(s, settings, again, &t1));
    ASSERT_TRUE(restyler_->render(turned, settings, moved, &t2));
    EXPECT_GT(t0.render.bytes_uploaded, 100000u) << "the gears' geometry goes up once";
    EXPECT_LT(double(t1.render.bytes_uploaded), 0.05 * double(t0.render.bytes_uploaded));
    EXPECT_LT(double(t2.render.bytes_uploaded), 0.05 * double(t0.render.bytes_uploaded));
    EXPECT_GE(t1.render.buffers_reused, 5u);
    EXPECT_GE(t2.render.buffers_reused, 5u) << "only the modelviews changed: the geometry stays";
    EXPECT_FALSE(restyler_->buffers().geometry_rebuilt);
    EXPECT_EQ(first.rgba, again.rgba);
    restyler_->resetCache();
    ASSERT_TRUE(restyler_->render(turned, settings, fresh, &t3));
    EXPECT_TRUE(restyler_->buffers().geometry_rebuilt);
    EXPECT_GE(double(t3.render.bytes_uploaded), 0.9 * double(t0.render.bytes_uploaded));
    // The same up to float rounding (object space is reached from each
    // frame's eye space, and hatching or pencil grain thresholds may flip
    // a pixel on it): far within the goldens' tolerance.
    const auto d = restyle::testing::compareImages(moved, fresh, kChannelThreshold);
    EXPECT_LE(double(d.differing), 0.001 * 160 * 120) << d.differing << " pixels differ from a fresh build";
    // And the camera did turn (the comparison above could not pass with the
    // old matrices).
    const auto turned_away = restyle::testing::compareImages(first, moved, 8);
    EXPECT_GT(double(turned_away.differing), 0.02 * 160 * 120);
  }
}
}  // namespace
