// End-to-end tests of the drawing side of the built `restyle` binary:
//   - `restyle run --present headless --style toon ... -- glxgears` under a
//     private Xvfb writes exactly the asked frames, each the gears in toon
//     tones with black outlines on white, with one stats line per image;
//   - `restyle demo --out DIR --validate` (OSMesa, no X) writes the demo's own
//     image, one image per built-in style and the contact sheet;
//   - passthrough fidelity: the passthrough image of the demo's frame against
//     the demo's own OSMesa image, at MSAA 1 and 4, under stated bounds;
//   - `restyle capture --with-image` and `restyle render --compare` on the demo;
//   - `restyle styles`, `restyle styles --path NAME`, `restyle devices`;
//   - error reports: style files (file:line), GLSL errors (shader:line), a
//     frame out of range and a truncated capture (exit 2 with a reason).
// Every Vulkan run has the validation layers on and must log nothing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "scene/rsf.h"
#include "tests/e2e/process.h"
#include "tests/vk/image_compare.h"
#include "vk/restyler.h"

namespace restyle::e2e {
namespace {

namespace fs = std::filesystem;

constexpr double kTimeout = 30.0;  // hard limit for every child process, seconds

// The built-in styles, in the order `restyle styles` lists them.
const std::vector<std::string> kStyles = {"passthrough", "wireframe",           "wireframe-features", "depth-cued",
                                          "sketch",      "colored-pencil",      "colored-pencil-2001", "pencil",
                                          "hatching",    "toon",                "blueprint",          "high-contrast"};

// The whole test environment (see CMakeLists.txt: ctest may set only its
// first entry), given to every child.

// Lines of the text that mention Vulkan validation (the context logs each
// message as "restyle: validation: ..."; the layer counts them as "...
// validation messages ...").
std::string validationLines(const std::string& text) {
  std::istringstream in(text);
  std::string line, found;
  while (std::getline(in, line)) {
    std::string lower = line;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (lower.find("validation") != std::string::npos) found += line + "\n";
  }
  return found;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(line);
  return out;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

::testing::AssertionResult loadPng(const std::string& path, vk::Pixels& px) {
  std::string error;
  if (!fileExists(path)) return ::testing::AssertionFailure() << path << " was not written";
  if (!vk::readPng(path, px, error)) return ::testing::AssertionFailure() << path << ": " << error;
  return ::testing::AssertionSuccess();
}

// Pixel classes of a toon image of glxgears.
struct GearPixels {
  uint64_t total = 0;
  uint64_t ink = 0;    // every channel below 40: outlines
  uint64_t red = 0, green = 0, blue = 0;  // one channel >= 100, the others below half of it
  uint64_t white = 0;  // every channel >= 250: the style's background
};

GearPixels classify(const vk::Pixels& px) {
  GearPixels g;
  g.total = uint64_t(px.width) * px.height;
  for (uint64_t i = 0; i < g.total; ++i) {
    const int r = px.rgba[4 * i], gr = px.rgba[4 * i + 1], b = px.rgba[4 * i + 2];
    if (r < 40 && gr < 40 && b < 40) ++g.ink;
    if (r >= 250 && gr >= 250 && b >= 250) ++g.white;
    if (r >= 100 && 2 * gr < r && 2 * b < r) ++g.red;
    if (gr >= 100 && 2 * r < gr && 2 * b < gr) ++g.green;
    if (b >= 100 && 2 * r < b && 2 * gr < b) ++g.blue;
  }
  return g;
}

std::set<uint32_t> distinctColours(const vk::Pixels& px, size_t stop_at) {
  std::set<uint32_t> c;
  for (size_t i = 0; i + 3 < px.rgba.size() && c.size() < stop_at; i += 4)
    c.insert(uint32_t(px.rgba[i]) | uint32_t(px.rgba[i + 1]) << 8 | uint32_t(px.rgba[i + 2]) << 16);
  return c;
}

class StylesE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(tmp_.path().empty()) << "cannot create a temporary directory";
    ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("restyle styles e2e: files kept in %s\n", tmp_.path().c_str());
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
    args.insert(args.begin(), cliPath());
    return run(args, env(), kTimeout);
  }
  // A one-frame capture of app_immediate (OSMesa), for the error cases.
  std::string smallCapture() {
    const std::string rsf = tmp_.file("small.rsf");
    const ProcResult cap = restyle({"capture", "-o", rsf, "--", binPath("app_immediate"), tmp_.file("small.ppm")});
    EXPECT_TRUE(cap.ok()) << "restyle capture -- app_immediate: " << cap.describe() << "\n" << cap.err;
    return cap.ok() ? rsf : "";
  }

