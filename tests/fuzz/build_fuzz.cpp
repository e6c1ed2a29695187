// libFuzzer target for the Frame builder (scene/frame.h, buildFrame).
//
// The input describes a small valid Stream (see streamFrom): up to four
// batches of points, segments or triangles with up to 24 vertices each, any
// attributes, positions on a coarse lattice (so that points weld and edges
// are shared) or special values (NaN, +-Inf, 1e30, 3e38, denormals, -0) or
// raw float bits, indices anywhere in range, and modelviews and projections
// that are rotations, mirrors, non-uniform or singular scales, raw matrices,
// perspective with tiny near planes or orthographic. Then random needs, a
// crease threshold and a weld tolerance.
//
// buildFrame must give a frame that checkFrame() and the unit tests'
// invariant checker (tests/unit/frame_testing.h: indices in range, faces and
// edges agreeing, counts adding up, nothing NaN or Inf) accept; building it
// again through a FrameCache must give the same frame; clipScreenSegment
// must give finite window coordinates; turning the builder's shortcuts off
// must give the same frame, and so must building it again and again into
// one Frame through one cache while its view turns. Anything else aborts,
// so the fuzzer and the corpus replay report it.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "scene/build_hooks.h"
#include "scene/frame.h"
#include "scene/stream.h"
#include "tests/unit/frame_testing.h"

namespace {

using namespace restyle::scene;
namespace t = restyle::scene::testing;
using t::operator*;

[[noreturn]] void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "build_fuzz: %s%s%s\n", what, detail.empty() ? "" : ":\n", detail.c_str());
  std::abort();
}

