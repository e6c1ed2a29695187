// The silhouette methods added to the style format, on lavapipe with the
// validation layers on (zero messages allowed):
// - smooth silhouettes (silhouettes = "smooth", Hertzmann & Zorin 2000): on
//   a coarse sphere the drawn pixels lie on the zero-crossing segments
//   computed here from the same vertex normals, and cover them; the corner
//   cases (a vertex with g = 0 exactly, all of one sign, a degenerate
//   triangle) on single triangles;
// - image-space edges (target = "gbuffer" + image_edges.frag): on a cube,
//   edges at its outline and at its creases, none inside the faces, at
//   MSAA 1 and 4;
// - the loader's checks of the new keys.
#include <gtest/gtest.h>

#include <dlfcn.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "styles/style.h"
#include "tests/unit/frame_testing.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
namespace st = restyle::styles;
namespace vk = restyle::vk;
using rt::operator*;

namespace {

// See render_test.cpp: keeps lavapipe loaded so LeakSanitizer sees its
// process-lifetime allocations as reachable.
[[maybe_unused]] void* const kKeepDriver = ::dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);

const fs::path kSource = RESTYLE_SOURCE_DIR;

using P2 = std::array<double, 2>;

struct Segment {
  P2 a, b;
};

double distanceToSegment(const P2& p, const Segment& s) {
  const double dx = s.b[0] - s.a[0], dy = s.b[1] - s.a[1];
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p[0] - s.a[0]) * dx + (p[1] - s.a[1]) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - (s.a[0] + t * dx), p[1] - (s.a[1] + t * dy));
}

// Dark pixel centres of an image, in GL window pixels (y up): a quarter
// covered by a black line or more. (A 1 px anti-aliased line exactly on a
// pixel boundary covers the two rows beside it by half each.)
std::vector<P2> darkPixels(const vk::Pixels& px) {
  std::vector<P2> out;
  for (uint32_t row = 0; row < px.height; ++row)
    for (uint32_t x = 0; x < px.width; ++x) {
      const uint8_t* c = &px.rgba[(size_t(row) * px.width + x) * 4];
      if (int(c[0]) + c[1] + c[2] < 3 * 192) out.push_back({x + 0.5, px.height - row - 0.5});
    }
  return out;
}

bool darkNear(const std::vector<P2>& dark, const P2& p, double r) {
  for (const P2& d : dark)
    if (std::hypot(d[0] - p[0], d[1] - p[1]) <= r) return true;
  return false;
}

class SilhouetteMethods : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    vk::RestylerOptions o;
    o.device.validate = true;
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

  static vk::Pixels draw(const rs::Stream& s, const std::string& style, uint32_t w, uint32_t h, uint32_t msaa = 1) {
    std::string error;
    EXPECT_TRUE(restyler_->setStyle(style, error)) << error;
    vk::RenderSettings settings;
    settings.width = w;
    settings.height = h;
    settings.msaa = msaa;
    vk::Pixels p;
    auto r = restyler_->render(s, settings, p);
    EXPECT_TRUE(r) << r.error().str();
    if (const char* dir = std::getenv("RESTYLE_TEST_IMAGES")) {
      std::string e;
      static int n = 0;
      vk::writePng(std::string(dir) + "/silhouette-methods-" + std::to_string(n++) + ".png", p, e);
    }
    return p;
  }

  // A style file written for one test (removed with the test's temp dir).
  static std::string styleFile(const std::string& name, const std::string& text) {
    const fs::path dir = fs::temp_directory_path() / ("restyle-silhouette-test-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path p = dir / (name + ".toml");
    std::ofstream(p) << text;
    return p.string();
  }

  static vk::Restyler* restyler_;
};
vk::Restyler* SilhouetteMethods::restyler_ = nullptr;

// Only the smooth silhouettes, 1 px, no hidden-line pass (every segment the
// geometry shader emits is seen).
const char* kSmoothOnly = R"(name = "smooth-only"
description = "Smooth silhouettes alone."
[params]
line_width = { type = "float", default = 1.0 }
[[pass]]
name = "silhouettes"
silhouettes = "smooth"
fragment = "ink_line.frag"
depth_test = false
depth_write = false
blend = "alpha"
)";