  TempDir tmp_;
};

// ================================================================ headless glxgears under Xvfb

class HeadlessE2E : public StylesE2E {
 protected:
  static void SetUpTestSuite() { x_.start({"glxgears"}); }
  static void TearDownTestSuite() { x_.stop(); }

  void SetUp() override {
    StylesE2E::SetUp();
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
  }
  std::vector<EnvVar> baseEnv() const override { return {{"DISPLAY", x_.display()}}; }

  static SuiteXvfb x_;
};
SuiteXvfb HeadlessE2E::x_;

// The fields `restyle info --json` gives each frame that the stats lines
// carry too (all but the Stream dumps "transforms" and "batch_list").
const std::vector<std::string> kInfoFields = {
    "frame",     "context",     "end",        "clear_color", "batches",         "vertices",
    "locations", "triangles",   "degenerate", "dropped",     "lines",           "points",
    "edges",     "boundary",    "nonmanifold", "silhouettes", "creases",        "objects",
    "object_ids", "cache_hits", "computed",   "times_ms",    "stream_vertices", "primitives",
    "sources",   "distinct_transforms", "distinct_modelviews", "distinct_states"};

TEST_F(HeadlessE2E, ToonGlxgearsWritesFiveFramesWithOutlines) {
  const std::string out = tmp_.file("shots");
  const std::string stats = out + "/stats.jsonl";
  fs::create_directories(out);
  const ProcResult r = restyle({"run", "--present", "headless", "--style", "toon", "--frames", "5", "--out", out,
                                "--stats", stats, "--validate", "--", findInPath("glxgears")});
  // No time limit here: speed is measured in bench/, and the run's own
  // timeout catches a hang.
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_EQ(validationLines(r.err), "") << "Vulkan validation messages";

  // Exactly frame-00000.png .. frame-00004.png (and the stats file).
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame-00000.png", "frame-00001.png", "frame-00002.png",
                                             "frame-00003.png", "frame-00004.png", "stats.jsonl"}));

  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%05d.png", i);
    SCOPED_TRACE(name);
    vk::Pixels px;
    ASSERT_TRUE(loadPng(out + "/" + name, px));
    EXPECT_EQ(px.width, 300u) << "glxgears' default window";
    EXPECT_EQ(px.height, 300u);
    const GearPixels g = classify(px);
    std::printf("%s: %llu pixels, ink %llu, red %llu, green %llu, blue %llu, white %llu\n", name,
                (unsigned long long)g.total, (unsigned long long)g.ink, (unsigned long long)g.red,
                (unsigned long long)g.green, (unsigned long long)g.blue, (unsigned long long)g.white);
    // Measured 2026-12-13 on lavapipe (LLVM 15), frames 0..4 of 90000
    // pixels: ink 4229..4339 (4.7 %), red 14754..14783 (16.4 %), green
    // 3364..3442 (3.8 %), blue 2591..2618 (2.9 %), white 61941..61990
    // (68.9 %). The bounds are about half of that, so that only missing
    // outlines, gears or background fail.
    EXPECT_GT(g.ink, g.total / 50) << "black outlines";
    EXPECT_GT(g.red, g.total / 12) << "the red gear";
    EXPECT_GT(g.green, g.total / 60) << "the green gear";
    EXPECT_GT(g.blue, g.total / 80) << "the blue gear";
    EXPECT_GT(g.white, g.total / 3) << "white background";
    for (auto [x, y] : {std::pair<uint32_t, uint32_t>{0, 0}, {px.width - 1, 0}, {0, px.height - 1}}) {
      const uint8_t* p = &px.rgba[4 * (size_t(y) * px.width + x)];
      EXPECT_TRUE(p[0] >= 250 && p[1] >= 250 && p[2] >= 250)
          << "corner (" << x << ", " << y << ") is " << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
    }
  }

  std::string text;
  ASSERT_TRUE(readFile(stats, text)) << stats;
  const std::vector<std::string> lines = splitLines(text);
  ASSERT_EQ(lines.size(), 5u) << text;
  int64_t last_frame = -1;
  for (size_t i = 0; i < lines.size(); ++i) {
    SCOPED_TRACE("stats line " + std::to_string(i));
    const nlohmann::json j = nlohmann::json::parse(lines[i], nullptr, false);
    ASSERT_TRUE(j.is_object()) << lines[i];
    for (const std::string& k : kInfoFields) EXPECT_TRUE(j.contains(k)) << "no \"" << k << "\"";
    ASSERT_TRUE(j.contains("render_ms"));
    const nlohmann::json& ms = j["render_ms"];
    const double total = ms.is_number() ? ms.get<double>() : ms.value("total", -1.0);
    EXPECT_GT(total, 0.0) << "render_ms " << ms.dump();
    EXPECT_EQ(j.value("style", ""), "toon");
    char name[32];
    std::snprintf(name, sizeof name, "frame-%05zu.png", i);
    if (j.contains("image")) {
      EXPECT_EQ(j["image"], name);
    }
    EXPECT_GT(j.value("triangles", 0), 0);
    EXPECT_GT(j.value("silhouettes", 0), 0);
    const int64_t f = j.value("frame", int64_t(-1));
    EXPECT_GT(f, last_frame) << "frame numbers increase";
    last_frame = f;
  }
}

