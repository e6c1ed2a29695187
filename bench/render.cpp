// Rendering with the built-in styles (issue 4, "Must show"): the time per
// frame of Restyler::render (build + buffers + upload + draw + readback) for
// every built-in style, and the passthrough error against the program's own
// image.
//
// Frames, sizes and styles, all measured in one run:
//
//   demo 640x480    tests/golden/scenes/demo.rsf (the demo's third frame, 3.4k
//                   triangles, 50 lines) at its own size
//   demo 1280x720   the same frame drawn at 1280x720
//   100k 1280x720   a hand-built frame of about 100k triangles: a lit torus
//                   of 94k triangles with per-vertex colours and normals,
//                   a sphere, a cube, a ring and a grid of unlit lines, the
//                   demo's two lights, colour material, perspective; all
//                   immediate mode
//   capture         the demo run now under `restyle capture`: its own PNG
//                   and its captured frame, drawn with passthrough at MSAA 1
//                   and 4 (the passthrough error; the times of those two)
//
// The timed frames alternate between the frame as it is and the same frame
// with every modelview turned 0.5 degrees about the view axis, so the
// matrices change every frame as in an animated program (an identical
// Stream every frame would let the scene builder keep its whole last Frame;
// --static measures that case).
//
// Every (frame, size, style) gets its own Restyler, so each one is in its
// steady state (its scene cache, ring buffers, target and pipelines stay
// warm, as in a program's frame loop where the style does not change). After
// --warmup frames each, --reps repetitions are run; in each, every frame
// size and every style draws one frame, the styles in a rotated order, so
// machine noise hits all alike. Times are best / median over the
// repetitions; ratios are of medians, to passthrough on the same frame and
// size.
//
// Checks (the exit status is 1 when one fails; the tables still print):
// every render succeeds at the asked size, no image is blank (some pixels
// differ from the corner's), every repetition of a (frame, size, style) and
// pose gives the same pixels and edges drawn as the first of that pose, the
// scene steps computed stay the same and include the style's needs, and the
// demo's own image has the size of the render.
//
// Usage: restyle_bench_render [--reps N] [--warmup N] [--styles a,b,...]
//          [--scene FILE.rsf] [--static] [--no-capture] [--images DIR]
//          [--malloc tuned|default] [--fidelity-plot FILE.png]
// --fidelity-plot draws the passthrough error against the time per frame
// (PSNR, whole image and away from the program's lines, per MSAA) with
// gnuplot. --images DIR writes each one's last image (and the capture's own image and
// diffs) for looking at.
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/plot.h"
#include "scene/frame.h"
#include "scene/rsf.h"
#include "scene/stream.h"
#include "styles/style.h"
#include "tests/unit/frame_testing.h"
#include "tests/vk/image_compare.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
namespace vk = restyle::vk;
using rt::operator*;

namespace {

using Clock = std::chrono::steady_clock;

struct Times {
  std::vector<double> ms;
  double best() const { return ms.empty() ? NAN : *std::min_element(ms.begin(), ms.end()); }
  double median() const {
    if (ms.empty()) return NAN;
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    const size_t n = s.size();
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  }
};

std::string fmtNum(double v) {
  char b[32];
  if (!std::isfinite(v)) return "–";
  if (v >= 100) std::snprintf(b, sizeof b, "%.0f", v);
  else if (v >= 10) std::snprintf(b, sizeof b, "%.1f", v);
  else if (v >= 1) std::snprintf(b, sizeof b, "%.2f", v);
  else std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}
std::string fmtMs(const Times& t) { return fmtNum(t.best()) + " / " + fmtNum(t.median()); }
std::string fmtRatio(double r) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f×", r);
  return b;
}
std::string fmtCount(uint64_t n) {
  std::string s = std::to_string(n);
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
  return s;
}

uint64_t hashPixels(const vk::Pixels& p) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t c : p.rgba) h = (h ^ c) * 1099511628211ull;
  return h ^ (uint64_t(p.width) << 32 | p.height);
}

