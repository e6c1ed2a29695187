// End-to-end tests of `restyle run --present inplace`: the styled image is
// written into the program's own framebuffer before its frame ends.
//   - OSMesa: restyle-demo's own PNG of its last frame (it writes its OSMesa
//     buffer) shows the wireframe look under inplace, close to `restyle
//     render` of a capture of that frame and far from the program's own
//     image; with the passthrough style it stays close to its own image;
//     with --size the image is scaled over the buffer.
//   - GLX under a private Xvfb: app_glx_loop's window, read back from the X
//     server after the swap (XGetImage), shows the wireframe look, close to
//     `restyle render` of a capture of that frame.
//   - State: app_inplace_state (OSMesa) and app_inplace_state_glx set
//     distinctive GL state and a pending GL error before each frame ends,
//     and check after it that every value and the error read back the same
//     (exit status 0); their final images show the style.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/e2e/process.h"
#include "tests/vk/image_compare.h"
#include "vk/restyler.h"

namespace restyle::e2e {
namespace {

constexpr double kTimeout = 30.0;  // hard limit for every child process, seconds

::testing::AssertionResult loadPng(const std::string& path, vk::Pixels& px) {
  std::string error;
  if (!fileExists(path)) return ::testing::AssertionFailure() << path << " was not written";
  if (!vk::readPng(path, px, error)) return ::testing::AssertionFailure() << path << ": " << error;
  return ::testing::AssertionSuccess();
}

// A binary P6 PPM (the test programs' output) as RGBA, top row first.
::testing::AssertionResult loadPpm(const std::string& path, vk::Pixels& px) {
  std::string data;
  if (!readFile(path, data)) return ::testing::AssertionFailure() << path << " was not written";
  std::istringstream in(data);
  std::string magic;
  unsigned w = 0, h = 0, max = 0;
  in >> magic >> w >> h >> max;
  in.get();
  if (magic != "P6" || !w || !h || max != 255) return ::testing::AssertionFailure() << path << ": not a P6 PPM";
  const size_t at = size_t(in.tellg());
  if (data.size() < at + size_t(w) * h * 3) return ::testing::AssertionFailure() << path << ": truncated";
  px.width = w;
  px.height = h;
  px.rgba.resize(size_t(w) * h * 4);
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    for (int c = 0; c < 3; ++c) px.rgba[4 * i + c] = uint8_t(data[at + 3 * i + c]);
    px.rgba[4 * i + 3] = 255;
  }
  return ::testing::AssertionSuccess();
}

// Share of pixels with every channel at or above `min`.
double shareAtLeast(const vk::Pixels& px, int min) {
  uint64_t n = 0;
  const uint64_t total = uint64_t(px.width) * px.height;
  for (uint64_t i = 0; i < total; ++i)
    if (px.rgba[4 * i] >= min && px.rgba[4 * i + 1] >= min && px.rgba[4 * i + 2] >= min) ++n;
  return total ? double(n) / double(total) : 0;
}

// Share of pixels with every channel at or below `max`.
double shareAtMost(const vk::Pixels& px, int max) {
  uint64_t n = 0;
  const uint64_t total = uint64_t(px.width) * px.height;
  for (uint64_t i = 0; i < total; ++i)
    if (px.rgba[4 * i] <= max && px.rgba[4 * i + 1] <= max && px.rgba[4 * i + 2] <= max) ++n;
  return total ? double(n) / double(total) : 0;
}

restyle::testing::ImageDifference difference(const vk::Pixels& a, const vk::Pixels& b, const char* what) {
  const restyle::testing::ImageDifference d = restyle::testing::compareImages(a, b, 8);
  std::printf("%s: mean abs %.3f, PSNR %.2f dB, share over 8/255 %.5f\n", what, d.mean_abs, d.psnr_db,
              d.share_over_8);
  return d;
}

class InplaceE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(tmp_.path().empty()) << "cannot create a temporary directory";
    ASSERT_TRUE(fileExists(binPath("restyle"))) << binPath("restyle") << " is not built";
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("restyle inplace e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }
  virtual std::vector<EnvVar> baseEnv() const { return {}; }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    const std::vector<EnvVar> base = baseEnv();
    e.insert(e.end(), base.begin(), base.end());
    return e;
  }
  ProcResult restyle(std::vector<std::string> args) const {
    args.insert(args.begin(), binPath("restyle"));
    return run(args, env(), kTimeout);
  }
  ProcResult program(const std::vector<std::string>& args) const { return run(args, env(), kTimeout); }