TEST_F(HeadlessE2E, EveryAndSizeAreHonoured) {
  const std::string out = tmp_.file("every");
  const std::string stats = tmp_.file("every.jsonl");
  const ProcResult r = restyle({"run", "--present", "headless", "--style", "toon", "--frames", "2", "--every", "2",
                                "--size", "200x150", "--out", out, "--stats", stats, "--validate", "--",
                                findInPath("glxgears")});
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_EQ(validationLines(r.err), "") << "Vulkan validation messages";
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame-00000.png", "frame-00001.png"}));
  for (const std::string& n : names) {
    vk::Pixels px;
    ASSERT_TRUE(loadPng(out + "/" + n, px));
    EXPECT_EQ(px.width, 200u) << n;
    EXPECT_EQ(px.height, 150u) << n;
    const GearPixels g = classify(px);
    EXPECT_GT(g.ink, g.total / 50) << n << ": black outlines";
    EXPECT_GT(g.red, g.total / 20) << n << ": the red gear";
  }
  std::string text;
  ASSERT_TRUE(readFile(stats, text));
  const std::vector<std::string> lines = splitLines(text);
  ASSERT_EQ(lines.size(), 2u) << text;
  const nlohmann::json a = nlohmann::json::parse(lines[0], nullptr, false);
  const nlohmann::json b = nlohmann::json::parse(lines[1], nullptr, false);
  ASSERT_TRUE(a.is_object() && b.is_object());
  EXPECT_EQ(b.value("frame", int64_t(0)) - a.value("frame", int64_t(0)), 2) << "every second frame is drawn";
}

// ================================================================ the demo (OSMesa, no X)

TEST_F(StylesE2E, DemoWritesEveryStyleAndTheContactSheet) {
  const std::string out = tmp_.file("demo");
  const ProcResult r = restyle({"demo", "--out", out, "--validate"});
  // No time limit here: speed is measured in bench/, and the run's own
  // timeout catches a hang.
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  EXPECT_EQ(validationLines(r.err), "") << "Vulkan validation messages";

  vk::Pixels own;
  ASSERT_TRUE(loadPng(out + "/demo.png", own));
  EXPECT_EQ(own.width, 640u);
  EXPECT_EQ(own.height, 480u);
  for (const std::string& name : kStyles) {
    SCOPED_TRACE(name);
    vk::Pixels px;
    ASSERT_TRUE(loadPng(out + "/" + name + ".png", px));
    EXPECT_EQ(px.width, 640u);
    EXPECT_EQ(px.height, 480u);
    EXPECT_GE(distinctColours(px, 16).size(), 16u) << "the image is (nearly) blank";
  }
  vk::Pixels sheet;
  ASSERT_TRUE(loadPng(out + "/contact-sheet.png", sheet));
  // 13 tiles (the program's own image and the 12 styles), 4 to a row, each
  // 320x240, plus labels and margins.
  EXPECT_GT(sheet.width, 4u * 320u);
  EXPECT_GT(sheet.height, 4u * 240u);
  EXPECT_GE(distinctColours(sheet, 64).size(), 64u);
}

