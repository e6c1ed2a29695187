// Silhouettes: error against run time (issue 6, benchmark 3). For each
// silhouette method restyle has, on analytic shapes tessellated at several
// resolutions, how far the drawn silhouette lies from the true silhouette of
// the smooth shape, how much of the true one it covers, and what it costs
// per frame.
//
// Methods (bench/styles/silhouette-*.toml: black lines 1 px wide on white,
// nothing else drawn):
//
//   cpu     mesh-edge silhouettes flagged by the scene builder (classify = "cpu")
//   gpu     every edge sent, the geometry shader keeps those whose two face
//           normals face opposite ways (classify = "gpu")
//   smooth  smooth silhouettes interpolated inside triangles from the sign of
//           n.v at the vertices (Hertzmann & Zorin 2000; silhouettes = "smooth")
//   image   image-space edges from the depth and normal discontinuities of a
//           G-buffer (target = "gbuffer" + image_edges.frag), as
//           post-processing edge shaders find them; its time includes the
//           G-buffer pass
//
// Shapes, each tessellated at N x M segments (8 x 6 up to 256 x 192), with
// the program's (exact) vertex normals, drawn under one fixed perspective
// camera (gluPerspective 60 degrees, 640 x 480, the shape's centre 4 units
// in front of the eye):
//
//   sphere  radius 1, a UV sphere (N around, M rings, poles fanned), turned
//           30 degrees about x; its true silhouette is the circle where the
//           cone from the eye touches the exact sphere, all of it visible
//   torus   major radius 1, minor 0.35, turned 60 degrees about x; its true
//           silhouette: n.v = 0 solved on the exact torus densely in (u, v)
//           (a root bracketed on a fine grid, then bisected; along u for
//           every v and along v for every u), kept where a ray from the eye
//           reaches it before any other part of the torus (sphere tracing
//           the exact torus's distance function), then projected
//
// The true silhouette's projected samples are thinned to one per quarter
// pixel cell, so they are spread about evenly along the curve on screen.
// A pixel is drawn when its mean of R, G, B is below 160 (more than a third
// covered by a black line: the pixel nearest a 1 px anti-aliased line is at
// least half covered, so the line never breaks up). Reported per method, shape and resolution:
//
//   mean, p95   distance in pixels from each drawn pixel's centre to the
//               nearest true silhouette sample
//   covered     share of the true samples with a drawn pixel centre within
//               1.5 px
//   ms          median wall time of Restyler::render (scene build with the
//               style's needs, buffers, upload, draw, readback) per frame
//
// Timing is side by side: after --warmup frames each, every repetition draws
// one frame with every method in a rotated order. Frames alternate between
// the pose and the pose turned 0.5 degrees about the view axis, so the
// matrices change each frame as in an animated program; the errors are
// measured on the pose itself.
//
// Output: markdown tables on stdout; with --plots DIR (bench/run.sh passes
// docs/plots) gnuplot draws DIR/silhouette-error.png (mean distance against
// time) and DIR/silhouette-coverage.png (coverage against resolution).
// --images DIR writes each drawn image. --quick measures three resolutions.
// Exit status 1 when a render fails or draws nothing.
//
// Usage: restyle_bench_silhouette [--reps N] [--warmup N] [--plots DIR]
//          [--images DIR] [--quick]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/plot.h"
#include "bench/stats.h"
#include "scene/stream.h"
#include "tests/unit/frame_testing.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
namespace vk = restyle::vk;
using rt::operator*;

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;
constexpr uint32_t kWidth = 640, kHeight = 480;
constexpr double kDistance = 4.0;
constexpr double kTorusR = 1.0, kTorusr = 0.35;

bool g_failed = false;
void failCheck(const std::string& what) {
  std::fprintf(stderr, "silhouette bench: %s\n", what.c_str());
  g_failed = true;
}

using restyle::bench::median;

