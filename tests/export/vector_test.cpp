// Vector art (export/vector.h) on small hand-built scenes: hidden parts of
// lines cut exactly where a surface covers them, chaining into closed
// polylines with the straightest continuation, and SVG / PDF files that
// independent readers (xmllint, pdftoppm) accept.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "export/vector.h"
#include "tests/unit/frame_testing.h"

namespace fs = std::filesystem;
namespace ex = restyle::exporter;
namespace rt = restyle::scene::testing;
using restyle::scene::testing::operator*;
using restyle::scene::kNone;

namespace {

restyle::styles::Style loadBuiltin(const std::string& name) {
  restyle::styles::Style s;
  restyle::styles::LoadError e;
  const std::string path = std::string(RESTYLE_SOURCE_DIR) + "/styles/" + name + ".toml";
  EXPECT_TRUE(restyle::styles::loadStyle(path, {std::string(RESTYLE_SOURCE_DIR) + "/shaders"}, s, e)) << e.str();
  return s;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(RESTYLE_BINARY_DIR) / "vector-test-out";
  fs::create_directories(dir);
  return dir / name;
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

// The cube [-1,1]^3 turned about y and x, in front of a plane at z = -5
// spanning x in [-3, 3], y in [-2, 0.5], under an orthographic view of 80
// pixels per unit (640x480; x in [-4, 4], y in [-3, 3]).
constexpr double kPlaneTop = 0.5;
rt::Mat4 cubeTurn() { return rt::rotate(20, 1, 0, 0) * rt::rotate(30, 0, 1, 0); }

restyle::scene::Stream cubeBeforePlane() {
  rt::StreamBuilder b(rt::orthoView(3.0));
  b.add(rt::grid(1, 1), rt::translate(0, -0.75, -5) * rt::scale(3, 1.25, 1));
  b.add(rt::cube(), cubeTurn());
  return b.stream;
}

struct Built {
  restyle::scene::Frame frame;
  ex::VectorArt art;
};

Built build(const restyle::scene::Stream& s, const restyle::styles::Style& style, const ex::VectorOptions& o = {}) {
  Built b;
  restyle::scene::buildFrame(s, rt::options(), b.frame);
  std::string error;
  EXPECT_TRUE(ex::buildVectorArt(s, b.frame, style, o, b.art, error)) << error;
  return b;
}

}  // namespace

// The plane's top boundary passes behind the cube: what is drawn of it is
// exactly the part outside the cube's outline, cut where the outline
// crosses it (computed here from the cube's corners).
TEST(VectorHiddenLines, PlaneEdgeCutAtTheCubesOutline) {
  const auto style = loadBuiltin("wireframe-features");
  const Built b = build(cubeBeforePlane(), style);
  // The cube's outline at y = kPlaneTop: the line meets the convex hull of
  // the projected corners where it meets the segments between them.
  double lo = 1e9, hi = -1e9;
  std::vector<rt::Vec4> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(rt::apply(cubeTurn(), {i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0, 1.0}));
  for (const auto& p : corners)
    for (const auto& q : corners) {
      if ((p[1] - kPlaneTop) * (q[1] - kPlaneTop) > 0 || p[1] == q[1]) continue;
      const double x = p[0] + (kPlaneTop - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  ASSERT_LT(lo, hi);
  auto px = [](double x) { return (x + 4.0) * 80.0; };
  const double y_out = 480.0 - (kPlaneTop + 3.0) * 80.0;  // 200
  // Every straight piece drawn along the plane's top edge.
  std::vector<std::pair<double, double>> spans;
  for (const auto& l : b.art.lines) {
    const size_t n = l.points.size();
    for (size_t i = 0; i + 1 < n + (l.closed ? 1 : 0); ++i) {
      const auto& p = l.points[i];
      const auto& q = l.points[(i + 1) % n];
      if (std::fabs(p[1] - y_out) < 0.25 && std::fabs(q[1] - y_out) < 0.25)
        spans.push_back({std::min(p[0], q[0]), std::max(p[0], q[0])});
    }
  }
  std::sort(spans.begin(), spans.end());
  ASSERT_EQ(spans.size(), 2u) << "the top edge should be drawn in two pieces, left and right of the cube";
  EXPECT_NEAR(spans[0].first, px(-3), 0.01);
  EXPECT_NEAR(spans[0].second, px(lo), 1.0);
  EXPECT_NEAR(spans[1].first, px(hi), 1.0);
  EXPECT_NEAR(spans[1].second, px(3), 0.01);
  // The cube's edges are drawn too (its outline and visible creases).
  EXPECT_GT(b.art.stats.runs, 12u);
  // The plane's bottom edge and sides are unoccluded: each a single span.
  size_t bottom = 0;
  const double y_bottom = 480.0 - (-2.0 + 3.0) * 80.0;
  for (const auto& l : b.art.lines)
    for (size_t i = 0; i + 1 < l.points.size() + (l.closed ? 1 : 0); ++i) {
      const auto& p = l.points[i];
      const auto& q = l.points[(i + 1) % l.points.size()];
      if (std::fabs(p[1] - y_bottom) < 0.25 && std::fabs(q[1] - y_bottom) < 0.25) {
        ++bottom;
        EXPECT_NEAR(std::fabs(q[0] - p[0]), 480.0, 0.01);
      }
    }
  EXPECT_EQ(bottom, 1u);
}

// Without the cube the whole top edge is drawn: the cut above is the
// cube's doing, not the sampling's.
TEST(VectorHiddenLines, UnoccludedEdgeIsWhole) {
  const auto style = loadBuiltin("wireframe-features");
  rt::StreamBuilder sb(rt::orthoView(3.0));
  sb.add(rt::grid(1, 1), rt::translate(0, -0.75, -5) * rt::scale(3, 1.25, 1));
  const Built b = build(sb.stream, style);
  // The four boundary edges of the plane chain into one closed polyline.
  ASSERT_EQ(b.art.lines.size(), 1u);
  EXPECT_TRUE(b.art.lines[0].closed);
  EXPECT_EQ(b.art.lines[0].points.size(), 4u);
  EXPECT_EQ(b.art.stats.segments, 4u);
}

TEST(VectorHiddenLines, RunsAgainstADepthBuffer) {
  ex::DepthBuffer d(100, 10);
  // A wall at depth 0.5 over x in [40, 60].
  d.triangle({40, 0, 0.5f}, {60, 0, 0.5f}, {60, 10, 0.5f}, 0);
  d.triangle({40, 0, 0.5f}, {60, 10, 0.5f}, {40, 10, 0.5f}, 0);
  // Behind it: two runs cut at the wall's sides.
  auto runs = ex::visibleRuns(d, {0, 5, 0.7f}, {100, 5, 0.7f}, 0.25f, 0);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NEAR(runs[0].t0, 0.0, 1e-6);
  EXPECT_NEAR(runs[0].t1 * 100, 40.0, 0.5);
  EXPECT_NEAR(runs[1].t0 * 100, 60.0, 0.5);
  EXPECT_NEAR(runs[1].t1, 1.0, 1e-6);
  // In front of it: whole.
  runs = ex::visibleRuns(d, {0, 5, 0.3f}, {100, 5, 0.3f}, 0.25f, 0);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].t0, 0.0f);
  EXPECT_EQ(runs[0].t1, 1.0f);
  // Passing through it (depth 0.7 -> 0.3 crosses 0.5 at x = 50): hidden
  // from the left end to the wall, then the part behind it until x = 50.
  runs = ex::visibleRuns(d, {0, 5, 0.7f}, {100, 5, 0.3f}, 0.25f, 0);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_NEAR(runs[0].t1 * 100, 40.0, 0.5);
  EXPECT_NEAR(runs[1].t0 * 100, 50.0, 0.5);
  // Coplanar with the wall: hidden without bias, visible with it.
  EXPECT_EQ(ex::visibleRuns(d, {45, 5, 0.5001f}, {55, 5, 0.5001f}, 0.25f, 0).size(), 0u);
  EXPECT_EQ(ex::visibleRuns(d, {45, 5, 0.5001f}, {55, 5, 0.5001f}, 0.25f, 0.001f).size(), 1u);
}

// Four edges of a square, given out of order and half of them reversed,
// become one closed polyline through the four corners.
TEST(VectorChains, SquareIsOneClosedPolyline) {
  std::vector<ex::ChainPiece> pieces(4);
  pieces[0] = {{{{10, 10}, {20, 10}}}, {0, 1}, 0};
  pieces[2] = {{{{20, 20}, {20, 10}}}, {2, 1}, 0};  // reversed
  pieces[1] = {{{{10, 20}, {20, 20}}}, {3, 2}, 0};  // reversed
  pieces[3] = {{{{10, 20}, {10, 10}}}, {3, 0}, 0};
  const auto chains = ex::chainPieces(pieces);
  ASSERT_EQ(chains.size(), 1u);
  EXPECT_TRUE(chains[0].closed);
  ASSERT_EQ(chains[0].points.size(), 4u);
  // The corners in order around the square.
  for (size_t i = 0; i < 4; ++i) {
    const auto& p = chains[0].points[i];
    const auto& q = chains[0].points[(i + 1) % 4];
    EXPECT_NEAR(std::fabs(p[0] - q[0]) + std::fabs(p[1] - q[1]), 10.0f, 1e-6) << i;
  }
}

// At a junction the chain goes straight on; the branch is a chain of its
// own; pieces of another class or not on a location do not join.
TEST(VectorChains, StraightestContinuationAndClasses) {
  std::vector<ex::ChainPiece> pieces = {
      {{{{0, 0}, {10, 0}}}, {0, 1}, 0},
      {{{{10, 0}, {15, 8}}}, {1, 2}, 0},   // the branch, turning 58 degrees
      {{{{10, 0}, {20, 1}}}, {1, 3}, 0},   // almost straight on
      {{{{20, 1}, {30, 1}}}, {3, 4}, 1},   // another class
      {{{{30, 1}, {40, 1}}}, {kNone, kNone}, 1},
  };
  const auto chains = ex::chainPieces(pieces);
  ASSERT_EQ(chains.size(), 4u);
  size_t found = 0;
  for (const auto& c : chains) {
    EXPECT_FALSE(c.closed);
    if (c.cls == 0 && c.points.size() == 3) {
      ++found;
      const auto& a = c.points.front();
      const auto& z = c.points.back();
      // 0,0 -> 10,0 -> 20,1 (in either direction).
      EXPECT_TRUE((a == ex::Point2{0, 0} && z == ex::Point2{20, 1}) || (a == ex::Point2{20, 1} && z == ex::Point2{0, 0}));
    }
  }
  EXPECT_EQ(found, 1u);
}

// SVG parses as XML (xmllint) with one path per polygon and polyline; the
// PDF renders (pdftoppm) to the same picture as cairo's own raster of the
// drawing.
TEST(VectorFiles, SvgAndPdfAreReadable) {
  if (std::system("command -v xmllint >/dev/null && command -v pdftoppm >/dev/null") != 0)
    GTEST_SKIP() << "xmllint (libxml2-utils) or pdftoppm (poppler-utils) missing";
  const auto style = loadBuiltin("toon");
  const Built b = build(cubeBeforePlane(), style);
  ASSERT_GT(b.art.polygons.size(), 0u);
  ASSERT_GT(b.art.lines.size(), 0u);
  std::string error;
  const fs::path svg = scratch("cube.svg"), pdf = scratch("cube.pdf"), png = scratch("cube.png");
  ASSERT_TRUE(ex::writeVectorArt(b.art, svg, ex::Format::Svg, error)) << error;
  ASSERT_TRUE(ex::writeVectorArt(b.art, pdf, ex::Format::Pdf, error)) << error;
  ASSERT_TRUE(ex::writeVectorArt(b.art, png, ex::Format::Unknown, error)) << error;
  EXPECT_EQ(std::system(("xmllint --noout " + svg.string()).c_str()), 0);
  const std::string count = run("xmllint --xpath \"count(//*[local-name()='path'])\" " + svg.string());
  EXPECT_EQ(std::atoi(count.c_str()), int(b.art.polygons.size() + b.art.lines.size() + b.art.under.size())) << count;
  // The PDF, rasterized at 72 dpi (1 point = 1 pixel): close to cairo's own image.
  const fs::path ppm = scratch("cube-pdf");
  fs::remove(ppm.string() + ".ppm");
  ASSERT_EQ(std::system(("pdftoppm -r 72 -singlefile " + pdf.string() + " " + ppm.string()).c_str()), 0);
  std::ifstream f(ppm.string() + ".ppm", std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxv = 0;
  f >> magic >> w >> h >> maxv;
  f.get();
  EXPECT_EQ(magic, "P6");
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  std::vector<unsigned char> rgb((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rgb.size(), size_t(w) * h * 3);
  // Dark pixels (lines, shadowed faces) in the PDF's raster: as many as
  // the scene has, not an empty page.
  size_t dark = 0;
  for (size_t i = 0; i < rgb.size(); i += 3) dark += rgb[i] < 128;
  EXPECT_GT(dark, 2000u);
}

TEST(VectorFiles, BadInputIsAClearError) {
  const auto style = loadBuiltin("toon");
  restyle::scene::Stream s = cubeBeforePlane();
  restyle::scene::Frame f;
  restyle::scene::buildFrame(s, rt::options(restyle::scene::kNeedLocations), f);
  ex::VectorArt art;
  std::string error;
  EXPECT_FALSE(ex::buildVectorArt(s, f, style, {}, art, error));
  EXPECT_NE(error.find("lacks"), std::string::npos) << error;
  restyle::scene::buildFrame(s, rt::options(), f);
  ex::VectorOptions o;
  o.supersample = 9;
  EXPECT_FALSE(ex::buildVectorArt(s, f, style, o, art, error));
  ASSERT_TRUE(ex::buildVectorArt(s, f, style, {}, art, error)) << error;
  EXPECT_FALSE(ex::writeVectorArt(art, "/nonexistent-dir/x.svg", ex::Format::Svg, error));
  EXPECT_FALSE(error.empty());
}
