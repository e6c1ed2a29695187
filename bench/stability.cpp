// Numerical stability end to end (issue 6, benchmark 4): the stiff and
// extreme cases of the scene builder's tests (tests/unit/
// frame_stability_test.cpp) drawn by Restyler::render with a few styles,
// each with its result: the frame's counts, whether every float array of
// the frame is finite, and the image against the same scene in tame numbers.
//
// Each case is a Stream and a reference Stream that must look the same (or
// nearly): the same eye-space scene with the scale moved between the data
// and the modelview, the bad primitives left out, the part behind the eye
// cut off by hand. The image is read back as RGBA8, where a NaN out of a
// shader would have become some colour, so "not corrupted" is judged
// against the reference: the share of pixels with a channel off by more than
// 8, and the coverage (pixels that differ from the background corner) of
// both. Cases whose reference is exact (the same eye-space geometry up to
// float rounding) must match within 1% of the pixels; the others (precision
// lost by the program's own numbers: data far from the origin, a depth range
// of 1e-7, a singular modelview) must keep their coverage within 3 points of
// the reference's.
//
// A case may carry a known departure from its reference (Case::known):
// only its comparisons with the reference are excused, never a frame that
// is not finite or sound, a failed render or a blank image.
//
// Also a ctest test (restyle_stability, with --validate: the Vulkan
// validation layer on, no message allowed). The exit status is 1 when a
// check fails; the table still prints.
//
// Usage: restyle_bench_stability [--validate] [--size WxH] [--images DIR]
#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "scene/frame.h"
#include "scene/stream.h"
#include "tests/unit/frame_testing.h"
#include "tests/vk/image_compare.h"
#include "vk/restyler.h"

namespace fs = std::filesystem;
namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
namespace vk = restyle::vk;
using rt::operator*;

