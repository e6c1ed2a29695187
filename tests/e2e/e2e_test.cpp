// End-to-end tests: the GL test programs (tests/apps/) and glxgears run
// natively, under the preloaded layer in passthrough, and under
// `restyle capture`; the captured Streams are checked against what each
// program documents it draws (the table at the top of each app's source),
// and `restyle info --json` against the capture.
//
// Contract used here (the comments at the top of tests/apps/*.c give the
// per-program numbers):
//   - passthrough (LD_PRELOAD=librestyle.so alone) changes neither the image
//     nor the program's stdout (its glGetError results);
//   - `restyle capture -o F.rsf -- APP ARGS` exits 0, leaves the image and
//     the program's stdout lines unchanged (the CLI may add lines of its
//     own) and writes every frame: OSMesa programs get one frame per
//     glFinish, no empty frames; a swap right after a frame ended by
//     glReadPixels makes no empty frame;
//   - primitives are decomposed the GL way, vertex counts follow the rules
//     in the apps' comments, source kinds are immediate / client_array /
//     buffer_object / display_list, every GL type becomes float with the GL
//     conversions (ubyte c -> c/255, byte c -> (2c+1)/255, ...), positions
//     keep their w;
//   - Stream::context numbers contexts from 1 in creation order;
//   - entry points reached through OSMesaGetProcAddress and through
//     dlopen + dlsym are recorded like direct calls;
//   - `restyle info --json` prints {"frames": [...]}, each frame with the
//     numbers scene::statsOf gives: "batches", "vertices", "primitives"
//     {points, lines, triangles}, "sources" {immediate, client_array,
//     buffer_object, display_list} (batch counts) and "distinct_modelviews",
//     and "clear_color": the Stream's clear colour, null when not cleared;
//   - a frame's Stream carries the glClearColor of its first colour clear
//     (the demo's 0.86 0.89 0.93 1, each context its own).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scene/rsf.h"
#include "scene/stream.h"
#include "tests/e2e/process.h"

#ifndef RESTYLE_LIB_DIR
#error "RESTYLE_LIB_DIR must be defined (the build's lib directory)"
#endif

namespace restyle::e2e {
namespace {

using scene::Batch;
using scene::FrameEnd;
using scene::Primitive;
using scene::SourceKind;
using scene::Stream;
using scene::StreamStats;

constexpr double kTimeout = 30.0;  // hard limit for every child process, seconds

std::string layerPath() { return std::string(RESTYLE_LIB_DIR) + "/librestyle.so"; }
// LD_PRELOAD for passthrough: the layer alone (after the ASan runtime in
// sanitizer builds, which the top-level CMakeLists.txt names).
std::string preloadValue() {
#ifdef RESTYLE_ASAN_RUNTIME
  return std::string(RESTYLE_ASAN_RUNTIME) + ":" + layerPath();
#else
  return layerPath();
#endif
}

// ---------------------------------------------------------------- images

struct Ppm {
  int w = 0, h = 0;
  bool valid = false;
};

Ppm parsePpm(const std::string& bytes) {
  Ppm p;
  int maxval = 0, consumed = 0;
  if (std::sscanf(bytes.c_str(), "P6 %d %d %d%n", &p.w, &p.h, &maxval, &consumed) != 3) return p;
  if (maxval != 255 || p.w <= 0 || p.h <= 0) return p;
  p.valid = bytes.size() == size_t(consumed) + 1 + size_t(p.w) * size_t(p.h) * 3;
  return p;
}

// Describes where two byte strings first differ, for failure messages.
std::string firstDifference(const std::string& a, const std::string& b) {
  std::ostringstream s;
  s << "sizes " << a.size() << " and " << b.size();
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i)
    if (a[i] != b[i]) {
      s << ", first difference at byte " << i;
      return s.str();
    }
  return s.str();
}

// True when every line of `lines` appears in `text` in the same order
// (other lines may come in between).
bool linesInOrder(const std::string& lines, const std::string& text) {
  std::istringstream want(lines), have(text);
  std::string w, h;
  while (std::getline(want, w)) {
    bool found = false;
    while (std::getline(have, h))
      if (h == w) {
        found = true;
        break;
      }
    if (!found) return false;
  }
  return true;
}

// ---------------------------------------------------------------- streams

struct FrameExpect {
  uint64_t points = 0, lines = 0, triangles = 0, vertices = 0;
  std::set<SourceKind> sources;
};

std::set<SourceKind> sourcesOf(const StreamStats& st) {
  std::set<SourceKind> s;
  for (uint32_t k = 0; k < scene::kSourceKindCount; ++k)
    if (st.batches_by_source[k]) s.insert(SourceKind(k));
  return s;
}

std::string sourceNames(const std::set<SourceKind>& s) {
  std::string out;
  for (SourceKind k : s) out += std::string(out.empty() ? "" : ",") + scene::sourceKindName(k);
  return "{" + out + "}";
}

void expectFrame(const Stream& s, const FrameExpect& e, size_t index) {
  SCOPED_TRACE("frame " + std::to_string(index));
  const StreamStats st = scene::statsOf(s);
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Points)], e.points) << "points";
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Lines)], e.lines) << "line segments";
  EXPECT_EQ(st.primitives[uint32_t(Primitive::Triangles)], e.triangles) << "triangles";
  EXPECT_EQ(st.vertices, e.vertices) << "vertices";
  EXPECT_EQ(sourceNames(sourcesOf(st)), sourceNames(e.sources)) << "source kinds present";
  EXPECT_EQ(scene::validate(s), "");
}

// Primitive counts of the batches that satisfy pred.
struct Counts {
  uint64_t points = 0, lines = 0, triangles = 0, vertices = 0, batches = 0;
};
Counts countWhere(const Stream& s, const std::function<bool(const Batch&)>& pred) {
  Counts c;
  static constexpr uint32_t kPer[3] = {1, 2, 3};
  for (const Batch& b : s.batches) {
    if (!pred(b)) continue;
    const uint64_t n = b.index_count / kPer[uint32_t(b.primitive)];
    if (b.primitive == Primitive::Points) c.points += n;
    if (b.primitive == Primitive::Lines) c.lines += n;
    if (b.primitive == Primitive::Triangles) c.triangles += n;
    c.vertices += b.vertex_count;
    c.batches++;
  }
  return c;
}

bool lit(const Stream& s, const Batch& b) {
  return b.state < s.states.size() && (s.states[b.state].enables & scene::kEnableLighting);
}

const scene::Transform* transformOf(const Stream& s, const Batch& b) {
  return b.transform < s.transforms.size() ? &s.transforms[b.transform] : nullptr;
}

// One vertex of a batch, with accessors for its attributes.
struct VertexRef {
  const Stream* s = nullptr;
  const Batch* b = nullptr;
  const float* v = nullptr;
  scene::VertexLayout layout;
  bool has(uint32_t attrib) const { return (b->attribs & attrib) != 0; }
  const float* color() const { return layout.color >= 0 ? v + layout.color : nullptr; }
  const float* normal() const { return layout.normal >= 0 ? v + layout.normal : nullptr; }
  const float* secondary() const { return layout.secondary_color >= 0 ? v + layout.secondary_color : nullptr; }
  const float* texcoord(uint32_t unit) const { return layout.texcoord[unit] >= 0 ? v + layout.texcoord[unit] : nullptr; }
  const scene::Transform* transform() const { return transformOf(*s, *b); }
};