  // restyle-demo at 320x240, 3 frames, writing its last frame to `png`.
  std::vector<std::string> demo(const std::string& png) const {
    return {binPath("restyle-demo"), "--size", "320x240", "--frames", "3", "--out", png};
  }
  // `restyle run --present inplace --style STYLE [extra...] -- argv`.
  ProcResult inplace(const std::string& style, const std::vector<std::string>& argv,
                     const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> args = {"run", "--present", "inplace", "--style", style};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back("--");
    args.insert(args.end(), argv.begin(), argv.end());
    return restyle(args);
  }
  // The styled reference: frame `skip` of the program captured, drawn by `restyle render`.
  ::testing::AssertionResult renderCapture(const std::vector<std::string>& argv, uint64_t skip,
                                           const std::string& style, vk::Pixels& px) {
    const std::string rsf = tmp_.file("ref-" + style + ".rsf"), png = tmp_.file("ref-" + style + ".png");
    std::vector<std::string> cap = {"capture", "-o", rsf, "--frames", "1", "--skip", std::to_string(skip),
                                    "--keep-running", "--"};
    cap.insert(cap.end(), argv.begin(), argv.end());
    const ProcResult c = restyle(cap);
    if (!c.ok()) return ::testing::AssertionFailure() << "restyle capture: " << c.describe() << "\n" << c.err;
    const ProcResult r = restyle({"render", rsf, "--style", style, "-o", png});
    if (!r.ok()) return ::testing::AssertionFailure() << "restyle render: " << r.describe() << "\n" << r.err;
    return loadPng(png, px);
  }

  TempDir tmp_;
};

// ================================================================ OSMesa (restyle-demo)