namespace {

// The Vulkan loader unloads lavapipe when the instance goes, and what the
// driver keeps for the process's life then looks leaked to LeakSanitizer;
// keeping the driver loaded keeps it reachable (as tests/vk does).
[[maybe_unused]] void* const kKeepDriver = ::dlopen("libvulkan_lvp.so", RTLD_NOW | RTLD_NODELETE);

using Clock = std::chrono::steady_clock;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

const std::vector<std::string> kStyles = {"passthrough", "toon", "pencil"};

struct Case {
  std::string name;
  rs::Stream stream, reference;
  bool exact = true;  // the reference is the same eye-space scene: the images must match
  // A departure from the reference that is known and not fixed yet: the
  // image comparisons with the reference (pixels off, coverage) still run
  // and the table shows them, but they do not fail the run. Every other
  // check (finite, checkFrame, the renders, a blank image, validation
  // messages) fails it as in any case.
  std::string known;
};

rs::RenderState litState() {
  rs::RenderState st;
  st.enables = rs::kEnableLighting | rs::kEnableDepthTest | rs::kEnableNormalize | rs::kEnableColorMaterial;
  st.light_enables = 1;
  st.lights[0].diffuse = {1, 1, 1, 1};
  st.lights[0].ambient = {0.1f, 0.1f, 0.1f, 1};
  st.lights[0].position = {0.4f, 0.6f, 1.0f, 0.0f};
  return st;
}

rt::Mesh colored(rt::Mesh m, std::array<float, 4> c) {
  m.colors.assign(m.positions.size(), c);
  return m;
}

// The base scene: a sphere and a cube side by side, 5 units down -z, lit.
// `data` scales (and offsets) the positions, `undo` is put first in each
// modelview to bring them back: the eye-space scene is the same whatever
// they are.
rt::Mesh scaledMesh(const rt::Mesh& m, double s, const rt::Vec3& offset = {0, 0, 0}) {
  rt::Mesh out = m;
  for (auto& p : out.positions)
    for (int k = 0; k < 3; ++k) p[k] = float(double(p[k]) * s + offset[k]);
  return out;
}

const rt::Mesh& sphere() {
  static const rt::Mesh m = colored(rt::icosphere(3), {0.9f, 0.5f, 0.3f, 1});
  return m;
}
const rt::Mesh& box() {
  static const rt::Mesh m = colored(rt::coloredCube(), {0.3f, 0.6f, 0.9f, 1});
  return m;
}

rt::Mat4 sphereView() { return rt::translate(-1.2, 0, -5); }
rt::Mat4 boxView() { return rt::translate(1.3, 0, -5) * rt::rotate(30, 1, 1, 0) * rt::scale(0.7, 0.7, 0.7); }

void addBase(rt::StreamBuilder& b, uint32_t state, double data_scale = 1, const rt::Mat4& undo = rt::identity(),
             const rt::Vec3& offset = {0, 0, 0}) {
  b.addTriangles(scaledMesh(sphere(), data_scale, offset), sphereView() * undo, {}, state);
  b.addTriangles(scaledMesh(box(), data_scale, offset), boxView() * undo, {}, state);
}

rs::Stream baseStream(const rt::View& v = rt::perspectiveView()) {
  rt::StreamBuilder b(v);
  addBase(b, b.state(litState()));
  return b.stream;
}

rt::View viewOf(double near, double far) {
  rt::View v = rt::perspectiveView(near, far, 45);
  v.viewport = {0, 0, 640, 480};
  return v;
}

std::vector<Case> makeCases() {
  std::vector<Case> cases;
  const rt::View view = viewOf(0.1, 100);
  const rs::Stream base = baseStream(view);

  for (double s : {1e-30, 1e-6, 1e7, 1e30}) {
    Case c;
    char name[96];
    std::snprintf(name, sizeof name, "data scaled by %g, the modelview by %g", s, 1 / s);
    c.name = name;
    rt::StreamBuilder b(view);
    addBase(b, b.state(litState()), s, rt::scale(1 / s, 1 / s, 1 / s));
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // Data 1e6 from the origin brought back by the modelview: the program's
    // own float data is rounded to 1/16 in x there, so the sphere is lumpy.
    // The reference is that rounded data at the origin (exact in float),
    // what the program asked for.
    Case c;
    c.name = "data 1e6 from the origin, brought back by the modelview";
    // The object-space weld's floor (8 FLT_EPSILON times the largest
    // coordinate, scene/weld.cpp weldTolerance) is 0.95 here, 15 ulps of
    // the data: the unit sphere welds to a few dozen locations.
    c.known = "the object-space weld tolerance's floor, 8·FLT_EPSILON·(largest coordinate) = 0.95 at 1e6, welds the "
              "unit sphere's 642 locations to a few";
    rt::StreamBuilder b(view), r(view);
    addBase(b, b.state(litState()), 1, rt::translate(-1e6, 0, 0), {1e6, 0, 0});
    const uint32_t rst = r.state(litState());
    for (auto [mesh, mv] : {std::pair{&sphere(), sphereView()}, std::pair{&box(), boxView()}}) {
      rt::Mesh m = *mesh;
      for (auto& p : m.positions) p[0] = float(double(float(double(p[0]) + 1e6)) - 1e6);
      r.addTriangles(m, mv, {}, rst);
    }
    c.stream = b.stream;
    c.reference = r.stream;
    cases.push_back(std::move(c));
  }
  {
    // The whole scene 1e5 times larger and farther, near/far 1e3/1e8.
    Case c;
    c.name = "scene 5e5 away, near/far 1e3/1e8";
    rt::StreamBuilder b(viewOf(1e3, 1e8));
    const uint32_t st = b.state(litState());
    b.addTriangles(sphere(), rt::scale(1e5, 1e5, 1e5) * sphereView(), {}, st);
    b.addTriangles(box(), rt::scale(1e5, 1e5, 1e5) * boxView(), {}, st);
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    Case c;
    c.name = "near/far 1e-6/10 (ratio 1e-7)";
    c.exact = false;  // depth in float32 cannot order much at 1e-7: the coverage is what must hold
    rt::StreamBuilder b(viewOf(1e-6, 10));
    addBase(b, b.state(litState()));
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // A floor from z = -5 to z = +5 (half behind the eye) and a triangle
    // with a corner at the eye; the reference is the floor cut at the near
    // plane by hand and no triangle.
    Case c;
    c.name = "a floor reaching behind the eye, a corner at the eye";
    auto floor = [](double z1) {
      rt::Mesh m;
      m.addPosition(-1.5, -1, -5);
      m.addPosition(1.5, -1, -5);
      m.addPosition(1.5, -1, z1);
      m.addPosition(-1.5, -1, z1);
      m.addPolygon({0, 3, 2, 1});  // counter-clockwise seen from above
      m.normals.assign(4, {0, 1, 0});
      return colored(m, {0.7f, 0.7f, 0.7f, 1});
    };
    rt::StreamBuilder b(view), r(view);
    const uint32_t st = b.state(litState()), rst = r.state(litState());
    addBase(b, st);
    addBase(r, rst);
    b.addTriangles(floor(5), rt::identity(), {}, st);
    r.addTriangles(floor(-0.1), rt::identity(), {}, rst);
    rt::Mesh eye;
    eye.addPosition(0, 0, 0);
    eye.addPosition(0.5, 2, -3);
    eye.addPosition(-0.5, 2, -3);
    eye.triangles = {0, 1, 2};
    b.addTriangles(colored(eye, {0.2f, 0.9f, 0.2f, 1}), rt::identity(), {}, st);
    // The triangle's part in front of the near plane, cut by hand at z = -0.1.
    rt::Mesh cut;
    cut.addPosition(0.5 * 0.1 / 3, 2 * 0.1 / 3, -0.1);
    cut.addPosition(0.5, 2, -3);
    cut.addPosition(-0.5, 2, -3);
    cut.addPosition(-0.5 * 0.1 / 3, 2 * 0.1 / 3, -0.1);
    cut.addPolygon({0, 1, 2, 3});
    r.addTriangles(colored(cut, {0.2f, 0.9f, 0.2f, 1}), rt::identity(), {}, rst);
    c.stream = b.stream;
    c.reference = r.stream;
    cases.push_back(std::move(c));
  }
  {
    // Slivers (aspect 1e6) folded at 90 degrees, beside the base scene.
    Case c;
    c.name = "two slivers of aspect 1e6 on a shared edge";
    c.exact = false;  // thinner than a pixel: lines may or may not show them
    rt::StreamBuilder b(view);
    const uint32_t st = b.state(litState());
    addBase(b, st);
    rt::Mesh m;
    m.addPosition(-1, 1.5, -4);
    m.addPosition(1, 1.5, -4);
    m.addPosition(0, 1.5 + 1e-6, -4);
    m.addPosition(0, 1.5, -4 + 1e-6);
    m.triangles = {0, 1, 2, 1, 0, 3};
    b.addTriangles(colored(m, {1, 1, 1, 1}), rt::identity(), {}, st);
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // Zero-area (collinear, not axis-aligned) and degenerate (a repeated
    // corner) triangles in their own batch.
    Case c;
    c.name = "zero-area and degenerate triangles";
    rt::StreamBuilder b(view);
    const uint32_t st = b.state(litState());
    addBase(b, st);
    rt::Mesh m;
    m.addPosition(-1, 1.2, -4);
    m.addPosition(0.3, 1.6, -4.2);
    m.addPosition(1.6, 2.0, -4.4);  // on the line through the first two
    m.addPosition(0.5, 1.0, -4);
    m.triangles = {0, 1, 2, 0, 0, 3, 3, 3, 3, 1, 2, 1};
    b.addTriangles(colored(m, {1, 1, 1, 1}), rt::identity(), {}, st);
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // A heightfield with one corner NaN, one +Inf and one with w = 0: the
    // triangles through them are dropped. The reference leaves them out.
    Case c;
    c.name = "NaN, Inf and w = 0 positions";
    const rt::Mesh clean = colored(rt::heightfield(10, 10, 0.3), {0.8f, 0.8f, 0.8f, 1});
    const std::vector<uint32_t> bad = {12, 40, 75};
    rt::Mesh dirty = clean, rest = clean;
    dirty.w.assign(dirty.positions.size(), 1.0f);
    dirty.positions[bad[0]][1] = kNaN;
    dirty.positions[bad[1]][0] = kInf;
    dirty.w[bad[2]] = 0;
    rest.triangles.clear();
    for (size_t t = 0; t < clean.triangleCount(); ++t) {
      const uint32_t* q = &clean.triangles[3 * t];
      bool hit = false;
      for (uint32_t x : bad) hit = hit || q[0] == x || q[1] == x || q[2] == x;
      if (!hit) rest.triangles.insert(rest.triangles.end(), q, q + 3);
    }
    const rt::Mat4 mv = rt::translate(0, -0.3, -3.5) * rt::rotate(-55, 1, 0, 0);
    rt::StreamBuilder b(view), r(view);
    b.addTriangles(dirty, mv, {}, b.state(litState()));
    r.addTriangles(rest, mv, {}, r.state(litState()));
    c.stream = b.stream;
    c.reference = r.stream;
    cases.push_back(std::move(c));
  }
  {
    // A triangle whose finite corner overflows to Inf in eye space (3e38
    // under a scale of 10): dropped.
    Case c;
    c.name = "a corner that overflows in eye space (3e38 scaled by 10)";
    rt::StreamBuilder b(view);
    const uint32_t st = b.state(litState());
    addBase(b, st);
    rt::Mesh m;
    m.addPosition(0, 0.1, -0.4);
    m.addPosition(0.1, 0.1, -0.4);
    m.addPosition(3e38, 0.2, -0.4);
    m.triangles = {0, 1, 2};
    b.addTriangles(colored(m, {1, 1, 1, 1}), rt::scale(10, 10, 10), {}, st);
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // Normals NaN, Inf and zero on a few sphere vertices: the shading of the
    // triangles around them may change, never the coverage.
    Case c;
    c.name = "NaN, Inf and zero normals";
    c.exact = false;
    rt::Mesh m = sphere();
    m.normals[3] = {kNaN, 0, 1};
    m.normals[20] = {kInf, kInf, 0};
    m.normals[50] = {0, 0, 0};
    m.normals[80] = {1e-30f, 0, 0};
    rt::StreamBuilder b(view);
    b.addTriangles(m, sphereView(), {}, b.state(litState()));
    b.addTriangles(box(), boxView(), {}, b.state(litState()));
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  {
    // A singular modelview (z scaled by 0): the sphere flattened to a disc
    // facing the eye, every triangle zero-area in eye space along z. The
    // reference flattens it by 1e-3 instead.
    Case c;
    c.name = "singular modelview (z scaled by 0)";
    c.exact = false;
    rt::StreamBuilder b(view), r(view);
    b.addTriangles(sphere(), sphereView() * rt::scale(1, 1, 0), {}, b.state(litState()));
    r.addTriangles(sphere(), sphereView() * rt::scale(1, 1, 1e-3), {}, r.state(litState()));
    c.stream = b.stream;
    c.reference = r.stream;
    cases.push_back(std::move(c));
  }
  {
    // Mirrored data (x negated, the winding with it) under a mirroring
    // modelview: the eye-space scene is the base one.
    Case c;
    c.name = "mirrored data under a mirroring modelview";
    rt::Mesh s = sphere(), q = box();
    for (rt::Mesh* m : {&s, &q}) {
      for (auto& p : m->positions) p[0] = -p[0];
      for (auto& n : m->normals) n[0] = -n[0];
      for (size_t t = 0; t < m->triangleCount(); ++t) rt::flipTriangle(*m, t);
    }
    rt::StreamBuilder b(view);
    const uint32_t st = b.state(litState());
    b.addTriangles(s, sphereView() * rt::scale(-1, 1, 1), {}, st);
    b.addTriangles(q, boxView() * rt::scale(-1, 1, 1), {}, st);
    c.stream = b.stream;
    c.reference = base;
    cases.push_back(std::move(c));
  }
  return cases;
}

// Share of pixels that differ from the top-left one.
double coverage(const vk::Pixels& p) {
  if (p.rgba.size() < 4) return 0;
  uint64_t n = 0;
  for (size_t i = 0; i < p.rgba.size(); i += 4) n += std::memcmp(p.rgba.data() + i, p.rgba.data(), 4) != 0;
  return double(n) / double(p.rgba.size() / 4);
}

std::string fmtCount(uint64_t n) {
  const std::string d = std::to_string(n);
  std::string s;
  for (size_t i = 0; i < d.size(); ++i) {
    if (i && (d.size() - i) % 3 == 0) s += ',';
    s += d[i];
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  bool validate = false;
  uint32_t width = 320, height = 240;
  std::string images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--validate") validate = true;
    else if (a == "--size" && i + 1 < argc) {
      if (!vk::parseImageSize(argv[++i], width, height)) {
        std::fprintf(stderr, "restyle_bench_stability: bad size '%s' (WxH)\n", argv[i]);
        return 2;
      }
    } else if (a == "--images" && i + 1 < argc) images = argv[++i];
    else {
      std::fprintf(stderr, "usage: restyle_bench_stability [--validate] [--size WxH] [--images DIR]\n");
      return 2;
    }
  }
  const auto t0 = Clock::now();
  int failures = 0;
  std::vector<std::string> failure_lines;
  std::vector<std::string> known_lines;
  auto fail = [&](const std::string& what) {
    ++failures;
    failure_lines.push_back(what);
    std::fprintf(stderr, "restyle_bench_stability: check failed: %s\n", what.c_str());
  };
  // A departure of the image from the reference's: excused only where the
  // case names it as its known issue.
  auto departs = [&](const Case& c, const std::string& what) {
    if (c.known.empty()) return fail(what);
    known_lines.push_back(what);
    std::fprintf(stderr, "restyle_bench_stability: known issue: %s\n", what.c_str());
  };

  std::vector<std::unique_ptr<vk::Restyler>> restylers;
  for (const std::string& style : kStyles) {
    vk::RestylerOptions o;
    o.device.validate = validate;
    auto r = vk::Restyler::create(o);
    if (!r) {
      std::fprintf(stderr, "restyle_bench_stability: no Vulkan device: %s\n", r.error().str().c_str());
      return 1;
    }
    std::string error;
    if (!(*r)->setStyle(style, error)) {
      std::fprintf(stderr, "restyle_bench_stability: style %s: %s\n", style.c_str(), error.c_str());
      return 1;
    }
    restylers.push_back(std::move(*r));
  }
  if (!images.empty()) fs::create_directories(images);

  vk::RenderSettings settings;
  settings.width = width;
  settings.height = height;
  // Each style's image of an empty frame (its background, paper texture
  // and all): an image that differs from it in under 1% of the pixels is
  // blank.
  std::vector<vk::Pixels> empty(kStyles.size());
  for (size_t s = 0; s < kStyles.size(); ++s) {
    auto e = restylers[s]->render(rs::Stream{}, settings, empty[s]);
    if (!e) {
      std::fprintf(stderr, "restyle_bench_stability: style %s: an empty frame: %s\n", kStyles[s].c_str(),
                   e.error().str().c_str());
      return 1;
    }
  }
  auto blank = [&](size_t s, const vk::Pixels& img) {
    return !(restyle::testing::compareImages(img, empty[s], 8).share_over_8 >= 0.01);
  };

  const std::vector<Case> cases = makeCases();
  std::printf("Each case drawn at %ux%u by `Restyler::render` with %zu styles (", width, height, kStyles.size());
  for (size_t s = 0; s < kStyles.size(); ++s) std::printf("%s%s", s ? ", " : "", kStyles[s].c_str());
  std::printf(") and against its reference (the same eye-space scene in tame numbers, or without the primitives that "
              "must be dropped). Counts from the frame toon built (locations, triangles with the degenerate and "
              "zero-area ones among them, primitives dropped for NaN or Inf positions, edges, silhouettes, creases); "
              "*finite*: every float array of a frame built with all needs is free of NaN and Inf, and checkFrame "
              "passes. *coverage*: share of passthrough's pixels that are not the background, case / reference. "
              "Per style, the share of pixels with a channel off by more than 8 against the reference. *exact* "
              "cases must match within 1%% of the pixels in every style; the others keep passthrough's coverage "
              "within 3 points of the reference's. No image may be blank (under 1%% of its pixels off the "
              "style's image of an empty frame by more than 8).\n\n");
  std::printf("| case | locations | triangles (degenerate) | dropped | edges | silhouettes | creases | finite | "
              "coverage |");
  for (const std::string& s : kStyles) std::printf(" %s off |", s.c_str());
  std::printf(" exact | result |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |");
  for (size_t s = 0; s < kStyles.size(); ++s) std::printf(" ---: |");
  std::printf(" --- | --- |\n");

  for (size_t ci = 0; ci < cases.size(); ++ci) {
    const Case& c = cases[ci];
    const int failures_before = failures;
    const size_t known_before = known_lines.size();
    // The whole frame, every step: finite and sound.
    rs::Frame all;
    rs::BuildOptions o;
    o.needs = rs::kNeedAll;
    rs::buildFrame(c.stream, o, all);
    std::string where;
    const bool finite = rt::allFinite(all, &where);
    const std::string structure = rs::checkFrame(all);
    if (!finite) fail(c.name + ": not finite: " + where);
    if (!structure.empty()) fail(c.name + ": checkFrame: " + structure);

    std::vector<double> off(kStyles.size(), NAN);
    double cov = NAN, cov_ref = NAN;
    rs::Frame counts;
    for (size_t s = 0; s < kStyles.size(); ++s) {
      vk::Pixels img, ref;
      auto a = restylers[s]->render(c.stream, settings, img);
      if (!a) {
        fail(c.name + " " + kStyles[s] + ": render failed: " + a.error().str());
        continue;
      }
      if (kStyles[s] == "toon") counts = restylers[s]->frame();
      auto b = restylers[s]->render(c.reference, settings, ref);
      if (!b) {
        fail(c.name + " " + kStyles[s] + ": reference render failed: " + b.error().str());
        continue;
      }
      const auto d = restyle::testing::compareImages(img, ref, 8);
      off[s] = d.share_over_8;
      // A blank image is never excused (a known departure is one of an
      // image that shows something).
      if (blank(s, img)) fail(c.name + " " + kStyles[s] + ": the image is blank");
      if (blank(s, ref)) fail(c.name + " " + kStyles[s] + ": the reference image is blank");
      if (kStyles[s] == "passthrough") cov = coverage(img), cov_ref = coverage(ref);
      if (c.exact && d.share_over_8 > 0.01)
        departs(c, c.name + " " + kStyles[s] + ": " + std::to_string(100 * d.share_over_8) + "% of the pixels differ");
      if (!images.empty()) {
        std::string error;
        const std::string stem = (fs::path(images) / ("case" + std::to_string(ci) + "-" + kStyles[s])).string();
        vk::writePng(stem + ".png", img, error);
        vk::writePng(stem + "-reference.png", ref, error);
      }
    }
    if (std::isnan(cov)) fail(c.name + ": no passthrough image to measure the coverage of");
    else if (!(std::fabs(cov - cov_ref) <= 0.03))
      departs(c, c.name + ": coverage " + std::to_string(cov) + " against " + std::to_string(cov_ref));
    std::printf("| %s | %s | %s (%s) | %s | %s | %s | %s | %s | %.1f%% / %.1f%% |", c.name.c_str(),
                fmtCount(counts.locations.size()).c_str(), fmtCount(counts.triangles.size()).c_str(),
                fmtCount(counts.degenerate).c_str(), fmtCount(counts.dropped).c_str(),
                fmtCount(counts.edges.size()).c_str(), fmtCount(counts.silhouettes).c_str(),
                fmtCount(counts.creases).c_str(), finite && structure.empty() ? "yes" : "**no**", 100 * cov,
                100 * cov_ref);
    for (double v : off) std::printf(" %.2f%% |", 100 * v);
    std::printf(" %s | %s |\n", c.exact ? "yes" : "no",
                failures != failures_before        ? "**failed**"
                : known_lines.size() != known_before ? "**known issue** (below)"
                                                     : "ok");
  }
  uint32_t messages = 0;
  for (auto& r : restylers) messages += r->context().validationMessages();
  if (validate && messages) fail(std::to_string(messages) + " Vulkan validation messages");
  std::printf("\n%zu cases, %.1f s%s. ", cases.size(), std::chrono::duration<double>(Clock::now() - t0).count(),
              validate ? ", validation layer on" : "");
  for (const Case& c : cases)
    if (!c.known.empty())
      std::printf("Known issue, %s: %s; its departures from the reference (pixels off, coverage) do not fail the "
                  "run, its other checks do:\n\n",
                  c.name.c_str(), c.known.c_str());
  for (const std::string& l : known_lines) std::printf("- %s\n", l.c_str());
  if (!known_lines.empty()) std::printf("\n");
  if (failures) {
    std::printf("**%d checks failed**:\n\n", failures);
    for (const std::string& l : failure_lines) std::printf("- %s\n", l.c_str());
  } else {
    std::printf("Every check passed.\n");
  }
  return failures ? 1 : 0;
}