// Takes fixed-width values from the front of the input; zeros once it runs out.
class Bytes {
 public:
  Bytes(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  template <class T>
  T get() {
    T v{};
    const size_t k = n_ < sizeof v ? n_ : sizeof v;
    if (k) std::memcpy(&v, p_, k);
    p_ += k;
    n_ -= k;
    return v;
  }
  uint8_t byte() { return get<uint8_t>(); }

 private:
  const uint8_t* p_;
  size_t n_;
};

// A coordinate: mostly on a lattice of halves in [-2, 2], sometimes special.
float coordinate(Bytes& in) {
  const uint8_t code = in.byte();
  if (code < 200) return float(int(code % 9) - 4) * 0.5f;
  switch (code) {
    case 200: return std::numeric_limits<float>::quiet_NaN();
    case 201: return std::numeric_limits<float>::infinity();
    case 202: return -std::numeric_limits<float>::infinity();
    case 203: return 1e30f;
    case 204: return -1e30f;
    case 205: return 1e-30f;
    case 206: return 3e38f;
    case 207: return std::numeric_limits<float>::denorm_min();
    case 208: return -0.0f;
    case 209: return 1e-7f;  // a hair off the lattice
    default: {
      // A lattice point nudged by up to a few hundred ulps, or raw bits.
      if (code < 240) return std::nextafter(float(int(code % 9) - 4) * 0.5f, 10.0f) + float(code - 210) * 1e-7f;
      return in.get<float>();
    }
  }
}

// A matrix entry for a "raw" matrix: finite, moderate.
float entry(Bytes& in) { return float(int(in.byte()) - 128) / 32.0f; }

t::Mat4 modelview(Bytes& in) {
  const uint8_t mode = in.byte();
  const double angle = in.byte() * (360.0 / 256.0);
  const double ax = int(in.byte()) - 128, ay = int(in.byte()) - 128, az = int(in.byte()) - 127;
  const double s = std::pow(10.0, double(int(in.byte() % 17) - 8) / 2.0);  // 1e-4 .. 1e4
  const t::Mat4 base = t::translate(0, 0, -6.0 * s);
  switch (mode % 6) {
    case 0: return t::translate(0, 0, -6);
    case 1: return base * t::rotate(angle, ax, ay, az) * t::scale(s, s, s);
    case 2: return base * t::rotate(angle, ax, ay, az) * t::scale(-s, s, s);  // mirrored
    case 3: return base * t::scale(s, s * 3, s / 7);                         // non-uniform
    case 4: return base * t::scale(s, s, 0);                                 // singular
    default: {
      t::Mat4 m{};
      for (float& x : m) x = entry(in);
      return m;
    }
  }
}

t::Mat4 projection(Bytes& in) {
  const uint8_t mode = in.byte();
  const double near = std::pow(10.0, -double(in.byte() % 8));  // 1 .. 1e-7
  switch (mode % 4) {
    case 0: return t::perspective(60, 4.0 / 3.0, 0.1, 100);
    case 1: return t::perspective(10 + mode % 150, 1.0, near, 1e4);
    case 2: return t::ortho(-4, 4, -3, 3, -100, 100);
    default: {
      t::Mat4 m{};
      for (float& x : m) x = entry(in);
      return m;
    }
  }
}

struct Input {
  Stream stream;
  BuildOptions options;
};

Input streamFrom(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  Input out;
  Stream& s = out.stream;
  const uint8_t shape = in.byte();
  const uint32_t batches = 1 + (shape & 3), transforms = 1 + ((shape >> 2) & 3);
  out.options.needs = in.get<uint16_t>() & kNeedAll;
  out.options.crease_degrees = in.byte() * (180.0 / 255.0);
  const uint8_t tol = in.byte();
  out.options.weld_tolerance = tol == 255 ? 0.0 : std::pow(10.0, -double(tol % 10));

  for (uint32_t i = 0; i < transforms; ++i) {
    Transform tr;
    tr.modelview = modelview(in);
    tr.projection = projection(in);
    tr.viewport = {int32_t(in.byte()) - 64, int32_t(in.byte()), 1 + in.get<uint16_t>() % 2048, 1 + in.get<uint16_t>() % 2048};
    const uint8_t dr = in.byte();
    tr.depth_range = dr < 200 ? std::array<float, 2>{0.0f, 1.0f} : std::array<float, 2>{float(dr - 200) / 56.0f, 1.0f};
    s.transforms.push_back(tr);
  }
  s.states.push_back(RenderState{});

  for (uint32_t i = 0; i < batches; ++i) {
    Batch b;
    b.primitive = Primitive(in.byte() % kPrimitiveCount);
    const uint8_t a = in.byte();
    b.attribs = ((a & 1) ? kAttribNormal : 0u) | ((a & 2) ? kAttribColor : 0u) | ((a & 4) ? kAttribEdgeFlag : 0u) |
                ((a & 8) ? kAttribTexCoord0 : 0u) | ((a & 16) ? kAttribSecondaryColor : 0u);
    b.vertex_count = 1 + in.byte() % 24;
    const uint32_t per = b.primitive == Primitive::Triangles ? 3 : b.primitive == Primitive::Lines ? 2 : 1;
    b.index_count = per * (in.byte() % 32);
    b.transform = in.byte() % transforms;
    const uint8_t src = in.byte();
    b.source = {SourceKind(src % kSourceKindCount), uint32_t((src >> 2) % 3), uint32_t((src >> 4) % 3)};
    b.data_offset = s.data.size();
    b.index_offset = s.indices.size();
    const VertexLayout l = layoutOf(b.attribs);
    for (uint32_t v = 0; v < b.vertex_count; ++v) {
      const size_t at = s.data.size();
      s.data.resize(at + l.stride, 0.0f);
      float* p = s.data.data() + at;
      for (int k = 0; k < 3; ++k) p[k] = coordinate(in);
      const uint8_t w = in.byte();
      p[3] = w < 230 ? 1.0f : w < 240 ? 2.0f : w < 245 ? 0.0f : w < 250 ? -1.0f : coordinate(in);
      // Attributes: lattice values and the odd special, like positions.
      for (uint32_t k = 4; k < l.stride; ++k) p[k] = coordinate(in);
    }
    for (uint32_t k = 0; k < b.index_count; ++k) s.indices.push_back(in.byte() % b.vertex_count);
    s.batches.push_back(b);
  }
  s.frame = in.byte();
  return out;
}

void checkClip(const Stream& s, const Frame& f) {
  if (!(f.computed & kNeedScreen) || f.vertices.empty()) return;
  const uint32_t n = uint32_t(f.vertices.size());
  for (uint32_t k = 0; k < 16; ++k) {
    const uint32_t v0 = (k * 7) % n, v1 = (k * 13 + 1) % n;
    std::array<float, 3> a{}, b{};
    if (clipScreenSegment(s, f, v0, v1, a, b))
      for (int j = 0; j < 3; ++j)
        if (!std::isfinite(a[j]) || !std::isfinite(b[j])) fail("clipScreenSegment gave a non-finite point");
  }
  for (const Segment& sg : f.segments) {
    std::array<float, 3> a{}, b{};
    if (clipScreenSegment(s, f, sg.v[0], sg.v[1], a, b))
      for (int j = 0; j < 3; ++j)
        if (!std::isfinite(a[j]) || !std::isfinite(b[j])) fail("clipScreenSegment gave a non-finite point");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Input in = streamFrom(data, size);
  const std::string why = validate(in.stream);
  if (!why.empty()) fail("the harness built an invalid stream", why);

  Frame f;
  buildFrame(in.stream, in.options, f);
  const std::string problems = t::soundness(in.stream, f, in.options);
  if (!problems.empty()) fail("unsound frame", problems);
  checkClip(in.stream, f);

  // Through a cache, twice: the same frame, whatever was reused.
  FrameCache cache(size_t(1) << 16);
  for (int round = 0; round < 2; ++round) {
    Frame c;
    buildFrame(in.stream, in.options, c, &cache);
    const std::string diff = t::diffFrames(f, c);
    if (!diff.empty()) fail(round ? "a cached rebuild differs" : "a build through a cache differs", diff);
  }

  // Without the shortcuts (every object welded in eye space): the same
  // frame, array for array.
  restyle::scene::setBuildShortcuts(false);
  Frame full;
  buildFrame(in.stream, in.options, full);
  restyle::scene::setBuildShortcuts(true);
  if (const std::string diff = t::diffFrames(full, f); !diff.empty()) fail("the shortcuts change the frame", diff);

  // One Frame built again and again through one cache, as a frame loop
  // does: unchanged, with the view turned (only matrices changed), and
  // back; each equal to a fresh build.
  Stream turned = in.stream;
  for (Transform& x : turned.transforms) x.modelview = t::rotate(17, 0.2, 1, 0.1) * x.modelview;
  Frame loop;
  FrameCache loop_cache(size_t(1) << 16);
  const Stream* sequence[4] = {&in.stream, &in.stream, &turned, &in.stream};
  for (int k = 0; k < 4; ++k) {
    buildFrame(*sequence[k], in.options, loop, &loop_cache);
    Frame fresh;
    buildFrame(*sequence[k], in.options, fresh);
    if (const std::string diff = t::diffFrames(fresh, loop); !diff.empty())
      fail("a frame built again into the same Frame differs", diff);
  }
  return 0;
}