bool near(float a, float b, float tol) { return std::fabs(a - b) <= tol * std::max(1.0f, std::fabs(b)); }

// Every vertex of the stream whose object-space position is pos (x, y, z, w).
std::vector<VertexRef> findVertices(const Stream& s, std::array<float, 4> pos, float tol = 1e-4f) {
  std::vector<VertexRef> found;
  for (const Batch& b : s.batches) {
    const scene::VertexLayout l = scene::layoutOf(b.attribs);
    const uint64_t end = b.data_offset + uint64_t(b.vertex_count) * l.stride;
    if (end > s.data.size()) continue;  // validate() reports it
    for (uint32_t i = 0; i < b.vertex_count; ++i) {
      const float* v = s.data.data() + b.data_offset + uint64_t(i) * l.stride;
      if (near(v[0], pos[0], tol) && near(v[1], pos[1], tol) && near(v[2], pos[2], tol) && near(v[3], pos[3], tol))
        found.push_back({&s, &b, v, l});
    }
  }
  return found;
}

// Whether any index of the vertex's batch refers to it.
bool referenced(const VertexRef& r) {
  const uint32_t i = uint32_t((r.v - (r.s->data.data() + r.b->data_offset)) / r.layout.stride);
  const uint32_t* idx = r.s->batchIndices(*r.b);
  return std::find(idx, idx + r.b->index_count, i) != idx + r.b->index_count;
}

// The one vertex at pos; fails the test (and returns nullopt) unless there is exactly one.
std::optional<VertexRef> uniqueVertex(const Stream& s, std::array<float, 4> pos) {
  const auto all = findVertices(s, pos);
  EXPECT_EQ(all.size(), 1u) << "vertices at (" << pos[0] << ", " << pos[1] << ", " << pos[2] << ", " << pos[3] << ")";
  if (all.size() != 1) return std::nullopt;
  return all[0];
}

testing::AssertionResult valuesNear(const float* got, std::vector<float> want, float tol = 1e-4f) {
  if (!got) return testing::AssertionFailure() << "attribute absent";
  std::ostringstream g, w;
  bool ok = true;
  for (size_t i = 0; i < want.size(); ++i) {
    g << (i ? ", " : "") << got[i];
    w << (i ? ", " : "") << want[i];
    if (!near(got[i], want[i], tol)) ok = false;
  }
  if (ok) return testing::AssertionSuccess();
  return testing::AssertionFailure() << "got (" << g.str() << "), want (" << w.str() << ")";
}

testing::AssertionResult translationIs(const scene::Transform* t, float x, float y, float z) {
  if (!t) return testing::AssertionFailure() << "no transform";
  return valuesNear(t->modelview.data() + 12, {x, y, z});
}

bool isIdentity(const std::array<float, 16>& m) {
  for (int i = 0; i < 16; ++i)
    if (!near(m[i], (i % 5 == 0) ? 1.0f : 0.0f, 1e-6f)) return false;
  return true;
}

// glOrtho(0, w, 0, h, -100, 100), column-major.
std::array<float, 16> orthoPixels(float w, float h) {
  std::array<float, 16> m{};
  m[0] = 2.0f / w;
  m[5] = 2.0f / h;
  m[10] = -2.0f / 200.0f;
  m[12] = -1.0f;
  m[13] = -1.0f;
  m[14] = 0.0f;
  m[15] = 1.0f;
  return m;
}

std::set<std::pair<uint32_t, uint32_t>> sourcesOfKind(const Stream& s, SourceKind k) {
  std::set<std::pair<uint32_t, uint32_t>> ids;
  for (const Batch& b : s.batches)
    if (b.source.kind == k) ids.insert({b.source.id, b.source.version});
  return ids;
}

// ---------------------------------------------------------------- fixture

struct AppRun {
  ProcResult proc;
  std::string ppm;
  // Under LD_PRELOAD: whether the layer loaded (ld.so only warns when a
  // preload fails, and the program then runs as without it), and what it
  // logged. The layer opens RESTYLE_LOG (creating it) when it loads, in its
  // constructor, before any GL call.
  bool layer_loaded = false;
  std::string layer_log;
};