// Share of pixels that differ from the top-left one.
double nonBackground(const vk::Pixels& p) {
  if (p.rgba.size() < 4) return 0;
  const uint8_t* c = p.rgba.data();
  uint64_t n = 0;
  for (size_t i = 0; i < p.rgba.size(); i += 4) n += std::memcmp(p.rgba.data() + i, c, 4) != 0;
  return double(n) / double(p.rgba.size() / 4);
}

std::string stepsOf(uint32_t computed) {
  std::string s;
  for (uint32_t k = 0; k < rs::kNeedCount; ++k)
    if (computed & (1u << k)) s += (s.empty() ? "" : ", ") + std::string(rs::needName(k));
  return s;
}

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

fs::path selfDir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}

// ---------------------------------------------------------------------------
// The hand-built frame: ~100k triangles under perspective, lit like the demo.

rt::Mesh colored(rt::Mesh m, std::array<float, 4> c) {
  m.colors.assign(m.positions.size(), c);
  return m;
}

rs::Stream bigFrame(uint32_t width, uint32_t height) {
  rt::View view;
  {
    const double aspect = double(width) / height, n = 0.5, top = n * std::tan(0.5 * 40.0 * M_PI / 180.0);
    view.projection = rt::frustum(-top * aspect, top * aspect, -top, top, n, 60.0);
    view.viewport = {0, 0, int32_t(width), int32_t(height)};
  }
  rt::StreamBuilder b(view);
  rs::Stream& s = b.stream;
  s.cleared = true;
  s.clear_color = {0.12f, 0.13f, 0.16f, 1.0f};

  // The demo's lights (eye space) and material.
  rs::RenderState lit;
  lit.enables = rs::kEnableLighting | rs::kEnableColorMaterial | rs::kEnableDepthTest | rs::kEnableNormalize;
  lit.light_enables = 0x3;
  lit.lights[0].position = {-0.45f, 0.8f, 0.55f, 0.0f};
  lit.lights[0].diffuse = {1.00f, 0.95f, 0.85f, 1.0f};
  lit.lights[0].specular = {0.9f, 0.9f, 0.85f, 1.0f};
  lit.lights[1].position = {4.0f, 1.5f, 3.0f, 1.0f};
  lit.lights[1].diffuse = {0.42f, 0.50f, 0.64f, 1.0f};
  lit.lights[1].linear_attenuation = 0.05f;
  lit.light_model_ambient = {0.34f, 0.34f, 0.38f, 1.0f};
  lit.color_material_face = 0x0404;  // GL_FRONT
  lit.color_material_mode = 0x1602;  // GL_AMBIENT_AND_DIFFUSE
  lit.material[0].specular = {0.45f, 0.45f, 0.45f, 1.0f};
  lit.material[0].shininess = 40.0f;
  const uint32_t st_lit = b.state(lit);
  rs::RenderState unlit = lit;
  unlit.enables = rs::kEnableDepthTest;
  const uint32_t st_unlit = b.state(unlit);

  const rt::Mat4 camera = rt::translate(0.0, 0.3, -9.0) * rt::rotate(24.0, 1, 0, 0) * rt::rotate(-15.0, 0, 1, 0);

  // The torus: 240 x 196 cells, 94,080 triangles, coloured by angle.
  {
    rt::Mesh t = rt::torus(240, 196, 2.1, 0.75);
    t.colors.resize(t.positions.size());
    for (size_t i = 0; i < t.positions.size(); ++i) {
      const double a = std::atan2(double(t.positions[i][1]), double(t.positions[i][0]));
      t.colors[i] = {float(0.55 + 0.35 * std::cos(a)), float(0.35 + 0.25 * std::sin(a)), float(0.45 - 0.2 * std::cos(a)),
                     1.0f};
    }
    b.add(t, camera * rt::translate(-0.4, 0.2, 0.0) * rt::rotate(-70.0, 1, 0, 0) * rt::rotate(20.0, 0, 1, 0), {},
          st_lit);
  }
  // A sphere (5,120 triangles) in the middle of the ring, a cube and a thin ring.
  b.add(colored(rt::icosphere(4, 0.9), {0.30f, 0.62f, 0.85f, 1.0f}), camera * rt::translate(-0.4, 0.1, 0.0), {},
        st_lit);
  b.add(rt::coloredCube(), camera * rt::translate(3.4, -0.4, 1.2) * rt::rotate(30.0, 0, 1, 0) * rt::scale(0.6, 0.6, 0.6),
        {}, st_lit);
  b.add(colored(rt::torus(48, 12, 0.7, 0.12), {0.9f, 0.75f, 0.25f, 1.0f}),
        camera * rt::translate(-3.9, 0.5, 1.4) * rt::rotate(60.0, 0, 1, 0), {}, st_lit);
  // A ground grid of unlit lines.
  {
    rt::Mesh g;
    const double half = 6.0, step = 0.5;
    for (double t = -half; t <= half + 1e-9; t += step) {
      const uint32_t a = g.addPosition(t, 0, -half), c = g.addPosition(t, 0, half);
      const uint32_t d = g.addPosition(-half, 0, t), e = g.addPosition(half, 0, t);
      g.lines.insert(g.lines.end(), {a, c, d, e});
    }
    g.colors.assign(g.positions.size(), {0.45f, 0.48f, 0.55f, 1.0f});
    b.add(g, camera * rt::translate(0.0, -1.4, 0.0), {}, st_unlit);
  }
  return s;
}

