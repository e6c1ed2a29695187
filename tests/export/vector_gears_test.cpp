// The SVG of glxgears (tests/golden/scenes/gears.rsf) in blueprint, read
// back by an independent renderer (rsvg-convert; cairo's own image surface
// from the same drawing when rsvg-convert is missing), against the raster
// image the Vulkan renderer draws of the same frame in the same style.
//
// The comparison is on line pixels (the feature and dimension lines are
// light on the blue sheet; the grid and the sheet are not): the share of
// the raster's line pixels within 2 px of a line pixel of the rasterized
// SVG, and the other way round, must both pass 90%. Two pixels: the
// raster's lines are screen-space quads with their own anti-aliasing and
// depth offsets, the SVG's are cairo strokes cut at a CPU depth buffer, so
// both place a line's centre within a pixel of the other but its ends and
// widths may differ by a pixel or so. A line missing or shown through a
// surface in one of them costs far more than 10% (the gears' hidden rims
// and teeth alone are a third of their edges).
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "export/vector.h"
#include "scene/rsf.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
namespace ex = restyle::exporter;
namespace vk = restyle::vk;

namespace {

// As in tests/vk/render_test.cpp: keep lavapipe loaded for LeakSanitizer.
[[maybe_unused]] void* const kKeepDriver = ::dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);

// A light pixel on the blueprint's blue: a line. The sheet's red is 0.1
// (0.11 with the grain, 0.18 on a grid line); the lines' is above 0.6.
std::vector<uint8_t> lineMask(const vk::Pixels& p) {
  std::vector<uint8_t> m(size_t(p.width) * p.height);
  for (size_t i = 0; i < m.size(); ++i) m[i] = p.rgba[4 * i] > 90;
  return m;
}

// Share of the set pixels of a that have a set pixel of b within r pixels.
double nearShare(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, uint32_t w, uint32_t h, int r) {
  size_t set = 0, near = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      if (!a[size_t(y) * w + x]) continue;
      ++set;
      bool found = false;
      for (int dy = -r; dy <= r && !found; ++dy)
        for (int dx = -r; dx <= r && !found; ++dx) {
          const int xx = int(x) + dx, yy = int(y) + dy;
          if (xx < 0 || yy < 0 || xx >= int(w) || yy >= int(h) || dx * dx + dy * dy > r * r) continue;
          found = b[size_t(yy) * w + size_t(xx)] != 0;
        }
      near += found;
    }
  return set ? double(near) / double(set) : 0.0;
}

}  // namespace

TEST(VectorGears, BlueprintSvgMatchesTheRasterImage) {
  std::vector<restyle::scene::Stream> frames;
  std::string error;
  ASSERT_TRUE(restyle::scene::loadCapture(std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/gears.rsf", frames, error))
      << error;
  ASSERT_FALSE(frames.empty());
  const restyle::scene::Stream& s = frames[0];

  vk::RestylerOptions ro;
  ro.device.validate = true;
  auto r = vk::Restyler::create(ro);
  ASSERT_TRUE(r) << r.error().str();
  vk::Restyler& restyler = **r;
  ASSERT_TRUE(restyler.setStyle("blueprint", error)) << error;
  vk::Pixels raster;
  vk::RenderSettings settings;
  auto st = restyler.render(s, settings, raster);
  ASSERT_TRUE(st) << st.error().str();
  EXPECT_EQ(restyler.context().validationMessages(), 0u) << restyler.context().lastValidationMessage();

  const fs::path dir = fs::path(RESTYLE_BINARY_DIR) / "vector-test-out";
  fs::create_directories(dir);
  const fs::path svg = dir / "gears-blueprint.svg", png = dir / "gears-blueprint-svg.png";
  fs::remove(png);
  ex::VectorStats stats;
  ASSERT_TRUE(ex::exportVector(s, *restyler.style(), {}, 60.0, svg, ex::Format::Svg, stats, error)) << error;
  EXPECT_GT(stats.segments, 100u);
  const bool rsvg = std::system("command -v rsvg-convert >/dev/null") == 0;
  if (rsvg) {
    ASSERT_EQ(std::system(("rsvg-convert -o " + png.string() + " " + svg.string()).c_str()), 0);
  } else {
    // The same drawing through cairo's image surface: checks the geometry,
    // not the SVG.
    ASSERT_TRUE(ex::exportVector(s, *restyler.style(), {}, 60.0, png, ex::Format::Unknown, stats, error)) << error;
  }
  vk::Pixels vector;
  ASSERT_TRUE(vk::readPng(png, vector, error)) << error;
  ASSERT_EQ(vector.width, raster.width);
  ASSERT_EQ(vector.height, raster.height);
  const auto a = lineMask(raster), b = lineMask(vector);
  const double raster_in_vector = nearShare(a, b, raster.width, raster.height, 2);
  const double vector_in_raster = nearShare(b, a, raster.width, raster.height, 2);
  std::printf("line pixels: raster %zu, vector %zu; raster near vector %.3f, vector near raster %.3f\n",
              size_t(std::count(a.begin(), a.end(), 1)), size_t(std::count(b.begin(), b.end(), 1)), raster_in_vector,
              vector_in_raster);
  EXPECT_GT(raster_in_vector, 0.9);
  EXPECT_GT(vector_in_raster, 0.9);
  // Both pictures stay for a look (docs/vector-art.md shows them).
  EXPECT_TRUE(vk::writePng((dir / "gears-blueprint-raster.png").string(), raster, error)) << error;
}