class E2E : public testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(tmp_.path().empty()) << "cannot create a temporary directory"; }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("restyle e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }

  // Extra environment for every child (DISPLAY in the GLX fixture).
  virtual std::vector<EnvVar> baseEnv() const { return {}; }

  std::vector<EnvVar> env(std::vector<EnvVar> more = {}) const {
    std::vector<EnvVar> e = testEnvironment();
    const std::vector<EnvVar> base = baseEnv();
    e.insert(e.end(), base.begin(), base.end());
    e.insert(e.end(), more.begin(), more.end());
    return e;
  }

  // Runs an app directly; with preload, under LD_PRELOAD=librestyle.so.
  AppRun runApp(const std::string& app, const std::string& tag, bool preload) {
    AppRun r;
    const std::string ppm = tmp_.file(app + "-" + tag + ".ppm");
    const std::string log = tmp_.file(app + "-" + tag + ".log");
    std::vector<EnvVar> e = preload ? env({{"LD_PRELOAD", preloadValue()}, {"RESTYLE_LOG", log}}) : env();
    r.proc = run({binPath(app), ppm}, e, kTimeout);
    readFile(ppm, r.ppm);
    r.layer_loaded = preload && readFile(log, r.layer_log);
    return r;
  }

  // Fails unless the layer loaded into the run, and logged nothing.
  static void expectLayerLoaded(const AppRun& r, const std::string& app) {
    EXPECT_TRUE(r.layer_loaded) << app << ": the layer did not load (no RESTYLE_LOG file); stderr:\n" << r.proc.err;
    EXPECT_EQ(r.layer_log, "") << app << ": the layer logged in passthrough";
  }

  // (a) native and passthrough runs give the same image and stdout.
  void checkPassthrough(const std::string& app, int w, int h) {
    ASSERT_TRUE(fileExists(binPath(app))) << binPath(app) << " is not built";
    ASSERT_TRUE(fileExists(layerPath())) << layerPath() << " is not built";
    const AppRun native = runApp(app, "native", false);
    ASSERT_TRUE(native.proc.ok()) << app << " natively: " << native.proc.describe() << "\n" << native.proc.err;
    const Ppm p = parsePpm(native.ppm);
    ASSERT_TRUE(p.valid) << app << " wrote no valid PPM";
    EXPECT_EQ(p.w, w);
    EXPECT_EQ(p.h, h);
    EXPECT_NE(native.proc.out.find("glGetError"), std::string::npos) << "no checkpoints printed";

    const AppRun pre = runApp(app, "preload", true);
    ASSERT_TRUE(pre.proc.ok()) << app << " under LD_PRELOAD: " << pre.proc.describe() << "\n" << pre.proc.err;
    expectLayerLoaded(pre, app);
    EXPECT_TRUE(pre.ppm == native.ppm) << "image differs in passthrough: " << firstDifference(native.ppm, pre.ppm);
    EXPECT_EQ(pre.proc.out, native.proc.out) << "stdout (glGetError results) differs in passthrough";
  }

  // (b) captures an app; checks exit status, image, stdout, the file and
  // validate(); returns the frames (empty on failure).
  std::vector<Stream> capture(const std::string& app, std::vector<std::string> cli_extra = {}) {
    std::vector<Stream> frames;
    EXPECT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
    const AppRun native = runApp(app, "native", false);
    EXPECT_TRUE(native.proc.ok()) << app << " natively: " << native.proc.describe() << "\n" << native.proc.err;
    if (!native.proc.ok()) return frames;

    const std::string rsf = tmp_.file(app + ".rsf");
    const std::string ppm = tmp_.file(app + "-capture.ppm");
    std::vector<std::string> argv = {cliPath(), "capture", "-o", rsf};
    argv.insert(argv.end(), cli_extra.begin(), cli_extra.end());
    argv.insert(argv.end(), {"--", binPath(app), ppm});
    const ProcResult cap = run(argv, env(), kTimeout);
    EXPECT_TRUE(cap.ok()) << "restyle capture " << app << ": " << cap.describe() << "\nstderr:\n" << cap.err;
    std::string image;
    readFile(ppm, image);
    EXPECT_TRUE(image == native.ppm) << "image differs under capture: " << firstDifference(native.ppm, image);
    EXPECT_TRUE(linesInOrder(native.proc.out, cap.out))
        << "the program's stdout (glGetError results) differs under capture:\nnative:\n"
        << native.proc.out << "capture:\n" << cap.out;
    for (const std::string& name : tmp_.list())
      EXPECT_EQ(name.find(".rsf.tmp"), std::string::npos) << "temporary capture file left behind: " << name;

    std::string error;
    const bool loaded = scene::loadCapture(rsf, frames, error);
    EXPECT_TRUE(loaded) << error;
    for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(scene::validate(frames[i]), "") << "frame " << i;
    if (loaded) rsf_ = rsf;
    return frames;
  }

  // (d) `restyle info RSF --json` agrees with the loaded frames.
  void checkInfoJson(const std::vector<Stream>& frames) {
    ASSERT_FALSE(rsf_.empty()) << "no capture to inspect";
    const ProcResult info = run({cliPath(), "info", rsf_, "--json"}, env(), kTimeout);
    ASSERT_TRUE(info.ok()) << "restyle info --json: " << info.describe() << "\n" << info.err;
    const nlohmann::json j = nlohmann::json::parse(info.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "stdout is not JSON:\n" << info.out;
    ASSERT_TRUE(j.is_object());
    ASSERT_TRUE(j.contains("frames") && j["frames"].is_array()) << j.dump(2);
    ASSERT_EQ(j["frames"].size(), frames.size());
    static const char* const kPrim[3] = {"points", "lines", "triangles"};
    static const char* const kSrc[4] = {"immediate", "client_array", "buffer_object", "display_list"};
    for (size_t i = 0; i < frames.size(); ++i) {
      SCOPED_TRACE("info frame " + std::to_string(i));
      const nlohmann::json& f = j["frames"][i];
      const StreamStats st = scene::statsOf(frames[i]);
      ASSERT_TRUE(f.is_object());
      for (const char* key : {"batches", "stream_vertices", "primitives", "sources", "distinct_modelviews"})
        ASSERT_TRUE(f.contains(key)) << "missing \"" << key << "\": " << f.dump();
      ASSERT_TRUE(f["batches"].is_number_integer());
      EXPECT_EQ(f["batches"].get<uint64_t>(), st.batches);
      ASSERT_TRUE(f["stream_vertices"].is_number_integer());
      EXPECT_EQ(f["stream_vertices"].get<uint64_t>(), st.vertices);
      ASSERT_TRUE(f["primitives"].is_object());
      for (uint32_t k = 0; k < 3; ++k) {
        ASSERT_TRUE(f["primitives"].contains(kPrim[k]) && f["primitives"][kPrim[k]].is_number_integer()) << kPrim[k];
        EXPECT_EQ(f["primitives"][kPrim[k]].get<uint64_t>(), st.primitives[k]) << kPrim[k];
      }
      ASSERT_TRUE(f["sources"].is_object());
      for (uint32_t k = 0; k < 4; ++k) {
        ASSERT_TRUE(f["sources"].contains(kSrc[k]) && f["sources"][kSrc[k]].is_number_integer()) << kSrc[k];
        EXPECT_EQ(f["sources"][kSrc[k]].get<uint64_t>(), st.batches_by_source[k]) << "batches from " << kSrc[k];
      }
      ASSERT_TRUE(f["distinct_modelviews"].is_number_integer());
      EXPECT_EQ(f["distinct_modelviews"].get<uint64_t>(), st.distinct_modelviews);
      ASSERT_TRUE(f.contains("clear_color")) << f.dump();
      if (!frames[i].cleared) {
        EXPECT_TRUE(f["clear_color"].is_null()) << f["clear_color"].dump();
      } else {
        ASSERT_TRUE(f["clear_color"].is_array() && f["clear_color"].size() == 4) << f["clear_color"].dump();
        for (size_t k = 0; k < 4; ++k) {
          ASSERT_TRUE(f["clear_color"][k].is_number()) << f["clear_color"].dump();
          EXPECT_EQ(float(f["clear_color"][k].get<double>()), frames[i].clear_color[k]) << "clear_color[" << k << "]";
        }
      }
    }
  }

  TempDir tmp_;
  std::string rsf_;
};

// Frames all ended by glFinish, numbered in increasing order.
void expectFinishFrames(const std::vector<Stream>& frames) {
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].end, FrameEnd::Finish) << "frame " << i << " ended by " << scene::frameEndName(frames[i].end);
    if (i) {
      EXPECT_GT(frames[i].frame, frames[i - 1].frame) << "frame numbers increase";
    }
  }
}

// Every batch of the frame is drawn with the identity modelview and the
// 128x96 pixel ortho projection and viewport.
void expectPixelTransforms(const Stream& s, int w = 128, int h = 96) {
  const auto ortho = orthoPixels(float(w), float(h));
  for (size_t i = 0; i < s.batches.size(); ++i) {
    const scene::Transform* t = transformOf(s, s.batches[i]);
    ASSERT_NE(t, nullptr);
    EXPECT_TRUE(isIdentity(t->modelview)) << "batch " << i << " modelview";
    for (int k = 0; k < 16; ++k) EXPECT_TRUE(near(t->projection[k], ortho[k], 1e-5f)) << "batch " << i << " projection[" << k << "]";
    EXPECT_EQ(t->viewport, (std::array<int32_t, 4>{0, 0, w, h})) << "batch " << i;
  }
}

const SourceKind kImm = SourceKind::Immediate, kClient = SourceKind::ClientArray, kVbo = SourceKind::BufferObject,
                 kList = SourceKind::DisplayList;

