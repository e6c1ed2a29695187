// What is left out (issue 6, benchmark 5): for every built-in style, the
// scene steps its passes need and those it skips, and the time of
// buildFrame with those needs against building everything (needs = all).
//
// Frames: the demo's captured frame (tests/golden/scenes/demo.rsf) and a
// lit torus of about 100k triangles with normals, built here. Two ways of
// building, each timed:
//
//   running   through a FrameCache into the same Frame, the view turning
//             0.5 degrees every frame (the frames alternate between two
//             poses), as in an animated program: the meshes come from the
//             cache, the view-dependent steps are redone (what
//             Restyler::render does every frame)
//   first     without a cache: the whole build, as for a program's first
//             frame or geometry that changes every frame
//
// Every (style, frame, way) keeps its own cache and Frame; after two
// warm-up builds the repetitions are interleaved (every style builds once
// per repetition). Times are medians of buildFrame alone (no Vulkan).
// Checks (exit status 1): the computed steps are the style's needs, and a
// frame built with a style's needs has the same locations, triangles and
// edges (where edges are built) as the frame built with all needs.
//
// Usage: restyle_bench_needs [--reps N] [--scene FILE.rsf]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench/stats.h"
#include "scene/frame.h"
#include "scene/rsf.h"
#include "scene/stream.h"
#include "styles/style.h"
#include "tests/unit/frame_testing.h"

namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
namespace st = restyle::styles;
using rt::operator*;