// The passthrough style against the program's own OSMesa image of the same
// frame, at MSAA 1 (the demo's passthrough.png) and MSAA 4 (restyle render).
TEST_F(StylesE2E, PassthroughFidelity) {
  const std::string out = tmp_.file("demo");
  const ProcResult r = restyle({"demo", "--out", out, "--validate"});
  ASSERT_TRUE(r.ok()) << r.describe() << "\nstderr:\n" << r.err;
  const std::string msaa4 = tmp_.file("passthrough-msaa4.png");
  const ProcResult r4 =
      restyle({"render", out + "/demo.rsf", "--style", "passthrough", "--msaa", "4", "--validate", "-o", msaa4});
  ASSERT_TRUE(r4.ok()) << r4.describe() << "\nstderr:\n" << r4.err;
  EXPECT_EQ(validationLines(r4.err), "");

  vk::Pixels own, p1, p4;
  ASSERT_TRUE(loadPng(out + "/demo.png", own));
  ASSERT_TRUE(loadPng(out + "/passthrough.png", p1));
  ASSERT_TRUE(loadPng(msaa4, p4));

  // Measured on 2026-12-13 (lavapipe, LLVM 15.0.6, the demo at 640x480,
  // its frame 2, `restyle demo` / `restyle render --msaa 4`):
  //   MSAA 1: mean abs 2.80, PSNR 25.21 dB, share over 8/255 0.0424
  //   MSAA 4: mean abs 3.00, PSNR 25.02 dB, share over 8/255 0.0484
  // Nearly all of the difference is the demo's 1-pixel grid lines (the
  // program's GL_LINES), which OSMesa and Vulkan rasterize onto neighbouring
  // pixels; the lit surfaces agree within 8/255 almost everywhere. MSAA 4
  // smooths the lines' edges, which OSMesa does not, so it is a little
  // further off. Bounds: PSNR measured - 3 dB rounded down; share and mean
  // measured * 1.5 rounded up.
  struct Case {
    const char* label;
    const vk::Pixels* px;
    double min_psnr, max_share, max_mean;
  };
  const Case cases[] = {{"msaa1", &p1, 22.0, 0.07, 4.2}, {"msaa4", &p4, 22.0, 0.08, 4.5}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    const restyle::testing::ImageDifference d = restyle::testing::compareImages(*c.px, own, 8);
    ASSERT_TRUE(d.same_size) << c.px->width << "x" << c.px->height << " vs " << own.width << "x" << own.height;
    std::printf("passthrough fidelity %s: mean abs %.4f, PSNR %.3f dB, share over 8/255 %.6f\n", c.label,
                d.mean_abs, d.psnr_db, d.share_over_8);
    const std::string l = c.label;
    RecordProperty(l + "_mean_abs", std::to_string(d.mean_abs));
    RecordProperty(l + "_psnr_db", std::to_string(d.psnr_db));
    RecordProperty(l + "_share_over_8", std::to_string(d.share_over_8));
    EXPECT_GE(d.psnr_db, c.min_psnr);
    EXPECT_LE(d.share_over_8, c.max_share);
    EXPECT_LE(d.mean_abs, c.max_mean);
    if (HasFailure()) {
      std::string error;
      vk::writePng(tmp_.file(l + "-diff.png"), restyle::testing::diffImage(*c.px, own, 8), error);
    }
  }
}