// ---------------------------------------------------------------------------

// The same frame with every modelview turned by `degrees` about the view
// axis: the geometry unchanged, the matrices new.
rs::Stream turned(const rs::Stream& s, double degrees) {
  rs::Stream t = s;
  const rt::Mat4 r = rt::rotate(degrees, 0, 0, 1);
  for (rs::Transform& tr : t.transforms) tr.modelview = r * tr.modelview;
  return t;
}

struct Case {
  std::string label;  // "demo 640x480"
  // Frames alternate between the two (the same pointer twice: a static frame).
  std::array<const rs::Stream*, 2> streams;
  uint32_t width, height, msaa;
  bool passthrough_only;
};

struct Cell {
  std::string style;
  std::unique_ptr<vk::Restyler> r;
  Times total, build, buffers, upload, draw, readback;
  uint64_t drawn = 0;  // frames drawn so far; the parity picks the stream
  std::array<uint64_t, 2> edges{}, hash{};
  uint32_t computed = 0;
  double first_ms = 0, coverage = 0;
  bool mismatch = false, failed = false;
  vk::Pixels px;
};

int g_failures = 0;
std::vector<std::string> g_failure_lines;
void failCheck(const std::string& what) {
  ++g_failures;
  if (g_failure_lines.size() < 40) g_failure_lines.push_back(what);
  std::fprintf(stderr, "restyle_bench_render: check failed: %s\n", what.c_str());
}

// The error of `a` against `b` over the pixels where mask is 0.
restyle::testing::ImageDifference maskedDifference(const vk::Pixels& a, const vk::Pixels& b,
                                                   const std::vector<uint8_t>& mask) {
  vk::Pixels ma, mb;
  ma.width = mb.width = 1;
  for (size_t i = 0; i < mask.size(); ++i)
    if (!mask[i]) {
      ma.rgba.insert(ma.rgba.end(), a.rgba.begin() + 4 * i, a.rgba.begin() + 4 * i + 4);
      mb.rgba.insert(mb.rgba.end(), b.rgba.begin() + 4 * i, b.rgba.begin() + 4 * i + 4);
    }
  ma.height = mb.height = uint32_t(ma.rgba.size() / 4);
  return restyle::testing::compareImages(ma, mb, 8);
}

// Pixels within `radius` of one where drawing the program's lines changes
// passthrough's image (the frame drawn with and without its line batches).
std::vector<uint8_t> lineMask(const vk::Pixels& with, const vk::Pixels& without, int radius) {
  const int w = int(with.width), h = int(with.height);
  std::vector<uint8_t> m(size_t(w) * h, 0);
  if (with.rgba.size() != without.rgba.size()) return m;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (std::memcmp(with.rgba.data() + 4 * i, without.rgba.data() + 4 * i, 4) == 0) continue;
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < w && yy < h) m[size_t(yy) * w + xx] = 1;
        }
    }
  return m;
}