std::string fmt(double v, const char* f = "%.2f") {
  if (!std::isfinite(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// ---------------------------------------------------------------------------
// Shapes.

enum class Shape { Sphere, Torus };
const char* shapeName(Shape s) { return s == Shape::Sphere ? "sphere" : "torus"; }

// A UV sphere of radius 1: n segments around z, m rings from pole to pole,
// radial normals, wound outwards.
rt::Mesh uvSphere(int n, int m) {
  rt::Mesh out;
  auto add = [&](double x, double y, double z) {
    out.addPosition(x, y, z);
    out.normals.push_back({float(x), float(y), float(z)});
  };
  add(0, 0, 1);
  for (int j = 1; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double th = kPi * j / m, ph = 2 * kPi * i / n;
      add(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    }
  add(0, 0, -1);
  const uint32_t south = uint32_t(out.positions.size() - 1);
  auto at = [&](int j, int i) { return uint32_t(1 + (j - 1) * n + (i % n)); };
  for (int i = 0; i < n; ++i) out.triangles.insert(out.triangles.end(), {0, at(1, i), at(1, i + 1)});
  for (int j = 1; j + 1 < m; ++j)
    for (int i = 0; i < n; ++i) out.addPolygon({at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1)});
  for (int i = 0; i < n; ++i) out.triangles.insert(out.triangles.end(), {at(m - 1, i), south, at(m - 1, i + 1)});
  return out;
}

double tiltOf(Shape s) { return s == Shape::Sphere ? 30.0 : 60.0; }
rt::Mat4 modelview(Shape s, double spin_degrees) {
  return rt::translate(0, 0, -kDistance) * rt::rotate(spin_degrees, 0, 0, 1) * rt::rotate(tiltOf(s), 1, 0, 0);
}

rt::View camera() {
  rt::View v = rt::perspectiveView(0.1, 100.0, 60.0);
  v.viewport = {0, 0, int32_t(kWidth), int32_t(kHeight)};
  v.projection = rt::perspective(60.0, double(kWidth) / kHeight, 0.1, 100.0);
  return v;
}

rs::Stream streamOf(Shape s, int n, int m, double spin) {
  rt::StreamBuilder b(camera());
  const rt::Mesh mesh = s == Shape::Sphere ? uvSphere(n, m) : rt::torus(n, m, kTorusR, kTorusr);
  b.add(mesh, modelview(s, spin));
  b.stream.cleared = true;
  b.stream.clear_color = {1, 1, 1, 1};
  return b.stream;
}

// ---------------------------------------------------------------------------
// The true silhouette, in GL window pixels (y up).

using P2 = std::array<double, 2>;

struct Projector {
  rt::Mat4 p = camera().projection;
  // Eye space -> window pixels; false behind the eye.
  bool operator()(const rt::Vec3& e, P2& out) const {
    const rt::Vec4 c = rt::apply(p, {e[0], e[1], e[2], 1});
    if (c[3] <= 0) return false;
    out = {(c[0] / c[3] * 0.5 + 0.5) * kWidth, (c[1] / c[3] * 0.5 + 0.5) * kHeight};
    return true;
  }
};

// Keeps one sample per quarter-pixel cell.
std::vector<P2> thinned(const std::vector<P2>& in) {
  std::vector<std::pair<uint64_t, P2>> keyed;
  for (const P2& q : in) {
    const int64_t x = int64_t(std::floor(q[0] * 4)), y = int64_t(std::floor(q[1] * 4));
    if (x < 0 || y < 0 || x >= 4 * int64_t(kWidth) || y >= 4 * int64_t(kHeight)) continue;
    keyed.push_back({uint64_t(y) * 4 * kWidth + uint64_t(x), q});
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<P2> out;
  for (size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) out.push_back(keyed[i].second);
  return out;
}

// The sphere (centre c, radius 1, eye at the origin): n.v = 0 on the circle
// where the tangent cone from the eye touches it.
std::vector<P2> sphereTruth(const rt::Mat4& mv) {
  const rt::Vec3 c = rt::v3(rt::apply(mv, {0, 0, 0, 1}));
  const double d = rt::norm(c), r = 1.0;
  const rt::Vec3 axis = rt::mul(c, 1.0 / d);
  const rt::Vec3 centre = rt::mul(c, 1.0 - r * r / (d * d));
  const double radius = r * std::sqrt(d * d - r * r) / d;
  const rt::Vec3 a = rt::normalized(rt::cross(axis, {1, 0, 0}));
  const rt::Vec3 b = rt::cross(axis, a);
  Projector project;
  std::vector<P2> out;
  const int n = 1 << 15;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    const rt::Vec3 p = rt::add(centre, rt::add(rt::mul(a, radius * std::cos(t)), rt::mul(b, radius * std::sin(t))));
    P2 q;
    if (project(p, q)) out.push_back(q);
  }
  return thinned(out);
}

struct Torus {
  rt::Mat4 mv;
  rt::Vec3 eye;  // the eye in the torus's own frame
  rt::Vec3 point(double u, double v) const {
    return {(kTorusR + kTorusr * std::cos(v)) * std::cos(u), (kTorusR + kTorusr * std::cos(v)) * std::sin(u),
            kTorusr * std::sin(v)};
  }
  rt::Vec3 normal(double u, double v) const { return {std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)}; }
  double g(double u, double v) const { return rt::dot(normal(u, v), rt::sub(eye, point(u, v))); }
  double distance(const rt::Vec3& q) const {
    const double a = std::hypot(q[0], q[1]) - kTorusR;
    return std::hypot(a, q[2]) - kTorusr;
  }
  // Whether the ray from the eye reaches p (on the surface) before any
  // other part of the torus. The ray touches the surface tangentially at a
  // silhouette point, so marching slows down there: a hit closer than
  // 1e-3 (a tenth of a pixel here) to p is p itself.
  bool visible(const rt::Vec3& p) const {
    const rt::Vec3 d = rt::sub(p, eye);
    const double len = rt::norm(d);
    const rt::Vec3 dir = rt::mul(d, 1.0 / len);
    double t = 0;
    for (int i = 0; i < 4000 && t < len - 1e-3; ++i) {
      const double s = distance(rt::add(eye, rt::mul(dir, t)));
      if (s < 1e-7) return false;
      t += s;
    }
    return true;
  }
};

std::vector<P2> torusTruth(const rt::Mat4& mv) {
  Torus tor;
  tor.mv = mv;
  // mv is a rotation and a translation: its inverse applied to the origin.
  const rt::Vec3 t = {mv[12], mv[13], mv[14]};
  tor.eye = {-(mv[0] * t[0] + mv[1] * t[1] + mv[2] * t[2]), -(mv[4] * t[0] + mv[5] * t[1] + mv[6] * t[2]),
             -(mv[8] * t[0] + mv[9] * t[1] + mv[10] * t[2])};
  Projector project;
  std::vector<P2> out;
  auto keep = [&](double u, double v) {
    const rt::Vec3 p = tor.point(u, v);
    if (!tor.visible(p)) return;
    P2 q;
    if (project(rt::v3(rt::apply(mv, {p[0], p[1], p[2], 1})), q)) out.push_back(q);
  };
  // Roots of f on [0, 2 pi): bracketed on a grid of k steps, then bisected.
  auto roots = [&](auto&& f, int k, auto&& emit) {
    double x0 = 0, f0 = f(0.0);
    for (int i = 1; i <= k; ++i) {
      const double x1 = 2 * kPi * i / k, f1 = f(x1);
      if ((f0 < 0) != (f1 < 0)) {
        double a = x0, b = x1, fa = f0;
        for (int it = 0; it < 50; ++it) {
          const double mid = 0.5 * (a + b), fm = f(mid);
          if ((fm < 0) == (fa < 0)) { a = mid; fa = fm; } else { b = mid; }
        }
        emit(0.5 * (a + b));
      }
      x0 = x1;
      f0 = f1;
    }
  };
  const int k = 4096;
  for (int i = 0; i < k; ++i) {
    const double u = 2 * kPi * i / k;
    roots([&](double v) { return tor.g(u, v); }, 512, [&](double v) { keep(u, v); });
    const double v = u;
    roots([&](double uu) { return tor.g(uu, v); }, 512, [&](double uu) { keep(uu, v); });
  }
  return thinned(out);
}

// ---------------------------------------------------------------------------
// Error of a drawn image against the true samples.

struct Metrics {
  double mean = NAN, p95 = NAN, covered = NAN;
  size_t drawn = 0, truth = 0;
};

Metrics measure(const vk::Pixels& px, const std::vector<P2>& truth) {
  Metrics m;
  m.truth = truth.size();
  const int w = int(px.width), h = int(px.height);
  std::vector<uint8_t> drawn(size_t(w) * h);
  for (int row = 0; row < h; ++row)
    for (int x = 0; x < w; ++x) {
      const uint8_t* c = &px.rgba[(size_t(row) * w + x) * 4];
      // Rows are top first; GL window y runs up.
      drawn[size_t(h - 1 - row) * w + x] = (int(c[0]) + c[1] + c[2]) < 3 * 160;
    }
  // Truth samples bucketed per pixel, for the nearest-sample search.
  std::vector<std::vector<uint32_t>> cells(size_t(w) * h);
  for (uint32_t i = 0; i < truth.size(); ++i) {
    const int x = std::clamp(int(truth[i][0]), 0, w - 1), y = std::clamp(int(truth[i][1]), 0, h - 1);
    cells[size_t(y) * w + x].push_back(i);
  }
  std::vector<double> dist;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!drawn[size_t(y) * w + x]) continue;
      const double cx = x + 0.5, cy = y + 0.5;
      double best = INFINITY;
      // Rings of cells around the pixel; a sample in ring k is at least
      // k - 1 pixels away.
      for (int k = 0; k < std::max(w, h) && best > k - 1; ++k)
        for (int yy = y - k; yy <= y + k; ++yy)
          for (int xx = x - k; xx <= x + k; ++xx) {
            if (std::max(std::abs(xx - x), std::abs(yy - y)) != k) continue;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            for (uint32_t i : cells[size_t(yy) * w + xx])
              best = std::min(best, std::hypot(truth[i][0] - cx, truth[i][1] - cy));
          }
      if (std::isfinite(best)) dist.push_back(best);
    }
  m.drawn = dist.size();
  if (!dist.empty()) {
    double sum = 0;
    for (double d : dist) sum += d;
    m.mean = sum / double(dist.size());
    std::sort(dist.begin(), dist.end());
    m.p95 = dist[std::min(dist.size() - 1, size_t(std::ceil(0.95 * double(dist.size()))) - 1)];
  }
  size_t covered = 0;
  for (const P2& q : truth) {
    bool hit = false;
    for (int y = int(q[1]) - 2; y <= int(q[1]) + 2 && !hit; ++y)
      for (int x = int(q[0]) - 2; x <= int(q[0]) + 2 && !hit; ++x)
        if (x >= 0 && y >= 0 && x < w && y < h && drawn[size_t(y) * w + x] &&
            std::hypot(x + 0.5 - q[0], y + 0.5 - q[1]) <= 1.5)
          hit = true;
    covered += hit;
  }
  if (!truth.empty()) m.covered = double(covered) / double(truth.size());
  return m;
}