TEST_F(InplaceE2E, OsmesaBufferShowsTheWireframeStyle) {
  const std::string own_png = tmp_.file("own.png"), styled_png = tmp_.file("wireframe.png");
  const ProcResult own_run = program(demo(own_png));
  ASSERT_TRUE(own_run.ok()) << own_run.describe() << "\n" << own_run.err;
  const ProcResult r = inplace("wireframe", demo(styled_png));
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_LT(r.seconds, 20.0);
  EXPECT_NE(r.err.find("restyle: inplace: style wireframe"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("passing the program's rendering through"), std::string::npos) << r.err;

  vk::Pixels own, styled, ref;
  ASSERT_TRUE(loadPng(own_png, own));
  ASSERT_TRUE(loadPng(styled_png, styled));
  ASSERT_TRUE(renderCapture(demo(tmp_.file("cap.png")), 2, "wireframe", ref));
  ASSERT_EQ(styled.width, 320u);
  ASSERT_EQ(styled.height, 240u);

  // The wireframe look: white paper and dark lines, where the program drew
  // a light blue-grey background and lit colours.
  const double white = shareAtLeast(styled, 245), ink = shareAtMost(styled, 80);
  std::printf("wireframe in the OSMesa buffer: white %.3f, ink %.3f; own image white %.3f\n", white, ink,
              shareAtLeast(own, 245));
  EXPECT_GT(white, 0.5);
  EXPECT_GT(ink, 0.02);
  EXPECT_LT(shareAtLeast(own, 245), 0.05);

  // Close to restyle render of the same frame (measured: identical), far
  // from the program's own.
  const auto near = difference(styled, ref, "inplace vs restyle render");
  ASSERT_TRUE(near.same_size) << ref.width << "x" << ref.height;
  EXPECT_LT(near.mean_abs, 1.0);
  EXPECT_LT(near.share_over_8, 0.01);
  const auto far = difference(styled, own, "inplace vs the program's own image");
  EXPECT_GT(far.mean_abs, 40.0);
  EXPECT_GT(far.share_over_8, 0.5);
}

TEST_F(InplaceE2E, OsmesaPassthroughStaysCloseToTheProgramsImage) {
  const std::string own_png = tmp_.file("own.png"), styled_png = tmp_.file("passthrough.png");
  const ProcResult own_run = program(demo(own_png));
  ASSERT_TRUE(own_run.ok()) << own_run.describe() << "\n" << own_run.err;
  const ProcResult r = inplace("passthrough", demo(styled_png));
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_NE(r.err.find("restyle: inplace: style passthrough"), std::string::npos) << r.err;
  vk::Pixels own, styled, ref;
  ASSERT_TRUE(loadPng(own_png, own));
  ASSERT_TRUE(loadPng(styled_png, styled));
  ASSERT_TRUE(renderCapture(demo(tmp_.file("cap.png")), 2, "passthrough", ref));
  // Exactly what `restyle render` draws of the frame (measured: identical)...
  const auto same = difference(styled, ref, "inplace passthrough vs restyle render");
  ASSERT_TRUE(same.same_size);
  EXPECT_LT(same.mean_abs, 0.5);
  EXPECT_LT(same.share_over_8, 0.005);
  // ...and close to the program's own image. Measured on 2026-12-13
  // (lavapipe, LLVM 15.0.6, 320x240, frame 2): mean abs 5.08, PSNR 22.63 dB,
  // share over 8/255 0.0775; as in the headless passthrough fidelity check
  // (styles_e2e_test.cpp) nearly all of it is the grid's 1-pixel lines,
  // rasterized onto neighbouring pixels. Bounds: PSNR - 3 dB, share and
  // mean * 1.5.
  const auto d = difference(styled, own, "inplace passthrough vs the program's own image");
  ASSERT_TRUE(d.same_size);
  EXPECT_GT(d.psnr_db, 19.5);
  EXPECT_LT(d.mean_abs, 7.7);
  EXPECT_LT(d.share_over_8, 0.12);
  EXPECT_GT(d.differing, 0u) << "the image was not replaced at all";
}

TEST_F(InplaceE2E, OsmesaSizeScalesTheImageOverTheBuffer) {
  const std::string full_png = tmp_.file("full.png"), half_png = tmp_.file("half.png");
  const ProcResult full = inplace("passthrough", demo(full_png));
  ASSERT_TRUE(full.ok()) << full.describe() << "\n" << full.err;
  const ProcResult half = inplace("passthrough", demo(half_png), {"--size", "160x120"});
  ASSERT_TRUE(half.ok()) << half.describe() << "\n" << half.err;
  vk::Pixels a, b;
  ASSERT_TRUE(loadPng(full_png, a));
  ASSERT_TRUE(loadPng(half_png, b));
  ASSERT_EQ(b.width, 320u);
  ASSERT_EQ(b.height, 240u);
  // The half-size image doubled over the whole buffer: the same picture,
  // coarser (not a quarter of it in a corner). Measured on 2026-12-13:
  // mean abs 5.84, PSNR 21.84 dB; bounds mean * 1.5, PSNR - 3 dB.
  const auto d = difference(b, a, "160x120 zoomed vs 320x240");
  EXPECT_LT(d.mean_abs, 8.8);
  EXPECT_GT(d.psnr_db, 18.8);
}

TEST_F(InplaceE2E, OsmesaProgramStateIsUnchanged) {
  const std::string own_ppm = tmp_.file("own.ppm"), styled_ppm = tmp_.file("toon.ppm");
  const ProcResult own_run = program({binPath("app_inplace_state"), own_ppm});
  ASSERT_TRUE(own_run.ok()) << "the test program fails on its own: " << own_run.describe() << "\n" << own_run.err;
  const ProcResult r = inplace("toon", {binPath("app_inplace_state"), styled_ppm});
  EXPECT_TRUE(r.ok()) << r.describe() << "\nstdout:\n" << r.out << "\nstderr:\n" << r.err;
  EXPECT_NE(r.out.find("app_inplace_state: all state matched"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("restyle: inplace: style toon"), std::string::npos) << r.err;
  vk::Pixels own, styled;
  ASSERT_TRUE(loadPpm(own_ppm, own));
  ASSERT_TRUE(loadPpm(styled_ppm, styled));
  // Toon: white paper, where the program cleared to a dark blue.
  std::printf("state program: toon white %.3f, own white %.3f\n", shareAtLeast(styled, 245), shareAtLeast(own, 245));
  EXPECT_GT(shareAtLeast(styled, 245), 0.5);
  EXPECT_LT(shareAtLeast(own, 245), 0.01);
}

// ================================================================ GLX under Xvfb

class InplaceGlxE2E : public InplaceE2E {
 protected:
  static void SetUpTestSuite() { x_.start(); }
  static void TearDownTestSuite() { x_.stop(); }
  void SetUp() override {
    InplaceE2E::SetUp();
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
  }
  std::vector<EnvVar> baseEnv() const override { return {{"DISPLAY", x_.display()}}; }

  static SuiteXvfb x_;
};
SuiteXvfb InplaceGlxE2E::x_;

TEST_F(InplaceGlxE2E, WindowShowsTheWireframeStyle) {
  const std::string own_ppm = tmp_.file("own.ppm"), styled_ppm = tmp_.file("wireframe.ppm");
  const ProcResult own_run = program({binPath("app_glx_loop"), own_ppm});
  ASSERT_TRUE(own_run.ok()) << own_run.describe() << "\n" << own_run.err;
  const ProcResult r = inplace("wireframe", {binPath("app_glx_loop"), styled_ppm});
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_NE(r.err.find("restyle: inplace: style wireframe"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("passing the program's rendering through"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("glGetError frames: 0x0000"), std::string::npos) << r.out;

  vk::Pixels own, styled, ref;
  ASSERT_TRUE(loadPpm(own_ppm, own));
  ASSERT_TRUE(loadPpm(styled_ppm, styled));
  ASSERT_TRUE(renderCapture({binPath("app_glx_loop"), tmp_.file("cap.ppm")}, 3, "wireframe", ref));
  ASSERT_EQ(styled.width, 240u);
  ASSERT_EQ(styled.height, 180u);
  const double white = shareAtLeast(styled, 245), ink = shareAtMost(styled, 80);
  std::printf("wireframe in the GLX window: white %.3f, ink %.3f; own window white %.3f, dark %.3f\n", white, ink,
              shareAtLeast(own, 245), shareAtMost(own, 60));
  EXPECT_GT(white, 0.8);
  EXPECT_GT(ink, 0.005);
  EXPECT_LT(shareAtLeast(own, 245), 0.01);
  EXPECT_GT(shareAtMost(own, 60), 0.5) << "the program's own dark blue background";
  // Measured: identical to restyle render of the captured frame.
  const auto near = difference(styled, ref, "window vs restyle render");
  ASSERT_TRUE(near.same_size) << ref.width << "x" << ref.height;
  EXPECT_LT(near.mean_abs, 1.0);
  EXPECT_LT(near.share_over_8, 0.01);
  const auto far = difference(styled, own, "window vs the program's own window");
  EXPECT_GT(far.mean_abs, 80.0);
}

TEST_F(InplaceGlxE2E, GlxProgramStateIsUnchanged) {
  const std::string own_ppm = tmp_.file("own.ppm"), styled_ppm = tmp_.file("toon.ppm");
  const ProcResult own_run = program({binPath("app_inplace_state_glx"), own_ppm});
  ASSERT_TRUE(own_run.ok()) << "the test program fails on its own: " << own_run.describe() << "\n" << own_run.err;
  const ProcResult r = inplace("toon", {binPath("app_inplace_state_glx"), styled_ppm});
  EXPECT_TRUE(r.ok()) << r.describe() << "\nstdout:\n" << r.out << "\nstderr:\n" << r.err;
  EXPECT_NE(r.out.find("app_inplace_state: all state matched"), std::string::npos) << r.out;
  vk::Pixels own, styled;
  ASSERT_TRUE(loadPpm(own_ppm, own));
  ASSERT_TRUE(loadPpm(styled_ppm, styled));
  std::printf("GLX state program: toon white %.3f, own white %.3f\n", shareAtLeast(styled, 245),
              shareAtLeast(own, 245));
  EXPECT_GT(shareAtLeast(styled, 245), 0.5);
  EXPECT_LT(shareAtLeast(own, 245), 0.01);
}

}  // namespace
}  // namespace restyle::e2e