// ================================================================ OSMesa apps

TEST_F(E2E, ImmediatePassthrough) { checkPassthrough("app_immediate", 128, 96); }

TEST_F(E2E, ImmediateCapture) {
  const auto frames = capture("app_immediate");
  ASSERT_EQ(frames.size(), 1u);
  expectFinishFrames(frames);
  const Stream& f = frames[0];
  expectFrame(f, {6, 10, 37, 94, {kImm}}, 0);
  expectPixelTransforms(f);

  // Kinds that must be separate batches: one per primitive kind at least,
  // lit and unlit apart.
  EXPECT_GE(f.batches.size(), 4u);
  const Counts lit_part = countWhere(f, [&](const Batch& b) { return lit(f, b); });
  EXPECT_EQ(lit_part.triangles, 6u) << "lit triangles (P13, P14)";
  EXPECT_EQ(lit_part.vertices, 14u) << "lit vertices (P13, P14)";
  EXPECT_EQ(lit_part.points + lit_part.lines, 0u);

  // The first vertex of the frame: glColor3ub(255, 128, 0), glVertex2i(6, 84).
  ASSERT_FALSE(f.batches.empty());
  {
    const Batch& b = f.batches[0];
    EXPECT_EQ(b.primitive, Primitive::Points);
    ASSERT_GT(b.vertex_count, 0u);
    const float* v = f.vertices(b);
    EXPECT_TRUE(valuesNear(v, {6, 84, 0, 1}));
    ASSERT_TRUE(b.attribs & scene::kAttribColor);
    EXPECT_TRUE(valuesNear(v + scene::layoutOf(b.attribs).color, {1.0f, 128 / 255.0f, 0, 1}));
  }
  if (auto v = uniqueVertex(f, {40, 78, 0, 1})) {  // glColor3b(100, 50, 0)
    EXPECT_EQ(v->b->primitive, Primitive::Lines);
    EXPECT_TRUE(valuesNear(v->color(), {201 / 255.0f, 101 / 255.0f, 1 / 255.0f, 1}));
  }
  for (const VertexRef& v : findVertices(f, {48, 84, 0, 1}))  // the incomplete 7th GL_LINES vertex
    EXPECT_FALSE(referenced(v)) << "a dropped vertex is no segment's end";
  if (auto v = uniqueVertex(f, {140, 160, 0, 2})) {  // glVertex4f, w kept
    EXPECT_EQ(v->b->primitive, Primitive::Lines);
  }
  if (auto v = uniqueVertex(f, {100, 28, 0, 1})) {  // glArrayElement(0)
    EXPECT_EQ(v->b->source.kind, kImm);
    EXPECT_TRUE(valuesNear(v->color(), {1, 0, 1, 1}));
  }
  if (auto v = uniqueVertex(f, {4, 2, 0, 1})) {  // glNormal3b(0, 0, 127)
    EXPECT_TRUE(lit(f, *v->b));
    EXPECT_TRUE(valuesNear(v->normal(), {1 / 255.0f, 1 / 255.0f, 1.0f}));
  }
  if (auto v = uniqueVertex(f, {68, 2, 0, 1})) {  // P14's first vertex
    EXPECT_TRUE(valuesNear(v->texcoord(0), {0.25f, 0.75f, 0, 1}));
    EXPECT_TRUE(valuesNear(v->texcoord(1), {0.5f, 0.125f, 0, 1}));
    EXPECT_TRUE(valuesNear(v->secondary(), {1, 0, 0}));
    EXPECT_TRUE(valuesNear(v->color(), {0.9f, 0.8f, 0.1f, 1}));
  }
  // glRect*: four 2-triangle rectangles, e.g. glRecti(68, 26, 78, 35).
  for (std::array<float, 4> corner : {std::array<float, 4>{68, 26, 0, 1}, {78, 26, 0, 1}, {78, 35, 0, 1}, {68, 35, 0, 1}})
    if (auto v = uniqueVertex(f, corner)) {
      EXPECT_EQ(v->b->primitive, Primitive::Triangles);
    }
  checkInfoJson(frames);
}

TEST_F(E2E, ListsPassthrough) { checkPassthrough("app_lists", 128, 96); }

TEST_F(E2E, ListsCapture) {
  const auto frames = capture("app_lists");
  ASSERT_EQ(frames.size(), 2u);
  expectFinishFrames(frames);
  expectFrame(frames[0], {20, 6, 12, 53, {kImm, kList}}, 0);
  expectFrame(frames[1], {6, 6, 6, 27, {kImm, kList}}, 1);

  // Immediate mode is only the border (a 4-segment line loop).
  for (size_t i = 0; i < 2; ++i) {
    const Counts imm = countWhere(frames[i], [](const Batch& b) { return b.source.kind == kImm; });
    EXPECT_EQ(imm.lines, 4u) << "frame " << i;
    EXPECT_EQ(imm.points + imm.triangles, 0u) << "frame " << i;
    EXPECT_EQ(imm.vertices, 4u) << "frame " << i;
  }
  // 17 modelviews in frame 0 (10 from the marching list E), 8 in frame 1.
  EXPECT_EQ(scene::statsOf(frames[0]).distinct_modelviews, 17u);
  EXPECT_EQ(scene::statsOf(frames[1]).distinct_modelviews, 8u);

  // List B: lit, its material, its matrix (T(60,60) via C, T(112,14) via glCallLists).
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Stream& f = frames[i];
    const Counts lit_part = countWhere(f, [&](const Batch& b) { return lit(f, b); });
    EXPECT_EQ(lit_part.triangles, i == 0 ? 2u : 1u);
    EXPECT_EQ(lit_part.vertices, i == 0 ? 6u : 3u);
    std::vector<std::pair<float, float>> where;
    for (const Batch& b : f.batches) {
      if (!lit(f, b)) continue;
      EXPECT_EQ(b.source.kind, kList);
      const auto& mat = f.states[b.state].material[0];
      EXPECT_TRUE(valuesNear(mat.diffuse.data(), {0.2f, 0.8f, 0.3f, 1.0f})) << "list B's glMaterialfv";
      const auto* t = transformOf(f, b);
      ASSERT_NE(t, nullptr);
      EXPECT_NEAR(t->modelview[0], 0.0f, 1e-5f);
      EXPECT_NEAR(t->modelview[1], 1.0f, 1e-5f);
      EXPECT_NEAR(t->modelview[4], -1.0f, 1e-5f);
      EXPECT_NEAR(t->modelview[5], 0.0f, 1e-5f);
      where.push_back({t->modelview[12], t->modelview[13]});
    }
    std::sort(where.begin(), where.end());
    std::vector<std::pair<float, float>> want = {{60, 60}};
    if (i == 0) want.push_back({112, 14});
    ASSERT_EQ(where.size(), want.size()) << "batches drawn by list B";
    for (size_t k = 0; k < want.size(); ++k) {
      EXPECT_NEAR(where[k].first, want[k].first, 1e-4f) << "translation of list B's batch " << k;
      EXPECT_NEAR(where[k].second, want[k].second, 1e-4f) << "translation of list B's batch " << k;
    }
  }

  // List A at T(10, 60): v1 (a red quad) in frame 0, v2 (a green triangle) in frame 1.
  auto listA = [&](const Stream& f) -> const Batch* {
    for (const Batch& b : f.batches) {
      const auto* t = transformOf(f, b);
      if (t && near(t->modelview[12], 10, 1e-5f) && near(t->modelview[13], 60, 1e-5f)) return &b;
    }
    return nullptr;
  };
  for (size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Batch* a = listA(frames[i]);
    ASSERT_NE(a, nullptr) << "no batch at T(10, 60)";
    EXPECT_EQ(a->source.kind, kList);
    EXPECT_EQ(a->primitive, Primitive::Triangles);
    EXPECT_EQ(a->index_count, i == 0 ? 6u : 3u);
    EXPECT_EQ(a->vertex_count, i == 0 ? 4u : 3u);
    ASSERT_TRUE(a->attribs & scene::kAttribColor);
    const float* v = frames[i].vertices(*a);
    EXPECT_TRUE(valuesNear(v, {0, 0, 0, 1}));
    EXPECT_TRUE(valuesNear(v + scene::layoutOf(a->attribs).color,
                           i == 0 ? std::vector<float>{1, 80 / 255.0f, 80 / 255.0f, 1}
                                  : std::vector<float>{80 / 255.0f, 1, 80 / 255.0f, 1}));
  }
  // Recompiling A gives frame 1 a display-list source frame 0 did not have;
  // list E, called unchanged in both frames, keeps its source.
  const auto s0 = sourcesOfKind(frames[0], kList), s1 = sourcesOfKind(frames[1], kList);
  std::vector<std::pair<uint32_t, uint32_t>> only1, both;
  std::set_difference(s1.begin(), s1.end(), s0.begin(), s0.end(), std::back_inserter(only1));
  std::set_intersection(s1.begin(), s1.end(), s0.begin(), s0.end(), std::back_inserter(both));
  EXPECT_FALSE(only1.empty()) << "the recompiled list A must have a new (id, version)";
  EXPECT_FALSE(both.empty()) << "unchanged lists keep their (id, version)";
  // Nothing drawn by the deleted list F in frame 1.
  EXPECT_TRUE(findVertices(frames[1], {60, 2, 0, 1}).empty());
  EXPECT_EQ(findVertices(frames[0], {60, 2, 0, 1}).size(), 1u) << "list F, called once before glDeleteLists";
  checkInfoJson(frames);
}