// The window pixels of an eye-space point under projection p (w x h).
P2 project(const rt::Mat4& p, const rt::Vec3& e, uint32_t w, uint32_t h) {
  const rt::Vec4 c = rt::apply(p, {e[0], e[1], e[2], 1});
  return {(c[0] / c[3] * 0.5 + 0.5) * w, (c[1] / c[3] * 0.5 + 0.5) * h};
}

// The zero-crossing segments of g = n.v over the mesh's triangles, as the
// geometry shader computes them (g >= 0 counts as front), in window pixels.
std::vector<Segment> expectedSegments(const rt::Mesh& mesh, const rt::Mat4& mv, const rt::Mat4& proj, uint32_t w,
                                      uint32_t h, bool ortho) {
  std::vector<Segment> out;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    rt::Vec3 e[3];
    double g[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = mesh.triangles[3 * t + k];
      const auto& p = mesh.positions[i];
      const auto& n = mesh.normals[i];
      e[k] = rt::v3(rt::apply(mv, {p[0], p[1], p[2], 1}));
      const rt::Vec3 ne = rt::normalized(rt::v3(rt::apply(mv, {n[0], n[1], n[2], 0})));  // mv is rigid here
      const rt::Vec3 view = ortho ? rt::Vec3{0, 0, 1} : rt::normalized(rt::mul(e[k], -1));
      g[k] = rt::dot(ne, view);
    }
    std::vector<rt::Vec3> x;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      if ((g[i] >= 0) == (g[j] >= 0)) continue;
      const double s = g[i] / (g[i] - g[j]);
      x.push_back(rt::add(e[i], rt::mul(rt::sub(e[j], e[i]), s)));
    }
    if (x.size() == 2) out.push_back({project(proj, x[0], w, h), project(proj, x[1], w, h)});
  }
  return out;
}

TEST_F(SilhouetteMethods, SmoothSilhouetteOfACoarseSphereLiesOnTheZeroCrossings) {
  // An icosahedron subdivided once (80 triangles) with radial normals, seen
  // in perspective from a known eye: its smooth silhouette is a polygon of
  // segments inside triangles, not along the mesh's edges.
  const rt::Mesh mesh = rt::icosphere(1, 1.0);
  const rt::Mat4 mv = rt::translate(0.3, -0.2, -3.5) * rt::rotate(17, 1, 2, 3);
  rt::StreamBuilder b(rt::perspectiveView(0.1, 100.0, 60.0));
  b.add(mesh, mv);
  const uint32_t w = 320, h = 240;
  const vk::Pixels px = draw(b.stream, styleFile("smooth-only", kSmoothOnly), w, h);
  const auto expected = expectedSegments(mesh, mv, b.view.projection, w, h, false);
  ASSERT_GE(expected.size(), 8u);
  const auto dark = darkPixels(px);
  ASSERT_GT(dark.size(), 100u);
  // Every drawn pixel within a pixel of an expected segment...
  size_t far = 0;
  for (const P2& d : dark) {
    double best = INFINITY;
    for (const Segment& s : expected) best = std::min(best, distanceToSegment(d, s));
    far += best > 1.0;
  }
  EXPECT_EQ(far, 0u) << "of " << dark.size() << " drawn pixels";
  // ...and every expected segment drawn (samples along it near a drawn pixel).
  size_t missed = 0, samples = 0;
  for (const Segment& s : expected)
    for (int k = 0; k <= 10; ++k, ++samples) {
      const double t = k / 10.0;
      missed += !darkNear(dark, {s.a[0] + t * (s.b[0] - s.a[0]), s.a[1] + t * (s.b[1] - s.a[1])}, 1.0);
    }
  EXPECT_EQ(missed, 0u) << "of " << samples << " samples along the expected segments";
  // And near the exact sphere's silhouette: the ray through a drawn pixel
  // makes the angle asin(r / d) with the direction to the centre, within
  // what the coarse mesh (inside the sphere by up to ~5% of r) moves it.
  const rt::Vec3 c = {0.3, -0.2, -3.5};
  const double cone = std::asin(1.0 / rt::norm(c));
  const auto& P = b.view.projection;
  for (const P2& p : dark) {
    const rt::Vec3 ray = {(2 * p[0] / w - 1) / P[0], (2 * p[1] / h - 1) / P[5], -1};
    const double angle = rt::angleBetween(ray, c);
    ASSERT_NEAR(angle, cone, 0.03) << p[0] << "," << p[1];
  }
}