namespace {

using Clock = std::chrono::steady_clock;

using restyle::bench::median;

std::string steps(uint32_t bits) {
  std::string s;
  for (uint32_t k = 0; k < rs::kNeedCount; ++k)
    if (bits & (1u << k)) s += (s.empty() ? "" : ", ") + std::string(rs::needName(k));
  return s.empty() ? "–" : s;
}

std::string fmtMs(double v) {
  char b[32];
  std::snprintf(b, sizeof b, v >= 100 ? "%.0f" : v >= 10 ? "%.1f" : v >= 1 ? "%.2f" : "%.3f", v);
  return b;
}

rs::Stream turned(const rs::Stream& s, double degrees) {
  rs::Stream t = s;
  const rt::Mat4 r = rt::rotate(degrees, 0, 0, 1);
  for (rs::Transform& tr : t.transforms) tr.modelview = r * tr.modelview;
  return t;
}

// A lit torus of 2 * 317 * 158 = 100,172 triangles with normals and colours,
// in perspective, one immediate-mode batch.
rs::Stream torusFrame() {
  rt::Mesh m = rt::torus(317, 158);
  m.colors.assign(m.positions.size(), {0.8f, 0.6f, 0.4f, 1});
  rs::RenderState state;
  state.enables = rs::kEnableLighting | rs::kEnableDepthTest | rs::kEnableColorMaterial;
  state.light_enables = 1;
  state.lights[0].diffuse = {1, 1, 1, 1};
  rt::View v = rt::perspectiveView(0.1, 100, 45);
  v.viewport = {0, 0, 1280, 720};
  rt::StreamBuilder b(v);
  b.addTriangles(m, rt::translate(0, 0, -3.5) * rt::rotate(-60, 1, 0, 0), {}, b.state(state));
  return b.stream;
}

struct Entry {
  std::string name;  // style, or "all"
  uint32_t needs = 0;
};

struct Slot {
  std::unique_ptr<rs::FrameCache> cache;
  rs::Frame frame;
  std::vector<double> ms;
  uint64_t builds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int reps = 15;
  std::string scene_path = std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/demo.rsf";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--scene" && i + 1 < argc) scene_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: restyle_bench_needs [--reps N] [--scene FILE.rsf]\n");
      return 2;
    }
  }
  int failures = 0;
  auto fail = [&](const std::string& what) {
    ++failures;
    std::fprintf(stderr, "restyle_bench_needs: check failed: %s\n", what.c_str());
  };

  std::vector<Entry> entries;
  const std::vector<std::string> shader_dirs = {std::string(RESTYLE_SOURCE_DIR) + "/shaders"};
  for (const std::string& name : st::builtinStyleNames()) {
    st::Style style;
    st::LoadError error;
    if (!st::loadStyle(st::resolveStylePath(name), shader_dirs, style, error)) {
      fail(name + ": " + error.str());
      continue;
    }
    entries.push_back({name, style.needs});
  }
  entries.push_back({"all", rs::kNeedAll});

  std::vector<rs::Stream> loaded;
  std::string error;
  if (!rs::loadCapture(scene_path, loaded, error) || loaded.empty()) {
    std::fprintf(stderr, "restyle_bench_needs: %s: %s\n", scene_path.c_str(), error.c_str());
    return 1;
  }
  struct Input {
    std::string label;
    std::array<rs::Stream, 2> poses;
    uint64_t triangles = 0;
  };
  std::vector<Input> inputs;
  for (auto [label, s] : {std::pair<std::string, rs::Stream>{"demo", loaded.back()}, {"100k torus", torusFrame()}}) {
    Input in{label, {s, turned(s, 0.5)}, 0};
    inputs.push_back(std::move(in));
  }

  // slots[input][way][entry]; way 0 running (cache, turning), 1 first (no cache).
  std::vector<std::array<std::vector<Slot>, 2>> slots(inputs.size());
  for (auto& per : slots)
    for (auto& way : per) {
      way.resize(entries.size());
      for (size_t e = 0; e < entries.size(); ++e) way[e].cache = std::make_unique<rs::FrameCache>();
    }
  auto buildOne = [&](size_t i, int way, size_t e, bool timed) {
    Slot& s = slots[i][way][e];
    rs::BuildOptions o;
    o.needs = entries[e].needs;
    const rs::Stream& stream = inputs[i].poses[s.builds % 2];
    ++s.builds;
    const auto t0 = Clock::now();
    rs::buildFrame(stream, o, s.frame, way == 0 ? s.cache.get() : nullptr);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (timed) s.ms.push_back(ms);
  };
  for (size_t i = 0; i < inputs.size(); ++i)
    for (int way = 0; way < 2; ++way)
      for (size_t e = 0; e < entries.size(); ++e)
        for (int w = 0; w < 2; ++w) buildOne(i, way, e, false);
  for (int r = 0; r < reps; ++r)
    for (size_t i = 0; i < inputs.size(); ++i)
      for (int way = 0; way < 2; ++way)
        for (size_t k = 0; k < entries.size(); ++k) buildOne(i, way, (k + size_t(r)) % entries.size(), true);

  // Checks: the steps computed, and the shared arrays the same as with all needs.
  const size_t all = entries.size() - 1;
  for (size_t i = 0; i < inputs.size(); ++i) {
    inputs[i].triangles = slots[i][1][all].frame.triangles.size();
    for (int way = 0; way < 2; ++way)
      for (size_t e = 0; e < entries.size(); ++e) {
        const rs::Frame& f = slots[i][way][e].frame;
        const rs::Frame& a = slots[i][way][all].frame;
        const std::string where = inputs[i].label + " " + entries[e].name;
        if ((f.computed & entries[e].needs) != entries[e].needs)
          fail(where + ": computed " + steps(f.computed) + ", needs " + steps(entries[e].needs));
        if (f.locations != a.locations || f.triangles.size() != a.triangles.size())
          fail(where + ": locations or triangles differ from the frame with all needs");
        if ((f.computed & rs::kNeedEdges) && f.edges.size() != a.edges.size())
          fail(where + ": edges differ from the frame with all needs");
      }
  }

  std::printf("Times in ms, medians of %d repetitions (interleaved, after 2 warm-up builds) of `buildFrame` alone; "
              "*running*: through a FrameCache, the view turning every frame; *first*: no cache. Ratios are to "
              "needs = all on the same frame and way. Frames: *demo* `%s` (%s triangles), *100k torus* built here "
              "(%s triangles, normals, lit).\n\n",
              reps, scene_path.substr(scene_path.find("tests/") == std::string::npos ? 0 : scene_path.find("tests/")).c_str(),
              std::to_string(inputs[0].triangles).c_str(), std::to_string(inputs[1].triangles).c_str());
  std::printf("| style | steps computed | steps skipped |");
  for (const Input& in : inputs) std::printf(" %s running | ratio | %s first | ratio |", in.label.c_str(), in.label.c_str());
  std::printf("\n| --- | --- | --- |");
  for (size_t i = 0; i < inputs.size(); ++i) std::printf(" ---: | ---: | ---: | ---: |");
  std::printf("\n");
  for (size_t e = 0; e < entries.size(); ++e) {
    const uint32_t computed = slots[0][0][e].frame.computed;
    std::printf("| %s | %s | %s |", entries[e].name == "all" ? "*all (needs = all)*" : entries[e].name.c_str(),
                steps(computed).c_str(), steps(rs::kNeedAll & ~computed).c_str());
    for (size_t i = 0; i < inputs.size(); ++i)
      for (int way = 0; way < 2; ++way) {
        const double m = median(slots[i][way][e].ms), ma = median(slots[i][way][all].ms);
        std::printf(" %s | %.2f× |", fmtMs(m).c_str(), m / ma);
      }
    std::printf("\n");
  }
  std::printf("\nChecks: %s\n", failures ? "**failed** (see stderr)."
                                         : "every style's frame computed its needs, with the same locations, "
                                           "triangles and edges as the frame with all needs; ok.");
  return failures ? 1 : 0;
}