TEST_F(E2E, ArraysPassthrough) { checkPassthrough("app_arrays", 128, 96); }

TEST_F(E2E, ArraysCapture) {
  const auto frames = capture("app_arrays");
  ASSERT_EQ(frames.size(), 1u);
  expectFinishFrames(frames);
  const Stream& f = frames[0];
  expectFrame(f, {4, 11, 20, 60, {kClient}}, 0);
  expectPixelTransforms(f);
  for (const Batch& b : f.batches) EXPECT_EQ(b.source.id, 0u) << "client arrays have source id 0";

  const Counts lit_part = countWhere(f, [&](const Batch& b) { return lit(f, b); });
  EXPECT_EQ(lit_part.triangles, 5u) << "A3 + A4";
  EXPECT_EQ(lit_part.vertices, 9u) << "A3 + A4";

  // Sentinel entries (x <= -500) are never referenced.
  for (const Batch& b : f.batches) {
    const auto l = scene::layoutOf(b.attribs);
    for (uint32_t i = 0; i < b.vertex_count; ++i) EXPECT_GT(f.vertices(b)[uint64_t(i) * l.stride], -100.0f);
  }
  if (auto v = uniqueVertex(f, {4, 74, 0, 1})) {  // A1
    EXPECT_TRUE(valuesNear(v->color(), {1, 0, 0, 1}));
  }
  if (auto v = uniqueVertex(f, {36, 74, 0, 1})) {  // A2 short
    EXPECT_TRUE(valuesNear(v->color(), {0.25f, 0.5f, 0.75f, 1}));
  }
  if (auto v = uniqueVertex(f, {68, 74, 0, 1})) {  // A3: int positions, byte normals
    EXPECT_TRUE(lit(f, *v->b));
    EXPECT_TRUE(valuesNear(v->normal(), {1 / 255.0f, 1 / 255.0f, 1.0f}));
  }
  if (auto v = uniqueVertex(f, {112, 84, 0, 1})) {  // A4 double
    EXPECT_TRUE(valuesNear(v->normal(), {0, 0, 1}));
  }
  if (auto v = uniqueVertex(f, {8, 36, 0, 1})) {  // A9: two texture units
    EXPECT_EQ(v->b->primitive, Primitive::Points);
    EXPECT_TRUE(v->has(scene::attribTexCoord(0)) && v->has(scene::attribTexCoord(1)));
    EXPECT_TRUE(valuesNear(v->texcoord(0), {0.25f, 0.5f, 0, 1}));
    EXPECT_TRUE(valuesNear(v->texcoord(1), {1, 2, 3, 4}));
  }
  // A10: 8 quad vertices; the line loop over the first four reuses them.
  if (auto v = uniqueVertex(f, {70, 28, 0, 1})) {
    EXPECT_EQ(v->b->primitive, Primitive::Triangles);
  }
  EXPECT_EQ(findVertices(f, {36, 26, 0, 1}).size(), 2u) << "A10's corner: once in the quads, once in the loop";
  checkInfoJson(frames);
}

TEST_F(E2E, InterleavedPassthrough) { checkPassthrough("app_interleaved", 128, 96); }

TEST_F(E2E, InterleavedCapture) {
  const auto frames = capture("app_interleaved");
  ASSERT_EQ(frames.size(), 1u);
  expectFinishFrames(frames);
  const Stream& f = frames[0];
  expectFrame(f, {0, 6, 22, 56, {kClient}}, 0);
  expectPixelTransforms(f);
  const Counts lit_part = countWhere(f, [&](const Batch& b) { return lit(f, b); });
  EXPECT_EQ(lit_part.triangles, 8u) << "I6 + I7 + I11 + I12";
  EXPECT_EQ(lit_part.vertices, 18u);

  uniqueVertex(f, {4, 74, 0, 1});  // I1, GL_V2F
  if (auto v = uniqueVertex(f, {36, 50, 0, 1})) {  // I4 C4UB
    EXPECT_TRUE(valuesNear(v->color(), {1, 0.2f, 0, 1}));
  }
  if (auto v = uniqueVertex(f, {48, 36, 0, 1})) {  // I12 T2F_C4F_N3F_V3F
    EXPECT_TRUE(valuesNear(v->texcoord(0), {0.5f, 0.5f, 0, 1}));
    EXPECT_TRUE(valuesNear(v->color(), {1, 1, 1, 1}));
    EXPECT_TRUE(valuesNear(v->normal(), {0, 0, 1}));
    EXPECT_TRUE(lit(f, *v->b));
    EXPECT_TRUE(f.states[v->b->state].enables & scene::kEnableColorMaterial);
  }
  if (auto v = uniqueVertex(f, {136, 4, 0, 2})) {  // I13 T4F_C4F_N3F_V4F
    EXPECT_TRUE(valuesNear(v->texcoord(0), {0.1f, 0.2f, 0.3f, 0.4f}));
    EXPECT_TRUE(valuesNear(v->color(), {1, 0.6f, 0.2f, 1}));
  }
  if (auto v = uniqueVertex(f, {4, 50, 0, 1})) {  // I14 stride 32
    EXPECT_TRUE(valuesNear(v->color(), {0.9f, 0.3f, 0.3f, 1}));
  }
  checkInfoJson(frames);
}