// ---------------------------------------------------------------------------

struct Method {
  const char* name;
  const char* file;
  const char* what;
  std::unique_ptr<vk::Restyler> r;
};

struct Result {
  Shape shape;
  int n, m;
  size_t triangles;
  std::vector<Metrics> metrics;  // per method
  std::vector<double> ms, draw_ms;
};

// The two plots, drawn with bench/plot.h's conventions (data inline).
bool drawPlots(const fs::path& dir, const std::vector<Method>& methods, const std::vector<Result>& results,
               std::string& error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  // One datablock per (shape, method): segments, triangles, ms, mean, p95, covered %.
  std::string data;
  for (Shape s : {Shape::Sphere, Shape::Torus})
    for (size_t k = 0; k < methods.size(); ++k) {
      std::vector<std::string> rows;
      for (const Result& r : results)
        if (r.shape == s)
          rows.push_back(std::to_string(r.n) + " " + std::to_string(r.triangles) + " " + fmt(r.ms[k], "%.4f") + " " +
                         fmt(r.metrics[k].mean, "%.4f") + " " + fmt(r.metrics[k].p95, "%.4f") + " " +
                         fmt(100.0 * r.metrics[k].covered, "%.3f"));
      data += restyle::bench::datablock(std::string(shapeName(s)) + "_" + methods[k].name, rows);
    }
  auto curves = [&](Shape s, const char* cols) {
    std::string c;
    for (size_t k = 0; k < methods.size(); ++k)
      c += std::string(k ? ", " : "") + "$" + shapeName(s) + "_" + methods[k].name + " using " + cols +
           " with linespoints lw 2 pt " + std::to_string(int(k) + 4) + " title '" + methods[k].name + "'";
    return c;
  };
  const std::string common = data + "set datafile missing '–'\nset grid\n";
  const std::string error_plot =
      common +
      "set multiplot layout 1,2 title 'Silhouettes: mean distance to the true silhouette against time per frame "
      "(the points: 8x6 ... 256x192 segments)'\n"
      "set logscale xy\nset xlabel 'ms per frame (median)'\nset ylabel 'mean distance (px)'\nset key top right\n"
      "set title 'sphere'\nplot " + curves(Shape::Sphere, "3:4") + "\n" +
      "set title 'torus'\nplot " + curves(Shape::Torus, "3:4") + "\nunset multiplot\n";
  const std::string coverage_plot =
      common +
      "set multiplot layout 1,2 title 'Silhouettes: share of the true silhouette within 1.5 px of a drawn pixel'\n"
      "set logscale x 2\nset xlabel 'segments around (N of N x 3N/4)'\nset ylabel 'covered (%)'\n"
      "set yrange [0:105]\nset key bottom right\n"
      "set title 'sphere'\nplot " + curves(Shape::Sphere, "1:6") + "\n" +
      "set title 'torus'\nplot " + curves(Shape::Torus, "1:6") + "\nunset multiplot\n";
  return restyle::bench::gnuplot(error_plot, (dir / "silhouette-error.png").string(), error, 1280, 520) &&
         restyle::bench::gnuplot(coverage_plot, (dir / "silhouette-coverage.png").string(), error, 1280, 520);
}

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: restyle_bench_silhouette [--reps N] [--warmup N] [--plots DIR] [--images DIR] [--quick]\n");
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 9, warmup = 2;
  bool quick = false;
  std::string plots, images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--reps") reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--warmup") warmup = std::max(0, std::atoi(next().c_str()));
    else if (a == "--plots") plots = next();
    else if (a == "--images") images = next();
    else if (a == "--quick") quick = true;
    else usage();
  }
  const fs::path styles_dir = fs::path(RESTYLE_SOURCE_DIR) / "bench" / "styles";
  std::vector<Method> methods;
  methods.push_back({"cpu", "silhouette-cpu.toml", "mesh edges, flagged on the CPU", nullptr});
  methods.push_back({"gpu", "silhouette-gpu.toml", "mesh edges, decided in the geometry shader", nullptr});
  methods.push_back({"smooth", "silhouette-smooth.toml", "smooth, n.v = 0 inside triangles", nullptr});
  methods.push_back({"image", "silhouette-image.toml", "image space, G-buffer depth and normals", nullptr});
  for (Method& m : methods) {
    auto r = vk::Restyler::create(vk::RestylerOptions{});
    if (!r) {
      std::fprintf(stderr, "silhouette bench: no Vulkan device: %s\n", r.error().str().c_str());
      return 1;
    }
    std::string error;
    if (!(*r)->setStyle((styles_dir / m.file).string(), error)) {
      std::fprintf(stderr, "silhouette bench: %s\n", error.c_str());
      return 1;
    }
    m.r = std::move(*r);
  }
  if (!images.empty()) fs::create_directories(images);

  std::vector<std::array<int, 2>> sizes = {{8, 6}, {16, 12}, {32, 24}, {64, 48}, {128, 96}, {256, 192}};
  if (quick) sizes = {{8, 6}, {32, 24}, {128, 96}};
  std::vector<Result> results;
  vk::RenderSettings settings;
  settings.width = kWidth;
  settings.height = kHeight;
  const auto t_start = Clock::now();
  for (Shape shape : {Shape::Sphere, Shape::Torus}) {
    const std::vector<P2> truth = shape == Shape::Sphere ? sphereTruth(modelview(shape, 0)) : torusTruth(modelview(shape, 0));
    for (const auto& sz : sizes) {
      const rs::Stream poses[2] = {streamOf(shape, sz[0], sz[1], 0.0), streamOf(shape, sz[0], sz[1], 0.5)};
      Result res;
      res.shape = shape;
      res.n = sz[0];
      res.m = sz[1];
      res.triangles = 0;
      for (const rs::Batch& b : poses[0].batches) res.triangles += b.index_count / 3;
      std::vector<std::vector<double>> ms(methods.size()), draw(methods.size());
      std::vector<vk::Pixels> pose_image(methods.size());
      vk::Pixels px;
      uint64_t frame = 0;
      for (int rep = -warmup; rep < reps; ++rep) {
        const int pose = (rep + warmup) % 2;
        for (size_t j = 0; j < methods.size(); ++j) {
          const size_t k = (j + size_t(rep + warmup)) % methods.size();
          settings.frame = frame++;
          vk::FrameTimes ft;
          const auto t0 = Clock::now();
          auto st = methods[k].r->render(poses[pose], settings, px, &ft);
          const double t = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
          if (!st) {
            failCheck(std::string(shapeName(shape)) + " " + methods[k].name + ": render failed: " + st.error().str());
            continue;
          }
          if (rep >= 0) {
            ms[k].push_back(t);
            draw[k].push_back(ft.render.draw_ms);
          }
          if (pose == 0) pose_image[k] = px;
        }
      }
      for (size_t k = 0; k < methods.size(); ++k) {
        res.metrics.push_back(measure(pose_image[k], truth));
        res.ms.push_back(median(ms[k]));
        res.draw_ms.push_back(median(draw[k]));
        if (res.metrics.back().drawn == 0)
          failCheck(std::string(shapeName(shape)) + " " + std::to_string(sz[0]) + "x" + std::to_string(sz[1]) + " " +
                    methods[k].name + ": nothing drawn");
        if (!images.empty()) {
          std::string error;
          const std::string path = (fs::path(images) / (std::string("silhouette-") + shapeName(shape) + "-" +
                                                        std::to_string(sz[0]) + "-" + methods[k].name + ".png"))
                                       .string();
          if (!vk::writePng(path, pose_image[k], error)) failCheck(error);
        }
      }
      results.push_back(std::move(res));
    }
  }
  const double total_s = std::chrono::duration<double>(Clock::now() - t_start).count();

  std::printf("Methods: ");
  for (size_t k = 0; k < methods.size(); ++k)
    std::printf("%s`%s` (%s, bench/styles/%s)", k ? "; " : "", methods[k].name, methods[k].what, methods[k].file);
  std::printf(".\n\n%u×%u, black 1 px lines on white; distances in pixels from drawn pixels to the true "
              "silhouette (mean / 95th percentile), covered: share of the true silhouette within 1.5 px of a drawn "
              "pixel; ms: median time per frame of Restyler::render over %d frames (draw only in brackets).\n",
              kWidth, kHeight, reps);
  for (Shape s : {Shape::Sphere, Shape::Torus}) {
    std::printf("\n**%s**\n\n| segments | triangles |", shapeName(s));
    for (const Method& m : methods) std::printf(" %s: mean / p95 px | covered | ms |", m.name);
    std::printf("\n| --- | ---: |");
    for (size_t k = 0; k < methods.size(); ++k) std::printf(" ---: | ---: | ---: |");
    std::printf("\n");
    for (const Result& r : results) {
      if (r.shape != s) continue;
      std::printf("| %d×%d | %zu |", r.n, r.m, r.triangles);
      for (size_t k = 0; k < methods.size(); ++k)
        std::printf(" %s / %s | %s%% | %s (%s) |", fmt(r.metrics[k].mean).c_str(), fmt(r.metrics[k].p95).c_str(),
                    fmt(100.0 * r.metrics[k].covered, "%.1f").c_str(), fmt(r.ms[k]).c_str(),
                    fmt(r.draw_ms[k]).c_str());
      std::printf("\n");
    }
  }
  std::printf("\n(%.0f s for the whole run.)\n", total_s);
  if (!plots.empty()) {
    std::string error;
    if (!drawPlots(plots, methods, results, error)) failCheck(error);
    else std::printf("\nPlots: %s/silhouette-error.png, %s/silhouette-coverage.png\n", plots.c_str(), plots.c_str());
  }
  return g_failed ? 1 : 0;
}