// `restyle capture --with-image` on the bundled demo, then `restyle render
// --style passthrough --compare`: the stored image of the last frame is the
// demo's own PNG, and the measures (text and --json) are those of the
// rendered PNG against it, with a PSNR in a sane range (25.2 dB measured on
// 2026-12-23, lavapipe, LLVM 15.0.6, 640x480; the same frame as
// PassthroughFidelity). A capture without images is refused with a reason.
TEST_F(StylesE2E, CaptureWithImageAndRenderCompare) {
  const std::string rsf = tmp_.file("demo-image.rsf"), own_png = tmp_.file("demo-own.png");
  const ProcResult cap = restyle({"capture", "--with-image", "-o", rsf, "--", binPath("restyle-demo"), "--frames", "3",
                                  "--out", own_png});
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\nstderr:\n" << cap.err;
  std::vector<scene::Stream> frames;
  std::vector<scene::FrameExtras> extras;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error, &extras)) << error;
  ASSERT_EQ(extras.size(), 3u);
  vk::Pixels own;
  ASSERT_TRUE(loadPng(own_png, own));
  const scene::FrameImage& last = extras[2].image;
  ASSERT_EQ(last.width, own.width);
  ASSERT_EQ(last.height, own.height);
  vk::Pixels stored{last.width, last.height, last.rgba};
  for (size_t i = 3; i < stored.rgba.size(); i += 4) stored.rgba[i] = own.rgba[i];  // the demo's PNG has no alpha
  EXPECT_EQ(stored.rgba, own.rgba) << "the stored image is not the demo's own";

  const std::string drawn = tmp_.file("passthrough-compare.png");
  const ProcResult text = restyle({"render", rsf, "--frame", "2", "--style", "passthrough", "--compare", "--validate",
                                   "-o", drawn});
  ASSERT_TRUE(text.ok()) << text.describe() << "\nstderr:\n" << text.err;
  EXPECT_EQ(validationLines(text.err), "");
  EXPECT_NE(text.out.find("against the program's image (640x480): PSNR "), std::string::npos) << text.out;
  const ProcResult js = restyle({"render", rsf, "--frame", "2", "--style", "passthrough", "--compare", "--json"});
  ASSERT_TRUE(js.ok()) << js.describe() << "\nstderr:\n" << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << js.out;
  EXPECT_EQ(j["style"], "passthrough");
  EXPECT_EQ(j["frame"], 2);
  EXPECT_EQ(j["width"], 640);
  ASSERT_TRUE(j["psnr_db"].is_number()) << js.out;
  const double psnr = j["psnr_db"].get<double>();
  EXPECT_GE(psnr, 20.0) << "passthrough is far from the demo's own image";
  EXPECT_LE(psnr, 40.0) << "too close to be a render of the frame (compared with itself?)";
  vk::Pixels px;
  ASSERT_TRUE(loadPng(drawn, px));
  const restyle::testing::ImageDifference d = restyle::testing::compareImages(px, stored, 8);
  EXPECT_NEAR(j["mean_abs_error"].get<double>(), d.mean_abs, 1e-9);
  EXPECT_NEAR(j["share_over_8"].get<double>(), d.share_over_8, 1e-9);
  EXPECT_NEAR(psnr, d.psnr_db, 1e-9);

  const std::string plain = tmp_.file("demo-plain.rsf");
  ASSERT_TRUE(restyle({"capture", "-o", plain, "--", binPath("restyle-demo"), "--frames", "1", "--out",
                       tmp_.file("plain.png")})
                  .ok());
  const ProcResult none = restyle({"render", plain, "--compare"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("holds no program image (restyle capture --with-image)"), std::string::npos) << none.err;
}

// ================================================================ listings

TEST_F(StylesE2E, SheetTilesImagesWithLabels) {
  // Two images, red and blue, 40x30: tiles of 100 pixels in two columns.
  for (const auto& [name, r, b] : {std::tuple{"red.png", 255, 0}, std::tuple{"blue.png", 0, 255}}) {
    vk::Pixels px;
    px.width = 40;
    px.height = 30;
    px.rgba.clear();
    for (uint32_t i = 0; i < px.width * px.height; ++i) px.rgba.insert(px.rgba.end(), {uint8_t(r), 0, uint8_t(b), 255});
    std::string error;
    ASSERT_TRUE(vk::writePng(tmp_.file(name), px, error)) << error;
  }
  const std::string sheet = tmp_.file("sheet.png");
  const ProcResult r = restyle({"sheet", "-o", sheet, "--columns", "2", "--width", "100", tmp_.file("red.png") + "=red",
                                tmp_.file("blue.png")});
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  vk::Pixels got;
  std::string error;
  ASSERT_TRUE(vk::readPng(sheet, got, error)) << error;
  EXPECT_EQ(got.width, 2u * (100 + 12) + 12);
  auto at = [&](uint32_t x, uint32_t y) { return &got.rgba[(size_t(y) * got.width + x) * 4]; };
  EXPECT_EQ(at(12 + 50, 12 + 30)[0], 255);  // the red tile
  EXPECT_EQ(at(12 + 112 + 50, 12 + 30)[2], 255);  // the blue one beside it
  const ProcResult missing = restyle({"sheet", "-o", sheet, tmp_.file("none.png")});
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find("restyle: sheet: " + tmp_.file("none.png")), std::string::npos) << missing.err;
}