// One triangle with chosen vertex normals under an orthographic view, so
// g = n.z exactly at each vertex.
rs::Stream oneTriangle(const std::array<std::array<float, 3>, 3>& normals, bool degenerate = false) {
  rt::Mesh m;
  m.addPosition(-2, -2, 0);
  m.addPosition(2, -2, 0);
  if (degenerate) m.addPosition(0, -2, 0);
  else m.addPosition(0, 2, 0);
  for (const auto& n : normals) m.normals.push_back(n);
  m.triangles = {0, 1, 2};
  rt::StreamBuilder b(rt::orthoView(3.0));
  b.add(m, rt::translate(0, 0, -5));
  return b.stream;
}

// Window pixels of the triangle's object-space point (x, y) under orthoView(3) at w x h = 320 x 240.
P2 orthoPixel(double x, double y) { return {(x / 4.0 * 0.5 + 0.5) * 320, (y / 3.0 * 0.5 + 0.5) * 240}; }

TEST_F(SilhouetteMethods, SmoothSilhouetteCornerCases) {
  const std::string style = styleFile("smooth-only", kSmoothOnly);
  const std::array<float, 3> zero_g = {1, 0, 0}, front = {0, 0, 1}, back = {0, 0, -1};
  {
    // g = (0, 1, -1): vertex 0 counts as front; crossings at the middle of
    // edge 1-2 and at vertex 0 (t = 1 on edge 2-0).
    const auto dark = darkPixels(draw(oneTriangle({zero_g, front, back}), style, 320, 240));
    ASSERT_GT(dark.size(), 50u);
    const Segment s{orthoPixel(1, 0), orthoPixel(-2, -2)};
    for (const P2& d : dark) ASSERT_LE(distanceToSegment(d, s), 1.0) << d[0] << "," << d[1];
    EXPECT_TRUE(darkNear(dark, s.a, 1.0));
    EXPECT_TRUE(darkNear(dark, s.b, 1.0));
  }
  {
    // g = (0, 0, -1): the segment runs along edge 0-1, once.
    const auto dark = darkPixels(draw(oneTriangle({zero_g, zero_g, back}), style, 320, 240));
    const Segment s{orthoPixel(-2, -2), orthoPixel(2, -2)};
    ASSERT_GT(dark.size(), 50u);
    for (const P2& d : dark) ASSERT_LE(distanceToSegment(d, s), 1.0) << d[0] << "," << d[1];
  }
  // All of one sign, all zero (front) and a degenerate triangle: nothing.
  EXPECT_TRUE(darkPixels(draw(oneTriangle({front, front, front}), style, 320, 240)).empty());
  EXPECT_TRUE(darkPixels(draw(oneTriangle({back, back, back}), style, 320, 240)).empty());
  EXPECT_TRUE(darkPixels(draw(oneTriangle({zero_g, zero_g, zero_g}), style, 320, 240)).empty());
  EXPECT_TRUE(darkPixels(draw(oneTriangle({zero_g, front, back}, true), style, 320, 240)).empty());
}