TEST_F(E2E, VboPassthrough) { checkPassthrough("app_vbo", 128, 96); }

TEST_F(E2E, VboCapture) {
  const auto frames = capture("app_vbo");
  ASSERT_EQ(frames.size(), 2u);
  expectFinishFrames(frames);
  for (size_t i = 0; i < 2; ++i) {
    const Stream& f = frames[i];
    expectFrame(f, {4, 4, 8, 27, {kVbo, kClient}}, i);
    expectPixelTransforms(f);
    SCOPED_TRACE("frame " + std::to_string(i));
    for (const Batch& b : f.batches) {
      if (b.source.kind == kVbo) {
        EXPECT_NE(b.source.id, 0u) << "a buffer_object batch names its vertex buffer";
      }
      if (b.source.kind == kClient) {
        EXPECT_EQ(b.source.id, 0u);
      }
    }
    const Counts client = countWhere(f, [](const Batch& b) { return b.source.kind == kClient; });
    EXPECT_EQ(client.triangles, 2u) << "V6 only";
    EXPECT_EQ(client.vertices, 4u);
    const Counts lit_part = countWhere(f, [&](const Batch& b) { return lit(f, b); });
    EXPECT_EQ(lit_part.triangles, 2u) << "V3";
    EXPECT_EQ(lit_part.vertices, 4u);

    const float y0 = i == 0 ? 74.0f : 72.0f;
    if (auto v = uniqueVertex(f, {4, y0, 0, 1})) {  // V1: VBO positions, client colours
      EXPECT_EQ(v->b->source.kind, kVbo);
      EXPECT_TRUE(valuesNear(v->color(), {1, 0, 0, 1}));
    }
    if (auto v = uniqueVertex(f, {40, 84, 0, 1})) {  // V2: offset into POS
      EXPECT_EQ(v->b->source.kind, kVbo);
      EXPECT_EQ(v->b->primitive, Primitive::Points);
    }
    if (auto v = uniqueVertex(f, {100, 74, 0, 1})) {  // V3
      EXPECT_TRUE(valuesNear(v->normal(), {-0.4f, -0.4f, 0.8f}));
    }
    if (auto v = uniqueVertex(f, {48, 36, 0, 1})) {  // V5 via glMapBufferRange
      EXPECT_EQ(v->b->source.kind, kVbo);
    }
    if (auto v = uniqueVertex(f, {68, 26, 0, 1})) {  // V6: client positions, VBO colours
      EXPECT_EQ(v->b->source.kind, kClient);
      EXPECT_TRUE(valuesNear(v->color(), {0, 1, 128 / 255.0f, 1}));
    }
  }
  // Only POS changed between the frames: its version changes, the others keep theirs.
  const auto s0 = sourcesOfKind(frames[0], kVbo), s1 = sourcesOfKind(frames[1], kVbo);
  std::map<uint32_t, std::set<uint32_t>> v0, v1;
  for (auto [id, version] : s0) v0[id].insert(version);
  for (auto [id, version] : s1) v1[id].insert(version);
  int changed = 0, kept = 0;
  for (const auto& [id, versions] : v1) {
    auto it = v0.find(id);
    if (it == v0.end()) continue;
    if (it->second == versions) kept++;
    else changed++;
  }
  EXPECT_EQ(v0.size(), 4u) << "vertex buffers POS, INTER, MAPPED, RANGE";
  EXPECT_EQ(changed, 1) << "POS was updated between the frames";
  EXPECT_EQ(kept, 3) << "INTER, MAPPED and RANGE were not";
  checkInfoJson(frames);
}

TEST_F(E2E, TwoContextsPassthrough) { checkPassthrough("app_twocontexts", 128, 96); }

TEST_F(E2E, TwoContextsCapture) {
  const auto frames = capture("app_twocontexts");
  ASSERT_EQ(frames.size(), 2u);
  expectFinishFrames(frames);
  EXPECT_EQ(frames[0].context, 2u) << "ctx2 (created second) ends its frame first";
  EXPECT_EQ(frames[1].context, 1u);
  // Each context's frame has its own clear colour.
  EXPECT_TRUE(frames[0].cleared);
  EXPECT_TRUE(valuesNear(frames[0].clear_color.data(), {0.3f, 0.1f, 0.1f, 1}));
  EXPECT_TRUE(frames[1].cleared);
  EXPECT_TRUE(valuesNear(frames[1].clear_color.data(), {0.1f, 0.1f, 0.3f, 1}));
  expectFrame(frames[0], {0, 2, 2, 8, {kImm, kList}}, 0);
  expectFrame(frames[1], {0, 0, 3, 7, {kImm, kList}}, 1);
  expectPixelTransforms(frames[1]);
  // ctx1's immediate triangle belongs to ctx1's frame.
  EXPECT_TRUE(findVertices(frames[0], {10, 10, 0, 1}).empty());
  if (auto v = uniqueVertex(frames[1], {10, 10, 0, 1})) {
    EXPECT_EQ(v->b->source.kind, kImm);
    EXPECT_TRUE(valuesNear(v->color(), {0, 200 / 255.0f, 1, 1}));
  }
  // The shared list, drawn in both contexts.
  for (size_t i = 0; i < 2; ++i)
    if (auto v = uniqueVertex(frames[i], {70, 10, 0, 1})) {
      EXPECT_EQ(v->b->source.kind, kList) << "frame " << i;
      EXPECT_TRUE(valuesNear(v->color(), {1, 200 / 255.0f, 0, 1})) << "frame " << i;
      EXPECT_TRUE(translationIs(v->transform(), 0, i == 0 ? 40.0f : 0.0f, 0)) << "frame " << i;
    }
  checkInfoJson(frames);
}

TEST_F(E2E, ProcAddressPassthrough) { checkPassthrough("app_procaddress", 128, 96); }

TEST_F(E2E, ProcAddressCapture) {
  const auto frames = capture("app_procaddress");
  ASSERT_EQ(frames.size(), 2u) << "frame 0 through OSMesaGetProcAddress, frame 1 through dlopen + dlsym";
  expectFinishFrames(frames);
  for (size_t i = 0; i < frames.size(); ++i) {
    const Stream& f = frames[i];
    expectFrame(f, {0, 0, 4, 10, {kImm, kClient, kVbo}}, i);
    expectPixelTransforms(f);
    const float y0 = i == 0 ? 4.0f : 52.0f;
    if (auto v = uniqueVertex(f, {8, y0, 0, 1})) {
      EXPECT_EQ(v->b->source.kind, kImm) << "frame " << i;
      EXPECT_TRUE(valuesNear(v->color(), {1, 0.5f, 0, 1})) << "frame " << i;
    }
    if (auto v = uniqueVertex(f, {88, y0, 0, 1})) {
      EXPECT_EQ(v->b->source.kind, kVbo) << "frame " << i;
    }
  }
  checkInfoJson(frames);
}