TEST_F(StylesE2E, StylesAreListedInOrderWithDescriptions) {
  const ProcResult r = restyle({"styles"});
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  std::vector<std::string> names;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    std::string name, description;
    in >> name;
    std::getline(in, description);
    description.erase(0, description.find_first_not_of(' '));
    names.push_back(name);
    EXPECT_FALSE(description.empty()) << name << " has no description";
    EXPECT_FALSE(startsWith(description, "(cannot load")) << line;
  }
  EXPECT_EQ(names, kStyles) << r.out;

  const ProcResult p = restyle({"styles", "--path", "toon"});
  ASSERT_TRUE(p.ok()) << p.describe() << "\n" << p.err;
  const std::vector<std::string> out = splitLines(p.out);
  ASSERT_EQ(out.size(), 1u) << p.out;
  const fs::path path(out[0]);
  EXPECT_TRUE(path.is_absolute()) << out[0];
  EXPECT_EQ(path.extension(), ".toml") << out[0];
  EXPECT_EQ(path.stem(), "toon") << out[0];
  EXPECT_TRUE(fs::is_regular_file(path)) << out[0];

  const ProcResult none = restyle({"styles", "--path", "no-such-style"});
  EXPECT_TRUE(none.exited && none.exit_code == 2) << none.describe();
  EXPECT_NE(none.err.find("no-such-style"), std::string::npos) << none.err;
}

TEST_F(StylesE2E, DevicesListLavapipe) {
  const ProcResult r = restyle({"devices"});
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  bool found = false;
  for (const std::string& line : splitLines(r.out))
    if (line.find("llvmpipe") != std::string::npos) found = true;
  EXPECT_TRUE(found) << r.out;
}

// ================================================================ errors

// A style file with an unknown key: exit 2 and "<absolute path>:<line>: ...",
// also when the file is named by a relative path.
TEST_F(StylesE2E, UnknownStyleKeyIsReportedWithFileAndLine) {
  const std::string rsf = smallCapture();
  ASSERT_FALSE(rsf.empty());
  const std::string dir = fs::canonical(tmp_.path()).string();
  const std::string style = dir + "/bad.toml";
  writeText(style,
            "name = \"bad\"\n"
            "description = \"an unknown key on line 3\"\n"
            "bogus = 3\n"
            "\n"
            "[[pass]]\n"
            "name = \"shade\"\n"
            "source = \"triangles\"\n"
            "vertex = \"mesh.vert\"\n"
            "fragment = \"passthrough.frag\"\n");
  const std::string png = tmp_.file("bad.png");
  const ProcResult r = restyle({"render", rsf, "--style", style, "-o", png});
  EXPECT_TRUE(r.exited && r.exit_code == 2) << r.describe() << "\n" << r.err;
  EXPECT_TRUE(startsWith(r.err, style + ":3: ")) << r.err;
  EXPECT_NE(r.err.find("bogus"), std::string::npos) << r.err;
  EXPECT_FALSE(fileExists(png));

  // The same file named relative to the working directory.
  const ProcResult rel = run({"sh", "-c", "cd \"$1\" && exec \"$2\" render \"$3\" --style bad.toml -o bad.png", "sh",
                              dir, cliPath(), rsf},
                             env(), kTimeout);
  EXPECT_TRUE(rel.exited && rel.exit_code == 2) << rel.describe() << "\n" << rel.err;
  EXPECT_TRUE(startsWith(rel.err, style + ":3: ")) << rel.err;
}