TEST_F(SilhouetteMethods, ImageSpaceEdgesOnACubeAtItsOutlineAndCreasesOnly) {
  // The cube with one normal per face, three faces visible.
  rt::StreamBuilder b(rt::perspectiveView(0.1, 100.0, 60.0));
  const rt::Mat4 mv = rt::genericView(6.0);
  b.add(rt::coloredCube(), mv);
  const uint32_t w = 320, h = 240;
  const std::string style = (kSource / "bench/styles/silhouette-image.toml").string();
  for (uint32_t msaa : {1u, 4u}) {
    SCOPED_TRACE("msaa " + std::to_string(msaa));
    const auto dark = darkPixels(draw(b.stream, style, w, h, msaa));
    ASSERT_GT(dark.size(), 100u);
    // The cube's corners, which faces look at the eye, and its 12 edges.
    static const int kCorner[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                      {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
    rt::Vec3 eye[8];
    P2 px[8];
    for (int i = 0; i < 8; ++i) {
      eye[i] = rt::v3(rt::apply(mv, {double(kCorner[i][0]), double(kCorner[i][1]), double(kCorner[i][2]), 1}));
      px[i] = project(b.view.projection, eye[i], w, h);
    }
    auto faces_eye = [&](int axis, int sign) {
      // The face's centre and normal in eye space; front when it faces the eye.
      rt::Vec4 c{0, 0, 0, 1}, n{0, 0, 0, 0};
      c[size_t(axis)] = sign;
      n[size_t(axis)] = sign;
      const rt::Vec3 ce = rt::v3(rt::apply(mv, c)), ne = rt::v3(rt::apply(mv, n));
      return rt::dot(ne, rt::mul(ce, -1)) > 0;
    };
    size_t outline = 0, creases = 0;
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j) {
        int differ = -1, count = 0;
        for (int a = 0; a < 3; ++a)
          if (kCorner[i][a] != kCorner[j][a]) { differ = a; ++count; }
        if (count != 1) continue;
        // The two faces of edge i-j: the other two axes at the corners' signs.
        int f = 0;
        bool front[2];
        for (int a = 0; a < 3; ++a)
          if (a != differ) front[f++] = faces_eye(a, kCorner[i][a]);
        if (!front[0] && !front[1]) continue;  // hidden
        const bool silhouette = front[0] != front[1];
        (silhouette ? outline : creases) += 1;
        // Samples along the edge away from its ends: an edge pixel within 2 px.
        for (int k = 1; k < 10; ++k) {
          const double t = k / 10.0;
          const P2 p{px[i][0] + t * (px[j][0] - px[i][0]), px[i][1] + t * (px[j][1] - px[i][1])};
          EXPECT_TRUE(darkNear(dark, p, 2.0)) << (silhouette ? "outline" : "crease") << " edge " << i << "-" << j
                                              << " at t = " << t;
        }
      }
    EXPECT_EQ(outline, 6u);
    EXPECT_EQ(creases, 3u);
    // Inside the visible faces, away from their edges: no edge pixel. The
    // face's centre point and points halfway to its corners.
    for (int axis = 0; axis < 3; ++axis)
      for (int sign : {-1, 1}) {
        if (!faces_eye(axis, sign)) continue;
        std::vector<int> corners;
        for (int i = 0; i < 8; ++i)
          if (kCorner[i][axis] == sign) corners.push_back(i);
        P2 centre{0, 0};
        for (int i : corners) centre = {centre[0] + px[i][0] / 4, centre[1] + px[i][1] / 4};
        EXPECT_FALSE(darkNear(dark, centre, 6.0)) << "face " << axis << (sign > 0 ? "+" : "-");
        for (int i : corners)
          EXPECT_FALSE(darkNear(dark, {0.5 * (centre[0] + px[i][0]), 0.5 * (centre[1] + px[i][1])}, 3.0))
              << "face " << axis << (sign > 0 ? "+" : "-");
      }
    // Nothing far from the cube (the background).
    EXPECT_FALSE(darkNear(dark, {10, 10}, 8.0));
  }
}

// ---------------------------------------------------------------------------
// The loader.

std::string loadError(const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("restyle-silhouette-loader-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "s.toml";
  std::ofstream(p) << text;
  st::Style s;
  st::LoadError e;
  const bool ok = st::loadStyle(p.string(), {(kSource / "shaders").string()}, s, e);
  fs::remove_all(dir);
  if (ok) return "";
  return (e.line ? std::to_string(e.line) + ": " : "") + e.message;
}

const std::string kHead = "name = \"t\"\ndescription = \"d\"\n";

TEST(SilhouetteMethodsLoader, SmoothSilhouettesDefaultTheirStagesAndNeedSmoothNormals) {
  const fs::path dir = fs::temp_directory_path() / ("restyle-silhouette-loader-ok-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / "s.toml";
  std::ofstream(p) << kHead + "[[pass]]\nname = \"s\"\nsilhouettes = \"smooth\"\nfragment = \"ink_line.frag\"\n";
  st::Style s;
  st::LoadError e;
  ASSERT_TRUE(st::loadStyle(p.string(), {(kSource / "shaders").string()}, s, e)) << e.str();
  fs::remove_all(dir);
  ASSERT_EQ(s.passes.size(), 1u);
  EXPECT_TRUE(s.passes[0].smooth_silhouettes);
  EXPECT_EQ(fs::path(s.passes[0].vertex).filename(), "smooth_silhouette.vert");
  EXPECT_EQ(fs::path(s.passes[0].geometry).filename(), "smooth_silhouette.geom");
  EXPECT_TRUE(s.needs & rs::kNeedSmoothNormals);
  EXPECT_FALSE(s.needs & rs::kNeedEdges);
  EXPECT_FALSE(s.usesGBuffer());
}

TEST(SilhouetteMethodsLoader, GBufferStyleLoads) {
  st::Style s;
  st::LoadError e;
  ASSERT_TRUE(st::loadStyle((kSource / "bench/styles/silhouette-image.toml").string(), {(kSource / "shaders").string()},
                            s, e))
      << e.str();
  EXPECT_TRUE(s.usesGBuffer());
  EXPECT_TRUE(s.passes[0].target_gbuffer);
  EXPECT_FALSE(s.passes[1].target_gbuffer);
  EXPECT_FALSE(s.needs & rs::kNeedEdges);
}

TEST(SilhouetteMethodsLoader, NewKeysAreChecked) {
  const std::string pass = "[[pass]]\nname = \"p\"\n";
  EXPECT_EQ(loadError(kHead + pass + "source = \"edges\"\nedges = \"all\"\nvertex = \"edge.vert\"\n"
                                     "fragment = \"ink_line.frag\"\nsilhouettes = \"smooth\"\n"),
            "9: 'silhouettes' in [[pass]] 'p' is only allowed with source = \"triangles\" (this pass has source = "
            "\"edges\")");
  EXPECT_EQ(loadError(kHead + pass + "source = \"fullscreen\"\nfragment = \"image_edges.frag\"\ntarget = \"gbuffer\"\n"),
            "7: 'target' in [[pass]] 'p' is only allowed with source = \"triangles\" (this pass has source = "
            "\"fullscreen\")");
  const std::string bad_value = loadError(kHead + pass + "silhouettes = \"rough\"\nfragment = \"ink_line.frag\"\n");
  EXPECT_EQ(bad_value.rfind("5: ", 0), 0u) << bad_value;
  EXPECT_NE(bad_value.find("smooth"), std::string::npos) << bad_value;
  const std::string bad_target = loadError(kHead + pass + "target = \"screen\"\nvertex = \"mesh.vert\"\n"
                                                          "fragment = \"gbuffer.frag\"\n");
  EXPECT_EQ(bad_target.rfind("5: ", 0), 0u) << bad_target;
  EXPECT_NE(bad_target.find("gbuffer"), std::string::npos) << bad_target;
  EXPECT_EQ(loadError(kHead + pass + "target = \"gbuffer\"\nvertex = \"mesh.vert\"\nfragment = \"gbuffer.frag\"\n"
                                     "blend = \"alpha\"\n"),
            "8: 'blend' in [[pass]] 'p' must be \"none\" with target = \"gbuffer\"");
  EXPECT_EQ(loadError(kHead + pass + "silhouettes = \"smooth\"\ntarget = \"gbuffer\"\nfragment = \"ink_line.frag\"\n"),
            "6: 'target' in [[pass]] 'p' cannot be \"gbuffer\" with silhouettes = \"smooth\" (the G-buffer holds "
            "surfaces, not lines)");
  EXPECT_EQ(loadError(kHead + pass + "silhouettes = true\nfragment = \"ink_line.frag\"\n").rfind("5: ", 0), 0u);
  // A triangle pass without smooth silhouettes still needs its vertex shader.
  EXPECT_NE(loadError(kHead + pass + "silhouettes = \"none\"\nfragment = \"ink_line.frag\"\n").find("vertex"),
            std::string::npos);
}

}  // namespace