TEST_F(E2E, BadInputPassthrough) { checkPassthrough("app_badinput", 128, 96); }

TEST_F(E2E, BadInputCapture) {
  const auto frames = capture("app_badinput");
  ASSERT_EQ(frames.size(), 1u);
  expectFinishFrames(frames);
  const Stream& f = frames[0];
  expectFrame(f, {0, 0, 1, 3, {kImm}}, 0);
  expectPixelTransforms(f);  // the stack overflow/underflow left the identity on top
  if (auto v = uniqueVertex(f, {44, 20, 0, 1})) {
    EXPECT_TRUE(valuesNear(v->color(), {0, 1, 0, 1}));
  }
  checkInfoJson(frames);
}

// The error codes the program sees are GL's, with or without the layer: run
// natively, under the layer in passthrough and under `restyle capture
// --with-image` (which reads the frame's image at its glFinish, while the
// program has GL_INVALID_ENUM pending: "end" must still see it).
TEST_F(E2E, BadInputErrorsAreGLs) {
  const std::vector<std::string> lines = {
      "glGetError begin-bad-mode: 0x0500", "glGetError end-after-bad-begin: 0x0502",
      "glGetError drawarrays-negative: 0x0501", "glGetError push-overflow: 0x0503",
      "glGetError pop-back: 0x0000", "glGetError pop-underflow: 0x0504",
      "glGetError valid-triangle: 0x0000", "glGetError end: 0x0500"};
  const AppRun native = runApp("app_badinput", "errors", false);
  ASSERT_TRUE(native.proc.ok()) << native.proc.describe();
  for (const std::string& line : lines)
    EXPECT_NE(native.proc.out.find(line), std::string::npos) << line << "\nstdout:\n" << native.proc.out;

  const AppRun pre = runApp("app_badinput", "errors-preload", true);
  ASSERT_TRUE(pre.proc.ok()) << pre.proc.describe() << "\n" << pre.proc.err;
  expectLayerLoaded(pre, "app_badinput");
  EXPECT_EQ(pre.proc.out, native.proc.out) << "the errors differ under the layer";

  const std::string rsf = tmp_.file("badinput-image.rsf");
  const ProcResult cap = run({cliPath(), "capture", "--with-image", "-o", rsf, "--", binPath("app_badinput"),
                              tmp_.file("badinput-image.ppm")},
                             env(), kTimeout);
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  EXPECT_TRUE(linesInOrder(native.proc.out, cap.out)) << "native:\n" << native.proc.out << "capture:\n" << cap.out;
  std::vector<Stream> frames;
  std::vector<scene::FrameExtras> extras;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error, &extras)) << error;
  ASSERT_EQ(extras.size(), 1u);
  EXPECT_EQ(extras[0].image.width, 128u) << "the frame's image was read";
}

// `restyle capture --with-image` stores, with each frame, the program's own
// pixels at the frame's end: the last one is exactly the image the program
// writes of its buffer afterwards (top row first, RGB; alpha not compared).
TEST_F(E2E, CaptureWithImageStoresTheProgramsPixels) {
  const std::string rsf = tmp_.file("immediate-image.rsf");
  const std::string ppm = tmp_.file("immediate-image.ppm");
  const ProcResult cap = run({cliPath(), "capture", "--with-image", "-o", rsf, "--", binPath("app_immediate"), ppm},
                             env(), kTimeout);
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  EXPECT_EQ(cap.err.find("image is not stored"), std::string::npos) << cap.err;
  std::vector<Stream> frames;
  std::vector<scene::FrameExtras> extras;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error, &extras)) << error;
  ASSERT_FALSE(extras.empty());
  const scene::FrameImage& im = extras.back().image;
  ASSERT_EQ(im.width, 128u);
  ASSERT_EQ(im.height, 96u);
  std::string bytes;
  ASSERT_TRUE(readFile(ppm, bytes));
  const Ppm p = parsePpm(bytes);
  ASSERT_TRUE(p.valid);
  const size_t header = bytes.size() - size_t(p.w) * p.h * 3;
  size_t differing = 0;
  for (size_t i = 0; i < size_t(p.w) * p.h; ++i)
    for (size_t c = 0; c < 3; ++c) differing += uint8_t(bytes[header + 3 * i + c]) != im.rgba[4 * i + c];
  EXPECT_EQ(differing, 0u) << "channels that differ from the program's own image";
}

// ================================================================ GLX under Xvfb

class GlxE2E : public E2E {
 protected:
  static void SetUpTestSuite() { x_.start(); }
  static void TearDownTestSuite() { x_.stop(); }

  void SetUp() override {
    E2E::SetUp();
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
  }
  std::vector<EnvVar> baseEnv() const override { return {{"DISPLAY", x_.display()}}; }

  static SuiteXvfb x_;
};
SuiteXvfb GlxE2E::x_;

TEST_F(GlxE2E, GlxPassthrough) { checkPassthrough("app_glx", 200, 150); }

TEST_F(GlxE2E, GlxCapture) {
  // Frame 2 is ended by glReadPixels; the glXSwapBuffers that follows with
  // nothing drawn in between does not make another (empty) frame.
  const std::vector<Stream> frames = capture("app_glx");
  ASSERT_EQ(frames.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Stream& f = frames[i];
    EXPECT_EQ(f.end, i < 2 ? FrameEnd::SwapBuffers : FrameEnd::ReadPixels) << scene::frameEndName(f.end);
    if (i) {
      EXPECT_GT(f.frame, frames[i - 1].frame);
    }
    expectFrame(f, {0, 0, 6, 14, {kImm, kList}}, i);
    EXPECT_EQ(scene::statsOf(f).distinct_modelviews, 2u);
    const Counts imm = countWhere(f, [](const Batch& b) { return b.source.kind == kImm; });
    EXPECT_EQ(imm.triangles, 2u);
    EXPECT_EQ(imm.vertices, 6u);
    // The immediate triangles: T(60, 75) R(30 i degrees).
    bool found = false;
    for (const VertexRef& v : findVertices(f, {0, 0, 0, 1})) {
      if (v.b->source.kind != kImm || !valuesNear(v.color(), {1, 0, 0, 1})) continue;
      found = true;
      const auto* t = v.transform();
      ASSERT_NE(t, nullptr);
      EXPECT_TRUE(translationIs(t, 60, 75, 0));
      const float a = float(30.0 * double(i) * 3.14159265358979323846 / 180.0);
      EXPECT_NEAR(t->modelview[0], std::cos(a), 1e-5f);
      EXPECT_NEAR(t->modelview[1], std::sin(a), 1e-5f);
      EXPECT_EQ(t->viewport, (std::array<int32_t, 4>{0, 0, 200, 150}));
      break;
    }
    EXPECT_TRUE(found) << "no red immediate vertex at the origin";
    if (auto v = uniqueVertex(f, {120, 10, 0, 1})) {
      EXPECT_EQ(v->b->source.kind, kList);
      EXPECT_TRUE(isIdentity(v->transform()->modelview));
    }
  }
  checkInfoJson(frames);
}