// A fragment shader with a GLSL error on line N: "<absolute shader path>:N:",
// with and without an #include before it.
TEST_F(StylesE2E, GlslErrorIsReportedWithShaderFileAndLine) {
  const std::string rsf = smallCapture();
  ASSERT_FALSE(rsf.empty());
  const std::string dir = fs::canonical(tmp_.path()).string();
  struct Case {
    const char* name;
    std::string source;
    int line;
  };
  const Case cases[] = {
      {"plain",
       "#version 450\n"
       "layout(location = 0) out vec4 out_color;\n"
       "void main() {\n"
       "  out_color = vec4(1.0) + undefined_thing;\n"
       "}\n",
       4},
      {"included",
       "#version 450\n"
       "#extension GL_GOOGLE_include_directive : require\n"
       "#include \"restyle.glsl\"\n"
       "layout(location = 0) out vec4 out_color;\n"
       "\n"
       "void main() {\n"
       "  out_color = vec4(1.0) + undefined_thing;\n"
       "}\n",
       7},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string shader = dir + "/" + c.name + ".frag";
    const std::string style = dir + "/" + c.name + ".toml";
    writeText(shader, c.source);
    writeText(style, std::string("name = \"") + c.name +
                         "\"\n"
                         "description = \"a GLSL error\"\n"
                         "\n"
                         "[[pass]]\n"
                         "name = \"shade\"\n"
                         "source = \"triangles\"\n"
                         "vertex = \"mesh.vert\"\n"
                         "fragment = \"" +
                         c.name + ".frag\"\n");
    const ProcResult r = restyle({"render", rsf, "--style", style, "--validate", "-o", tmp_.file("glsl.png")});
    EXPECT_TRUE(r.exited && r.exit_code == 2) << r.describe() << "\n" << r.err;
    EXPECT_NE(r.err.find(shader + ":" + std::to_string(c.line) + ":"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("undefined_thing"), std::string::npos) << r.err;
    EXPECT_EQ(validationLines(r.err), "");
  }
}

TEST_F(StylesE2E, FrameOutOfRangeIsRefused) {
  const std::string rsf = smallCapture();
  ASSERT_FALSE(rsf.empty());
  const std::string png = tmp_.file("f99.png");
  const ProcResult r = restyle({"render", rsf, "--frame", "99", "-o", png});
  EXPECT_TRUE(r.exited && r.exit_code == 2) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find("99"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0..0"), std::string::npos) << "names the frames there are: " << r.err;
  EXPECT_FALSE(fileExists(png));
  // Frame 0 of the same file renders.
  const ProcResult ok = restyle({"render", rsf, "--frame", "0", "--validate", "-o", png});
  EXPECT_TRUE(ok.ok()) << ok.describe() << "\n" << ok.err;
  EXPECT_TRUE(fileExists(png));
}

TEST_F(StylesE2E, TruncatedCaptureIsRefusedWithAReason) {
  const std::string rsf = smallCapture();
  ASSERT_FALSE(rsf.empty());
  std::string bytes;
  ASSERT_TRUE(readFile(rsf, bytes));
  ASSERT_GT(bytes.size(), 64u);
  // Cut at several places: inside the header, just after it, halfway, one byte short.
  for (size_t keep : {size_t(0), size_t(5), size_t(20), bytes.size() / 2, bytes.size() - 1}) {
    SCOPED_TRACE("first " + std::to_string(keep) + " of " + std::to_string(bytes.size()) + " bytes");
    const std::string cut = tmp_.file("cut-" + std::to_string(keep) + ".rsf");
    writeText(cut, bytes.substr(0, keep));
    const std::string png = tmp_.file("cut.png");
    const ProcResult r = restyle({"render", cut, "-o", png});
    EXPECT_TRUE(r.exited && r.exit_code == 2) << r.describe() << "\n" << r.err;
    EXPECT_TRUE(startsWith(r.err, "restyle: ")) << r.err;
    EXPECT_NE(r.err.find(cut), std::string::npos) << "names the file: " << r.err;
    EXPECT_GT(r.err.size(), std::string("restyle: ").size() + cut.size() + 4) << "gives a reason: " << r.err;
    EXPECT_FALSE(fileExists(png));
  }
}

}  // namespace
}  // namespace restyle::e2e