rs::Stream withoutLines(const rs::Stream& s) {
  rs::Stream t = s;
  t.batches.clear();
  for (const rs::Batch& b : s.batches)
    if (b.primitive != rs::Primitive::Lines) t.batches.push_back(b);
  return t;
}

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: restyle_bench_render [--reps N] [--warmup N] [--styles a,b,...] [--scene FILE.rsf]\n"
               "         [--static] [--no-capture] [--images DIR] [--malloc tuned|default]\n"
               "         [--fidelity-plot FILE.png]\n");
  std::exit(2);
}

bool renderOnce(Cell& c, const Case& k, vk::FrameTimes& ft, double& ms) {
  vk::RenderSettings rs;
  rs.width = k.width;
  rs.height = k.height;
  rs.msaa = k.msaa;
  rs.frame = c.drawn;
  const rs::Stream& stream = *k.streams[c.drawn % 2];
  ++c.drawn;
  const auto t0 = Clock::now();
  auto st = c.r->render(stream, rs, c.px, &ft);
  ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!st) {
    if (!c.failed) failCheck(k.label + " " + c.style + ": render failed: " + st.error().str());
    c.failed = true;
    return false;
  }
  if (c.px.width != k.width || c.px.height != k.height) {
    if (!c.failed)
      failCheck(k.label + " " + c.style + ": image is " + std::to_string(c.px.width) + "x" + std::to_string(c.px.height));
    c.failed = true;
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 9, warmup = 2;
  bool capture = true, tuned = true, still = false;
  std::string scene_path = std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/demo.rsf";
  std::string images, fidelity_plot;
  std::vector<std::string> styles = restyle::styles::builtinStyleNames();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--reps") reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--warmup") warmup = std::max(1, std::atoi(next().c_str()));
    else if (a == "--scene") scene_path = next();
    else if (a == "--no-capture") capture = false;
    else if (a == "--static") still = true;
    else if (a == "--images") images = next();
    else if (a == "--fidelity-plot") fidelity_plot = next();
    else if (a == "--malloc") {
      const std::string m = next();
      if (m != "tuned" && m != "default") usage();
      tuned = m == "tuned";
    } else if (a == "--styles") {
      styles.clear();
      const std::string l = next();
      size_t p = 0;
      while (p <= l.size()) {
        size_t q = l.find(',', p);
        if (q == std::string::npos) q = l.size();
        if (q > p) styles.push_back(l.substr(p, q - p));
        p = q + 1;
      }
    } else usage();
  }
  if (tuned) {
    // PLATFORM.md, "Performance facts": memory given back to the kernel is
    // faulted in again at ~10 µs a page, and lavapipe, llvmpipe and the
    // scene builder would fault thousands of pages every frame. Never trim
    // the heap (what GLIBC_TUNABLES=glibc.malloc.trim_threshold=4294967295
    // does), and serve large blocks from the heap too (setting the trim
    // threshold freezes the mmap threshold at 128 KiB; every large
    // temporary would then be a fresh mmap, faulted page by page).
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
    mallopt(M_MMAP_MAX, 0);
  }
  if (std::find(styles.begin(), styles.end(), "passthrough") == styles.end()) styles.insert(styles.begin(), "passthrough");
  if (!std::getenv("XDG_RUNTIME_DIR")) {
    // The Vulkan loader warns about Wayland without one (PLATFORM.md).
    static std::string dir = (fs::temp_directory_path() / ("restyle-bench-runtime-" + std::to_string(getpid()))).string();
    fs::create_directories(dir);
    setenv("XDG_RUNTIME_DIR", dir.c_str(), 1);
  }

  // The frames.
  std::vector<rs::Stream> frames;
  std::string error;
  if (!rs::loadCapture(scene_path, frames, error) || frames.empty()) {
    std::fprintf(stderr, "restyle_bench_render: %s: %s\n", scene_path.c_str(), error.c_str());
    return 2;
  }
  const rs::Stream demo = frames.back();
  const rs::Stream big = bigFrame(1280, 720);
  const double kTurn = 0.5;  // degrees
  const rs::Stream demo_b = still ? demo : turned(demo, kTurn);
  const rs::Stream big_b = still ? big : turned(big, kTurn);
  auto stats = [](const rs::Stream& s) { return rs::statsOf(s); };
  const rs::StreamStats demo_stats = stats(demo), big_stats = stats(big);
  const auto demo_window = vk::Renderer::windowSize(demo);

  // The capture: the demo's own image and its frame.
  rs::Stream captured;
  vk::Pixels own;
  std::string capture_note;
  const fs::path cap_dir = fs::temp_directory_path() / ("restyle-bench-render-" + std::to_string(getpid()));
  std::string capture_cmd;
  if (capture) {
    fs::create_directories(cap_dir);
    const fs::path bin = selfDir();
    capture_cmd = "'" + (bin / "restyle").string() + "' capture -o '" + (cap_dir / "demo.rsf").string() +
                  "' --frames 1 --skip 2 --keep-running -- '" + (bin / "restyle-demo").string() +
                  "' --size 640x480 --frames 3 --out '" + (cap_dir / "demo.png").string() + "' >/dev/null 2>&1";
    const int rc = std::system(capture_cmd.c_str());
    std::vector<rs::Stream> cf;
    if (rc != 0) capture_note = "the capture command failed (status " + std::to_string(rc) + ")";
    else if (!rs::loadCapture((cap_dir / "demo.rsf").string(), cf, error) || cf.empty())
      capture_note = "could not load the capture: " + error;
    else if (!vk::readPng((cap_dir / "demo.png").string(), own, error))
      capture_note = "could not read the demo's image: " + error;
    else captured = cf.back();
    if (!capture_note.empty()) failCheck("passthrough error: " + capture_note);
  }
  const bool have_capture = capture && capture_note.empty();

  std::vector<Case> cases{
      {"demo 640x480", {&demo, &demo_b}, 640, 480, 1, false},
      {"demo 1280x720", {&demo, &demo_b}, 1280, 720, 1, false},
      {"100k 1280x720", {&big, &big_b}, 1280, 720, 1, false},
  };
  const size_t kTimed = cases.size();
  if (have_capture) {
    cases.push_back({"capture 640x480 MSAA 1", {&captured, &captured}, 640, 480, 1, true});
    cases.push_back({"capture 640x480 MSAA 4", {&captured, &captured}, 640, 480, 4, true});
  }

  // One Restyler per (case, style).
  std::vector<std::vector<Cell>> cells(cases.size());
  std::string device;
  const auto t_setup = Clock::now();
  for (size_t k = 0; k < cases.size(); ++k)
    for (const std::string& name : styles) {
      if (cases[k].passthrough_only && name != "passthrough") continue;
      Cell c;
      c.style = name;
      auto r = vk::Restyler::create(vk::RestylerOptions{});
      if (!r) {
        std::fprintf(stderr, "restyle_bench_render: Vulkan: %s\n", r.error().str().c_str());
        return 2;
      }
      c.r = std::move(*r);
      if (device.empty()) device = c.r->context().info().name;
      if (!c.r->setStyle(name, error)) {
        std::fprintf(stderr, "restyle_bench_render: style %s: %s\n", name.c_str(), error.c_str());
        return 2;
      }
      cells[k].push_back(std::move(c));
    }
  const double setup_s = std::chrono::duration<double>(Clock::now() - t_setup).count();

  // Warm-up: the first frame of each compiles pipelines, sizes the ring and
  // fills the caches.
  for (size_t k = 0; k < cases.size(); ++k)
    for (Cell& c : cells[k])
      for (int w = 0; w < warmup; ++w) {
        vk::FrameTimes ft;
        double ms = 0;
        if (!renderOnce(c, cases[k], ft, ms)) break;
        if (w == 0) c.first_ms = ms;
      }

  // Interleaved repetitions.
  const auto t_reps = Clock::now();
  for (int rep = 0; rep < reps; ++rep)
    for (size_t k = 0; k < cases.size(); ++k) {
      const size_t n = cells[k].size();
      for (size_t j = 0; j < n; ++j) {
        Cell& c = cells[k][(j + size_t(rep)) % n];
        if (c.failed) continue;
        vk::FrameTimes ft;
        double ms = 0;
        const size_t pose = c.drawn % 2;
        if (!renderOnce(c, cases[k], ft, ms)) continue;
        c.total.ms.push_back(ms);
        c.build.ms.push_back(ft.build_ms);
        c.buffers.ms.push_back(ft.buffers_ms);
        c.upload.ms.push_back(ft.render.upload_ms);
        c.draw.ms.push_back(ft.render.draw_ms);
        c.readback.ms.push_back(ft.render.readback_ms);
        const uint64_t h = hashPixels(c.px);
        const uint32_t computed = c.r->frame().computed;
        if (rep < 2) {
          c.hash[pose] = h;
          c.edges[pose] = ft.render.edges_drawn;
        }
        if (rep == 0) {
          c.computed = computed;
          c.coverage = nonBackground(c.px);
          if (c.coverage < 0.005)
            failCheck(cases[k].label + " " + c.style + ": blank image (" + fmtNum(100 * c.coverage) + "% of the pixels drawn)");
          const uint32_t needs = c.r->style()->needs;
          if ((computed & needs) != needs)
            failCheck(cases[k].label + " " + c.style + ": computed " + stepsOf(computed) + ", needs " + stepsOf(needs));
        } else if (!c.mismatch && ((rep >= 2 && (h != c.hash[pose] || ft.render.edges_drawn != c.edges[pose])) ||
                                   computed != c.computed)) {
          c.mismatch = true;
          failCheck(cases[k].label + " " + c.style + ": repetition " + std::to_string(rep) +
                    " differs from the first of its pose (pixels, edges drawn or steps computed)");
        }
      }
    }
  const double reps_s = std::chrono::duration<double>(Clock::now() - t_reps).count();

  if (!images.empty()) {
    fs::create_directories(images);
    for (size_t k = 0; k < cases.size(); ++k)
      for (Cell& c : cells[k]) {
        std::string tag = cases[k].label;
        for (char& ch : tag)
          if (ch == ' ') ch = '-';
        vk::writePng((fs::path(images) / (tag + "-" + c.style + ".png")).string(), c.px, error);
      }
  }

  // ---- the tables
  auto cell = [&](size_t k, const std::string& style) -> Cell* {
    for (Cell& c : cells[k])
      if (c.style == style) return &c;
    return nullptr;
  };
  std::printf("Device: %s. Each (frame, size, style) has its own Restyler; %d warm-up frames each, then %d "
              "repetitions, interleaved (every size and style draws one frame per repetition, the styles in a rotated "
              "order); times in ms, best / median, of Restyler::render (build + buffers + upload + draw + readback), "
              "MSAA 1; ratios are of medians, to passthrough on the same frame and size. malloc: %s.\n\n",
              device.c_str(), warmup, reps,
              tuned ? "`mallopt(M_TRIM_THRESHOLD, INT_MAX)` and `mallopt(M_MMAP_MAX, 0)` at start (the heap is never "
                      "trimmed, as `GLIBC_TUNABLES=glibc.malloc.trim_threshold=4294967295` would do)"
                    : "glibc's defaults (--malloc default)");
  std::printf("Frames: *demo*: `%s` (%ux%u window), %s triangles, %s lines, %s batches; *100k*: built by hand in "
              "bench/render.cpp, %s triangles, %s lines, %s batches, all immediate mode (no display list or buffer "
              "object to key the cache on). %s\n\n",
              fs::path(scene_path).lexically_relative(RESTYLE_SOURCE_DIR).string().c_str(), demo_window[0],
              demo_window[1], fmtCount(demo_stats.primitives[size_t(rs::Primitive::Triangles)]).c_str(),
              fmtCount(demo_stats.primitives[size_t(rs::Primitive::Lines)]).c_str(),
              fmtCount(demo_stats.batches).c_str(),
              fmtCount(big_stats.primitives[size_t(rs::Primitive::Triangles)]).c_str(),
              fmtCount(big_stats.primitives[size_t(rs::Primitive::Lines)]).c_str(), fmtCount(big_stats.batches).c_str(),
              still ? "--static: every frame is the same Stream, so the scene builder may keep the whole last Frame."
                    : "Successive frames alternate between the frame as it is and the same frame with every modelview "
                      "turned 0.5° about the view axis: the geometry is the same, the matrices change every frame, as "
                      "in an animated program (replaying one identical Stream would let the scene builder keep the "
                      "whole last Frame; --static measures that).");

  std::printf("| style |");
  for (size_t k = 0; k < kTimed; ++k) std::printf(" %s | ratio |", cases[k].label.c_str());
  std::printf(" edges drawn (demo / 100k) | scene steps computed |\n| --- |");
  for (size_t k = 0; k < kTimed; ++k) std::printf(" ---: | ---: |");
  std::printf(" ---: | --- |\n");
  for (const std::string& name : styles) {
    std::printf("| %s |", name.c_str());
    for (size_t k = 0; k < kTimed; ++k) {
      Cell* c = cell(k, name);
      Cell* p = cell(k, "passthrough");
      if (!c || c->total.ms.empty()) {
        std::printf(" failed | |");
        continue;
      }
      std::printf(" %s | %s |", fmtMs(c->total).c_str(), fmtRatio(c->total.median() / p->total.median()).c_str());
    }
    Cell* d = cell(0, name);
    Cell* b = cell(2, name);
    auto edges = [](const Cell* c) -> std::string {
      if (!c) return "?";
      const uint64_t a = c->edges[0], e = c->edges[1];
      return a == e || !e ? fmtCount(a) : !a ? fmtCount(e) : fmtCount(std::min(a, e)) + "–" + fmtCount(std::max(a, e));
    };
    std::printf(" %s / %s | %s |\n", edges(d).c_str(), edges(b).c_str(),
                d ? stepsOf(d->computed).c_str() : "?");
  }

  std::printf("\nWhere the time goes on the 100k frame at 1280x720 (medians, ms; *first* is the first frame of a fresh "
              "Restyler: pipelines compiled by lavapipe, buffers allocated, SPIR-V from the cache):\n\n");
  std::printf("| style | total | build | buffers | upload | draw | readback | first | pixels drawn |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const std::string& name : styles) {
    Cell* c = cell(2, name);
    if (!c || c->total.ms.empty()) continue;
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %.0f%% |\n", name.c_str(), fmtNum(c->total.median()).c_str(),
                fmtNum(c->build.median()).c_str(), fmtNum(c->buffers.median()).c_str(),
                fmtNum(c->upload.median()).c_str(), fmtNum(c->draw.median()).c_str(),
                fmtNum(c->readback.median()).c_str(), fmtNum(c->first_ms).c_str(), 100 * c->coverage);
  }

  std::printf("\n### Passthrough error\n\n");
  if (!have_capture) {
    std::printf("Not measured: %s.\n", capture ? capture_note.c_str() : "--no-capture");
  } else {
    std::printf("The demo run under capture (`restyle capture -o demo.rsf --frames 1 --skip 2 --keep-running -- "
                "restyle-demo --size 640x480 --frames 3 --out demo.png`): its own image (OSMesa) against passthrough "
                "drawing its captured frame at 640x480, timed in the same repetitions. Mean absolute difference over "
                "RGB (0–255), PSNR, and the share of pixels with some channel off by more than 8; over the whole "
                "image, and over the pixels more than 1 px away from any pixel that the program's lines change (the "
                "frame drawn with passthrough with and without its line batches): the lit surfaces alone.\n\n");
    std::printf("| MSAA | time (ms) | ratio to MSAA 1 | mean abs | PSNR (dB) | pixels off by > 8 | away from the "
                "program's lines: mean abs | PSNR (dB) | pixels off by > 8 | pixels left out |\n");
    std::printf("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    double m1 = NAN;
    std::vector<std::string> fidelity_rows;  // msaa, median ms, PSNR whole, PSNR away from the lines
    // Where the program's lines are: passthrough with and without them.
    std::vector<uint8_t> mask;
    {
      const rs::Stream bare = withoutLines(captured);
      auto r = vk::Restyler::create(vk::RestylerOptions{});
      vk::Pixels with, without;
      vk::RenderSettings rs;
      rs.width = 640;
      rs.height = 480;
      if (r && (*r)->setStyle("passthrough", error) && (*r)->render(captured, rs, with) && (*r)->render(bare, rs, without))
        mask = lineMask(with, without, 1);
      else failCheck("passthrough without the program's lines: render failed");
    }
    for (size_t k = kTimed; k < cases.size(); ++k) {
      Cell* c = cell(k, "passthrough");
      if (!c || c->total.ms.empty()) continue;
      const auto d = restyle::testing::compareImages(c->px, own, 8);
      if (!d.same_size) {
        failCheck(cases[k].label + ": the demo's image is " + std::to_string(own.width) + "x" + std::to_string(own.height));
        continue;
      }
      if (!std::isfinite(m1)) m1 = c->total.median();
      std::printf("| %u | %s | %s | %.2f | %.1f | %.2f%% |", cases[k].msaa, fmtMs(c->total).c_str(),
                  fmtRatio(c->total.median() / m1).c_str(), d.mean_abs, d.psnr_db, 100 * d.share_over_8);
      char row[128];
      std::snprintf(row, sizeof row, "%u %g %g", cases[k].msaa, c->total.median(), d.psnr_db);
      fidelity_rows.push_back(row);
      if (mask.size() == size_t(own.width) * own.height) {
        const auto e = maskedDifference(c->px, own, mask);
        fidelity_rows.back() += " " + std::to_string(e.psnr_db);
        const double left = double(std::count(mask.begin(), mask.end(), uint8_t(1))) / double(mask.size());
        std::printf(" %.2f | %.1f | %.2f%% | %.1f%% |\n", e.mean_abs, e.psnr_db, 100 * e.share_over_8, 100 * left);
      } else {
        std::printf(" – | – | – | – |\n");
        fidelity_rows.back() += " NaN";
      }
      if (!images.empty()) {
        vk::writePng((fs::path(images) / ("capture-own.png")).string(), own, error);
        vk::writePng((fs::path(images) / ("capture-diff-msaa" + std::to_string(cases[k].msaa) + ".png")).string(),
                     restyle::testing::diffImage(c->px, own, 8), error);
      }
    }
    if (!fidelity_plot.empty() && !fidelity_rows.empty()) {
      const std::string script =
          restyle::bench::datablock("d", fidelity_rows) +
          "set title \"passthrough against the demo program's own image (640x480)\"\n"
          "set xlabel 'time per frame, median (ms)'\nset ylabel 'PSNR (dB)'\nset grid\nset key bottom right\n"
          "set offsets graph 0.25, graph 0.25, graph 0.15, graph 0.15\n"
          "plot $d using 2:3 with linespoints pt 7 ps 1.5 lw 2 title 'whole image', "
          "'' using 2:3:(sprintf('MSAA %d', $1)) with labels offset 0,1.2 notitle, "
          "$d using 2:4 with linespoints pt 5 ps 1.5 lw 2 title \"away from the program's lines\", "
          "'' using 2:4:(sprintf('MSAA %d', $1)) with labels offset 0,-1.2 notitle\n";
      if (!restyle::bench::gnuplot(script, fidelity_plot, error)) failCheck(error);
    }
  }

  std::printf("\nSetup (%zu Restylers, styles loaded): %.1f s; repetitions: %.1f s; peak RSS %.0f MiB. Checks: ",
              [&] {
                size_t n = 0;
                for (auto& v : cells) n += v.size();
                return n;
              }(),
              setup_s, reps_s, peakRssMiB());
  if (g_failures == 0) {
    std::printf("every render succeeded at the asked size; no image blank; every repetition gave the same pixels and "
                "edges drawn as the first of its pose, and the same scene steps, which include the style's needs; "
                "ok.\n");
  } else {
    std::printf("**%d failed**:\n\n", g_failures);
    for (const std::string& l : g_failure_lines) std::printf("- %s\n", l.c_str());
  }
  std::error_code ec;
  if (capture) fs::remove_all(cap_dir, ec);
  return g_failures ? 1 : 0;
}