TEST_F(GlxE2E, GlxgearsCapture) {
  const std::string gears = findInPath("glxgears");
  if (gears.empty()) GTEST_SKIP() << "glxgears is not installed";
  ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
  const std::string rsf = tmp_.file("g.rsf");
  const ProcResult cap = run({cliPath(), "capture", "-o", rsf, "--frames", "3", "--", gears}, env(), kTimeout);
  ASSERT_TRUE(cap.ok()) << "restyle capture --frames 3 -- glxgears: " << cap.describe() << "\nstderr:\n" << cap.err;
  EXPECT_LT(cap.seconds, 20.0) << "capturing 3 frames of glxgears took too long";
  std::vector<Stream> frames;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error)) << error;
  rsf_ = rsf;
  ASSERT_EQ(frames.size(), 3u);
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Stream& f = frames[i];
    EXPECT_EQ(scene::validate(f), "");
    EXPECT_EQ(f.end, FrameEnd::SwapBuffers) << scene::frameEndName(f.end);
    ASSERT_FALSE(f.batches.empty());
    const StreamStats st = scene::statsOf(f);
    EXPECT_EQ(st.batches_by_source[uint32_t(kList)], st.batches) << "every batch comes from a display list";
    EXPECT_GT(st.primitives[uint32_t(Primitive::Triangles)], 0u);
    EXPECT_EQ(st.distinct_modelviews, 3u) << "one modelview per gear";
    if (i) {
      EXPECT_GT(f.frame, frames[i - 1].frame);
    }
  }
  checkInfoJson(frames);

  // The reconstructed scene: three closed gears, each a torus-like solid
  // (V - E + F = 0), whose ids stay the same while they turn, rebuilt from
  // the cache after the first frame.
  const ProcResult info = run({cliPath(), "info", rsf, "--json"}, env(), kTimeout);
  ASSERT_TRUE(info.ok()) << info.describe() << "\n" << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("scene of frame " + std::to_string(i));
    const nlohmann::json& f = j["frames"][i];
    EXPECT_EQ(f["objects"], 3);
    EXPECT_EQ(f["boundary"], 0) << "the gears are closed";
    EXPECT_EQ(f["nonmanifold"], 0);
    const int64_t faces = f["triangles"].get<int64_t>() - f["degenerate"].get<int64_t>();
    EXPECT_EQ(f["locations"].get<int64_t>() - f["edges"].get<int64_t>() + faces, 0) << "three genus-1 solids";
    EXPECT_GT(f["silhouettes"].get<int64_t>(), 0);
    EXPECT_GT(f["creases"].get<int64_t>(), 0);
    EXPECT_EQ(f["object_ids"], j["frames"][0]["object_ids"]) << "ids are stable while the gears turn";
    EXPECT_EQ(f["cache_hits"], i == 0 ? 0 : 3);
  }
  const ProcResult some = run({cliPath(), "info", rsf, "--json", "--needs", "locations"}, env(), kTimeout);
  ASSERT_TRUE(some.ok()) << some.err;
  const nlohmann::json k = nlohmann::json::parse(some.out, nullptr, false);
  EXPECT_TRUE(k["frames"][0]["edges"].is_null()) << "not computed: null";
  EXPECT_TRUE(k["frames"][0]["silhouettes"].is_null());
  EXPECT_EQ(k["frames"][0]["locations"], j["frames"][0]["locations"]);
}

// The demo clears every frame to glClearColor(0.86, 0.89, 0.93, 1), set once
// before its first frame: each captured Stream carries that colour, and
// `restyle info --json` prints it.
TEST_F(E2E, DemoCaptureRecordsItsBackground) {
  const std::string demo = binPath("restyle-demo");
  ASSERT_TRUE(fileExists(demo)) << demo << " is not built";
  const std::string rsf = tmp_.file("demo.rsf");
  const ProcResult cap = run({cliPath(), "capture", "-o", rsf, "--", demo, "--size", "160x120", "--frames", "2",
                              "--out", tmp_.file("demo.png")},
                             env(), kTimeout);
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  std::vector<Stream> frames;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error)) << error;
  ASSERT_EQ(frames.size(), 2u);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(frames[i].cleared) << "frame " << i;
    EXPECT_EQ(frames[i].clear_color, (std::array<float, 4>{0.86f, 0.89f, 0.93f, 1.0f})) << "frame " << i;
  }
  rsf_ = rsf;
  checkInfoJson(frames);
  if (HasFatalFailure()) return;
  const ProcResult info = run({cliPath(), "info", rsf, "--json"}, env(), kTimeout);
  ASSERT_TRUE(info.ok()) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  ASSERT_TRUE(j["frames"][1].contains("clear_color"));
  const nlohmann::json& c = j["frames"][1]["clear_color"];
  ASSERT_TRUE(c.is_array() && c.size() == 4) << c.dump();
  const float want[4] = {0.86f, 0.89f, 0.93f, 1.0f};
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(c[k].get<double>(), want[k], 1e-6) << "clear_color[" << k << "]";
}

// A wrapper between restyle and the program (a shell, timeout) stays inert
// and leaves the capture to the GL program it starts.
TEST_F(E2E, WrappersLeaveTheCaptureToTheProgram) {
  const std::string rsf = tmp_.file("wrapped.rsf");
  const std::string ppm = tmp_.file("wrapped.ppm");
  const std::string inner = "exec timeout 20 " + binPath("app_immediate") + " " + ppm;
  const ProcResult cap = run({cliPath(), "capture", "-o", rsf, "--", "sh", "-c", inner}, env(), kTimeout);
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  std::vector<Stream> frames;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error)) << error;
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(scene::statsOf(frames[0]).primitives[2], 37u);
}

// --frames N ends a program that would go on drawing, and exits 0; the
// program's own exit status is reported when it ends first.
TEST_F(E2E, FramesLimitEndsTheProgramAndExitStatusIsReported) {
  const std::string rsf = tmp_.file("limit.rsf");
  const ProcResult cap =
      run({cliPath(), "capture", "-o", rsf, "--frames", "1", "--", binPath("app_lists"), tmp_.file("l.ppm")}, env(),
          kTimeout);
  ASSERT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  std::vector<Stream> frames;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error)) << error;
  EXPECT_EQ(frames.size(), 1u);

  const ProcResult failing = run({cliPath(), "capture", "-o", tmp_.file("f.rsf"), "--", "sh", "-c", "exit 3"}, env(),
                                 kTimeout);
  EXPECT_TRUE(failing.exited);
  EXPECT_EQ(failing.exit_code, 3) << "the program's own exit status";
  EXPECT_NE(failing.err.find("restyle:"), std::string::npos);
}

}  // namespace
}  // namespace restyle::e2e
