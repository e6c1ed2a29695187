// Scene reconstruction against meshoptimizer (issue 3, "Speed").
//
// Builds unindexed triangle soups of a closed torus (every triangle's three
// corners written out separately, so shared corners are exact bitwise
// duplicates; optionally a second soup with each corner moved by a few float
// ulps, well below the weld tolerance), puts each in a restyle Stream as one
// display-list batch, and times on the same data, in interleaved rounds:
//
//   meshopt weld      meshopt_generateVertexRemap on packed float3 positions
//   meshopt weld+adj  the same + meshopt_remapVertexBuffer +
//                     meshopt_remapIndexBuffer + meshopt_generateAdjacencyIndexBuffer
//   restyle (b)       buildFrame, needs edges|silhouettes|creases, no cache
//   restyle (c)       the same with a FrameCache that already holds the mesh
//                     (unchanged display list: same id and version) and an
//                     unchanged view, built again into the same Frame
//   restyle (m)       the same as (c) while the view turns (a new modelview
//                     every frame): the matrices and the view-dependent
//                     flags are redone
//   restyle (d)       needs locations only, and needs all, no cache
//
// Every build keeps its own Frame across repetitions (as a real frame loop
// does), one warm-up round is not counted, and the outputs are checked
// against meshoptimizer and a brute-force reference (locations, edges,
// boundary, silhouettes, creases). Prints Markdown tables and the issue's
// goals with whether the numbers meet them.
//
// Usage: restyle_bench_reconstruct [--sizes 10000,100000,1000000] [--reps N]
//          [--soups exact,perturbed] [--normals] [--malloc tuned|default]
//          [--only b|c|m|locations|all [--cold]] [--quiet]
// --only runs one restyle build in a loop (no meshoptimizer, no checks), for
// perf/callgrind; --cold overwrites 96 MiB between builds, as the other
// work of a real frame (or of the full benchmark) leaves the caches.
#include <malloc.h>
#include <meshoptimizer.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "scene/frame.h"
#include "scene/stream.h"

using namespace restyle::scene;

namespace {

using Clock = std::chrono::steady_clock;

struct Times {
  std::vector<double> ms;
  double best() const { return ms.empty() ? NAN : *std::min_element(ms.begin(), ms.end()); }
  double median() const {
    if (ms.empty()) return NAN;
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    size_t n = s.size();
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  }
};

template <class F>
double timeMs(F&& f) {
  auto t0 = Clock::now();
  f();
  auto t1 = Clock::now();
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

// A torus soup: grid U x V, two triangles per cell, 2UV triangles, UV locations.
struct Soup {
  std::string name;
  uint32_t U = 0, V = 0;
  uint64_t triangles = 0;
  uint64_t expected_locations = 0;
  Stream stream;
  std::vector<float> xyz;  // packed object-space positions, 3 floats per corner (meshoptimizer's input)
};

constexpr double kR = 1.0, kr = 0.4;

// Picks U x V with 2UV as close to the target as possible, U about 2V.
void gridFor(uint64_t target, uint32_t& U, uint32_t& V) {
  uint64_t cells = std::max<uint64_t>(target / 2, 9);
  uint64_t best_u = 3, best_v = 3, best_err = UINT64_MAX;
  uint64_t v0 = std::max<uint64_t>(3, uint64_t(std::sqrt(double(cells) / 2)));
  for (uint64_t v = std::max<uint64_t>(3, v0 / 2); v <= v0 * 2; ++v) {
    uint64_t u = std::max<uint64_t>(3, (cells + v / 2) / v);
    uint64_t err = (u * v > cells ? u * v - cells : cells - u * v) * 1000 + (u > 2 * v ? u - 2 * v : 2 * v - u);
    if (err < best_err) best_err = err, best_u = u, best_v = v;
  }
  U = uint32_t(best_u);
  V = uint32_t(best_v);
}

void colMajorMul(const std::array<double, 16>& a, const std::array<double, 16>& b, std::array<double, 16>& out) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
}

// Modelview: a generic view of the torus from 4 units away, turned by
// `turn` radians more about y; perspective projection.
Transform makeTransform(double turn = 0) {
  const double ax = 0.55, ay = 0.3 + turn;
  std::array<double, 16> rx{1, 0, 0, 0, 0, std::cos(ax), std::sin(ax), 0, 0, -std::sin(ax), std::cos(ax), 0, 0, 0, 0, 1};
  std::array<double, 16> ry{std::cos(ay), 0, -std::sin(ay), 0, 0, 1, 0, 0, std::sin(ay), 0, std::cos(ay), 0, 0, 0, 0, 1};
  std::array<double, 16> tz{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.1, -0.05, -4.0, 1};
  std::array<double, 16> r, mv;
  colMajorMul(rx, ry, r);
  colMajorMul(tz, r, mv);
  const double fovy = 45.0 * M_PI / 180.0, aspect = 1280.0 / 720.0, n = 0.1, f = 100.0;
  const double t = 1.0 / std::tan(fovy / 2);
  std::array<double, 16> proj{t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (f + n) / (n - f), -1, 0, 0, 2 * f * n / (n - f), 0};
  Transform tr;
  for (int i = 0; i < 16; ++i) tr.modelview[i] = float(mv[i]), tr.projection[i] = float(proj[i]);
  tr.viewport = {0, 0, 1280, 720};
  return tr;
}

// perturb: each corner's coordinates moved independently by up to
// perturb * (torus extent), so copies of one point differ by a few ulps.
void makeSoup(uint64_t target, bool perturbed, bool normals, Soup& s) {
  gridFor(target, s.U, s.V);
  const uint32_t U = s.U, V = s.V;
  s.name = perturbed ? "perturbed" : "exact";
  s.triangles = uint64_t(2) * U * V;
  s.expected_locations = uint64_t(U) * V;
  std::vector<std::array<float, 3>> gp(size_t(U) * V), gn(size_t(U) * V);
  for (uint32_t i = 0; i < U; ++i)
    for (uint32_t j = 0; j < V; ++j) {
      double u = 2 * M_PI * i / U, v = 2 * M_PI * j / V;
      double ring = kR + kr * std::cos(v);
      gp[size_t(i) * V + j] = {float(ring * std::cos(u)), float(ring * std::sin(u)), float(kr * std::sin(v))};
      gn[size_t(i) * V + j] = {float(std::cos(v) * std::cos(u)), float(std::cos(v) * std::sin(u)), float(std::sin(v))};
    }
  const uint32_t attribs = normals ? uint32_t(kAttribNormal) : 0u;
  const VertexLayout lay = layoutOf(attribs);
  const uint64_t corners = s.triangles * 3;
  Stream& st = s.stream;
  st.clear();
  st.data.resize(corners * lay.stride, 0.0f);
  st.indices.resize(corners);
  s.xyz.resize(corners * 3);
  const double extent = 2 * (kR + kr);
  const double amp = 1e-7 * extent;  // the weld tolerance is 1e-6 * extent
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> jitter(-amp, amp);
  uint64_t c = 0;
  auto corner = [&](uint32_t i, uint32_t j) {
    size_t g = size_t(i % U) * V + (j % V);
    float* d = st.data.data() + c * lay.stride;
    for (int k = 0; k < 3; ++k) {
      float x = gp[g][k];
      if (perturbed) x = float(double(x) + jitter(rng));
      d[k] = x;
      s.xyz[c * 3 + k] = x;
    }
    d[3] = 1.0f;
    if (normals)
      for (int k = 0; k < 3; ++k) d[lay.normal + k] = gn[g][k];
    st.indices[c] = uint32_t(c);
    ++c;
  };
  for (uint32_t i = 0; i < U; ++i)
    for (uint32_t j = 0; j < V; ++j) {
      // Outward-facing, counter-clockwise.
      corner(i, j), corner(i + 1, j), corner(i + 1, j + 1);
      corner(i, j), corner(i + 1, j + 1), corner(i, j + 1);
    }
  Batch b;
  b.primitive = Primitive::Triangles;
  b.attribs = attribs;
  b.vertex_count = uint32_t(corners);
  b.index_count = uint32_t(corners);
  b.data_offset = 0;
  b.index_offset = 0;
  b.transform = 0;
  b.state = 0;
  b.source = Source{SourceKind::DisplayList, 1, 1};
  st.batches.push_back(b);
  st.transforms.push_back(makeTransform());
  st.states.push_back(RenderState{});
}

// meshoptimizer's buffers, allocated once per soup.
struct Meshopt {
  std::vector<unsigned> remap, indices, adjacency;
  std::vector<float> positions;
  size_t unique = 0;
  void reserve(size_t corners) {
    remap.resize(corners);
    indices.resize(corners);
    adjacency.resize(corners * 2);
    positions.resize(corners * 3);
  }
  void weld(const Soup& s) {
    size_t n = s.xyz.size() / 3;
    unique = meshopt_generateVertexRemap(remap.data(), nullptr, n, s.xyz.data(), n, sizeof(float) * 3);
  }
  void weldAdjacency(const Soup& s) {
    size_t n = s.xyz.size() / 3;
    weld(s);
    meshopt_remapVertexBuffer(positions.data(), s.xyz.data(), n, sizeof(float) * 3, remap.data());
    meshopt_remapIndexBuffer(indices.data(), nullptr, n, remap.data());
    meshopt_generateAdjacencyIndexBuffer(adjacency.data(), indices.data(), n, positions.data(), unique,
                                         sizeof(float) * 3);
  }
};

// Brute-force reference from meshoptimizer's indexed mesh, in double.
struct Reference {
  uint64_t edges = 0, boundary = 0, nonmanifold = 0, silhouettes = 0, creases = 0;
  uint64_t meshopt_boundary = 0;  // edges meshopt_generateAdjacencyIndexBuffer found no neighbour for
};

Reference reference(const Soup& s, const Meshopt& m, double crease_deg) {
  Reference r;
  const size_t tris = m.indices.size() / 3;
  const auto& mv = s.stream.transforms[0].modelview;
  std::vector<std::array<double, 3>> eye(m.unique);
  for (size_t v = 0; v < m.unique; ++v) {
    const float* p = &m.positions[v * 3];
    for (int k = 0; k < 3; ++k)
      eye[v][k] = double(mv[k]) * p[0] + double(mv[4 + k]) * p[1] + double(mv[8 + k]) * p[2] + double(mv[12 + k]);
  }
  std::vector<std::array<double, 3>> fn(tris);
  std::vector<uint8_t> front(tris);
  for (size_t t = 0; t < tris; ++t) {
    const auto &a = eye[m.indices[t * 3]], &b = eye[m.indices[t * 3 + 1]], &c = eye[m.indices[t * 3 + 2]];
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    fn[t] = {n[0] / len, n[1] / len, n[2] / len};
    front[t] = (n[0] * -a[0] + n[1] * -a[1] + n[2] * -a[2]) > 0;
    for (int e = 0; e < 3; ++e)
      if (m.adjacency[t * 6 + e * 2 + 1] == m.adjacency[t * 6 + e * 2]) ++r.meshopt_boundary;
  }
  struct HalfEdge {
    uint64_t key;
    uint32_t tri;
  };
  std::vector<HalfEdge> he(tris * 3);
  for (size_t t = 0; t < tris; ++t)
    for (int e = 0; e < 3; ++e) {
      uint64_t a = m.indices[t * 3 + e], b = m.indices[t * 3 + (e + 1) % 3];
      he[t * 3 + e] = {std::min(a, b) << 32 | std::max(a, b), uint32_t(t)};
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key; });
  const double crease = crease_deg * M_PI / 180.0;
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    ++r.edges;
    size_t faces = j - i;
    if (faces == 1) ++r.boundary;
    if (faces > 2) ++r.nonmanifold;
    if (faces == 2) {
      const auto &n1 = fn[he[i].tri], &n2 = fn[he[i + 1].tri];
      if (front[he[i].tri] != front[he[i + 1].tri]) ++r.silhouettes;
      double cx = n1[1] * n2[2] - n1[2] * n2[1], cy = n1[2] * n2[0] - n1[0] * n2[2], cz = n1[0] * n2[1] - n1[1] * n2[0];
      double ang = std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]);
      if (ang > crease) ++r.creases;
    }
    i = j;
  }
  return r;
}

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

std::string fmtMs(const Times& t) {
  char buf[64];
  auto one = [](double v, char* out, size_t n) {
    if (v >= 100) std::snprintf(out, n, "%.0f", v);
    else if (v >= 10) std::snprintf(out, n, "%.1f", v);
    else if (v >= 1) std::snprintf(out, n, "%.2f", v);
    else std::snprintf(out, n, "%.3f", v);
  };
  char a[24], b[24];
  one(t.best(), a, sizeof a);
  one(t.median(), b, sizeof b);
  std::snprintf(buf, sizeof buf, "%s / %s", a, b);
  return buf;
}

std::string fmtRatio(double r) {
  char buf[32];
  if (r >= 100) std::snprintf(buf, sizeof buf, "%.0f×", r);
  else if (r >= 10) std::snprintf(buf, sizeof buf, "%.1f×", r);
  else std::snprintf(buf, sizeof buf, "%.2f×", r);
  return buf;
}

std::string fmtCount(uint64_t n) {
  std::string s = std::to_string(n), out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (i && (s.size() - i) % 3 == 0) out += ',';
    out += s[i];
  }
  return out;
}

struct Row {
  std::string soup;
  uint64_t triangles = 0, corners = 0;
  Times weld, weld_adj, b, c, moving, loc, all;
  std::vector<StepTime> b_steps, c_steps, moving_steps;  // of the build with the median time
  uint64_t locations = 0, vertices = 0, edges = 0, silhouettes = 0, creases = 0, cache_hits = 0;
  size_t meshopt_unique = 0;
  std::vector<std::string> problems;
  double rss_mib = 0;
};

std::vector<uint64_t> parseSizes(const std::string& s) {
  std::vector<uint64_t> out;
  size_t p = 0;
  while (p < s.size()) {
    size_t q = s.find(',', p);
    if (q == std::string::npos) q = s.size();
    out.push_back(std::strtoull(s.substr(p, q - p).c_str(), nullptr, 10));
    p = q + 1;
  }
  return out;
}

void usage() {
  std::fprintf(stderr,
               "usage: restyle_bench_reconstruct [--sizes 10000,100000,1000000] [--reps N]\n"
               "         [--soups exact,perturbed] [--normals] [--malloc tuned|default]\n"
               "         [--only b|c|m|locations|all [--cold]] [--quiet]\n");
  std::exit(2);
}

const uint32_t kNeedsB = kNeedEdges | kNeedSilhouettes | kNeedCreases;

void checkFrameAgainst(const char* what, const Frame& f, const Soup& s, const Reference& ref, bool exact, Row& row) {
  auto bad = [&](const std::string& m) { row.problems.push_back(std::string(what) + ": " + m); };
  std::string chk = checkFrame(f);
  if (!chk.empty()) bad("checkFrame: " + chk);
  if (f.locations.size() != s.expected_locations)
    bad("locations " + std::to_string(f.locations.size()) + " != " + std::to_string(s.expected_locations));
  if (f.triangles.size() != s.triangles) bad("triangles " + std::to_string(f.triangles.size()));
  if (f.degenerate) bad("degenerate " + std::to_string(f.degenerate));
  if (f.computed & kNeedEdges) {
    // The torus is closed: E = 3F/2, no boundary, nothing non-manifold.
    if (f.edges.size() != s.triangles * 3 / 2) bad("edges " + std::to_string(f.edges.size()));
    if (f.boundary || f.nonmanifold) bad("boundary/nonmanifold " + std::to_string(f.boundary) + "/" + std::to_string(f.nonmanifold));
    if (exact && f.edges.size() != ref.edges) bad("edges != reference " + std::to_string(ref.edges));
  }
  if (exact && (f.computed & kNeedSilhouettes) && f.silhouettes != ref.silhouettes)
    bad("silhouettes " + std::to_string(f.silhouettes) + " != reference " + std::to_string(ref.silhouettes));
  if (exact && (f.computed & kNeedCreases) && f.creases != ref.creases)
    bad("creases " + std::to_string(f.creases) + " != reference " + std::to_string(ref.creases));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<uint64_t> sizes{10000, 100000, 1000000};
  int reps = 7;
  bool normals = false, quiet = false, tuned = true, cold = false;
  std::vector<std::string> soups{"exact", "perturbed"};
  std::string only;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--sizes") sizes = parseSizes(next());
    else if (a == "--reps") reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--normals") normals = true;
    else if (a == "--quiet") quiet = true;
    else if (a == "--cold") cold = true;
    else if (a == "--only") only = next();
    else if (a == "--malloc") {
      std::string m = next();
      if (m != "tuned" && m != "default") usage();
      tuned = m == "tuned";
    } else if (a == "--soups") {
      soups.clear();
      std::string l = next();
      size_t p = 0;
      while (p <= l.size()) {
        size_t q = l.find(',', p);
        if (q == std::string::npos) q = l.size();
        std::string n = l.substr(p, q - p);
        if (n != "exact" && n != "perturbed") usage();
        soups.push_back(n);
        p = q + 1;
      }
    } else usage();
  }
  if (!only.empty() && only != "b" && only != "c" && only != "m" && only != "locations" && only != "all") usage();
  if (tuned) {
    // PLATFORM.md, "Performance facts": memory given back to the kernel is
    // faulted in again at ~10 µs a page. Never trim the heap, and serve
    // large blocks from it too (setting the trim threshold alone freezes the
    // mmap threshold at 128 KiB, and every large temporary would then be a
    // fresh mmap, faulted page by page on every call: for meshoptimizer's
    // hash tables as much as for ours).
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
    mallopt(M_MMAP_MAX, 0);
  }

  BuildOptions ob, oc, oloc, oall;
  ob.needs = kNeedsB;
  oc.needs = kNeedsB;
  oloc.needs = kNeedLocations;
  oall.needs = kNeedAll;

  if (!only.empty()) {
    // Profiling mode: one build, looped.
    for (uint64_t size : sizes) {
      Soup s;
      makeSoup(size, soups.front() == "perturbed", normals, s);
      Frame f;
      FrameCache cache;
      BuildOptions o = only == "locations" ? oloc : only == "all" ? oall : ob;
      FrameCache* cp = only == "c" || only == "m" ? &cache : nullptr;
      buildFrame(s.stream, o, f, cp);
      Times t;
      std::vector<std::string> names;
      std::vector<Times> steps;
      Times cpu;  // user + system time of the process (both threads), not counting time waiting for a core
      auto cpuMs = [] {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
      };
      std::vector<uint8_t> thrash(cold ? size_t(96) << 20 : 0);
      for (int r = 0; r < reps; ++r) {
        if (cold) std::memset(thrash.data(), r, thrash.size());  // caches as cold as other work leaves them
        if (only == "m") s.stream.transforms[0] = makeTransform(0.01 * (r + 1));
        const double c0 = cpuMs();
        t.ms.push_back(timeMs([&] { buildFrame(s.stream, o, f, cp); }));
        cpu.ms.push_back(cpuMs() - c0);
        for (const StepTime& st : f.times) {
          size_t k = std::find(names.begin(), names.end(), st.step) - names.begin();
          if (k == names.size()) names.push_back(st.step), steps.emplace_back();
          steps[k].ms.push_back(st.ms);
        }
      }
      std::printf("%s %s %s triangles: best/median %s ms (%.1f ns per corner at the median)\n", only.c_str(),
                  s.name.c_str(), fmtCount(s.triangles).c_str(), fmtMs(t).c_str(), t.median() * 1e6 / (s.triangles * 3));
      std::printf("  %-20s best / median %s ms\n", "(cpu time)", fmtMs(cpu).c_str());
      for (size_t k = 0; k < names.size(); ++k)
        std::printf("  %-20s best / median %s ms\n", names[k].c_str(), fmtMs(steps[k]).c_str());
    }
    return 0;
  }

  std::vector<Row> rows;
  for (uint64_t size : sizes)
    for (const std::string& soupName : soups) {
      Soup s;
      makeSoup(size, soupName == "perturbed", normals, s);
      const bool exact = soupName == "exact";
      Row row;
      row.soup = soupName;
      row.triangles = s.triangles;
      row.corners = s.triangles * 3;
      if (!quiet)
        std::fprintf(stderr, "  %s soup, %s triangles (torus %ux%u), %d reps...\n", soupName.c_str(),
                     fmtCount(s.triangles).c_str(), s.U, s.V, reps);
      {
        std::string v = validate(s.stream);
        if (!v.empty()) {
          std::fprintf(stderr, "restyle_bench_reconstruct: invalid stream: %s\n", v.c_str());
          return 1;
        }
      }
      Meshopt mo;
      mo.reserve(row.corners);
      Frame fb, fc, fm, floc, fall;
      FrameCache cache, moving_cache;
      Stream turning = s.stream;  // the same list, its modelview turning a little every frame
      std::vector<std::vector<StepTime>> b_steps, c_steps, m_steps;
      // Round 0 is the warm-up (and fills the cache); rounds 1..reps count.
      for (int r = 0; r <= reps; ++r) {
        double t;
        t = timeMs([&] { mo.weld(s); });
        if (r) row.weld.ms.push_back(t);
        t = timeMs([&] { mo.weldAdjacency(s); });
        if (r) row.weld_adj.ms.push_back(t);
        t = timeMs([&] { buildFrame(s.stream, ob, fb, nullptr); });
        if (r) row.b.ms.push_back(t), b_steps.push_back(fb.times);
        t = timeMs([&] { buildFrame(s.stream, oc, fc, &cache); });
        if (r) row.c.ms.push_back(t), c_steps.push_back(fc.times);
        turning.transforms[0] = makeTransform(0.01 * (r + 1));
        t = timeMs([&] { buildFrame(turning, oc, fm, &moving_cache); });
        if (r) row.moving.ms.push_back(t), m_steps.push_back(fm.times);
        t = timeMs([&] { buildFrame(s.stream, oloc, floc, nullptr); });
        if (r) row.loc.ms.push_back(t);
        t = timeMs([&] { buildFrame(s.stream, oall, fall, nullptr); });
        if (r) row.all.ms.push_back(t);
      }
      auto medianSteps = [](const Times& t, const std::vector<std::vector<StepTime>>& steps) {
        double med = t.median();
        size_t best = 0;
        for (size_t i = 0; i < t.ms.size(); ++i)
          if (std::fabs(t.ms[i] - med) < std::fabs(t.ms[best] - med)) best = i;
        return steps.empty() ? std::vector<StepTime>{} : steps[best];
      };
      row.b_steps = medianSteps(row.b, b_steps);
      row.c_steps = medianSteps(row.c, c_steps);
      row.moving_steps = medianSteps(row.moving, m_steps);
      row.locations = fb.locations.size();
      row.vertices = fb.vertices.size();
      row.edges = fb.edges.size();
      row.silhouettes = fb.silhouettes;
      row.creases = fb.creases;
      row.cache_hits = fc.cache_hits;
      row.meshopt_unique = mo.unique;

      // Checks (not timed).
      Reference ref = reference(s, mo, ob.crease_degrees);
      if (exact) {
        if (mo.unique != s.expected_locations)
          row.problems.push_back("meshopt unique " + std::to_string(mo.unique) + " != " + std::to_string(s.expected_locations));
        if (ref.meshopt_boundary) row.problems.push_back("meshopt adjacency: " + std::to_string(ref.meshopt_boundary) + " open edges");
        if (ref.edges != s.triangles * 3 / 2 || ref.boundary || ref.nonmanifold)
          row.problems.push_back("reference mesh not a closed manifold");
        if (fb.locations.size() != mo.unique)
          row.problems.push_back("restyle locations " + std::to_string(fb.locations.size()) + " != meshopt unique " + std::to_string(mo.unique));
      }
      checkFrameAgainst("(b)", fb, s, ref, exact, row);
      checkFrameAgainst("(c)", fc, s, ref, exact, row);
      checkFrameAgainst("locations", floc, s, ref, exact, row);
      checkFrameAgainst("all", fall, s, ref, exact, row);
      if (fc.cache_hits == 0) row.problems.push_back("(c): no cache hit");
      if (fm.cache_hits == 0) row.problems.push_back("(m): no cache hit");
      {
        // (m) against an uncached build of its last view.
        Frame fresh;
        buildFrame(turning, ob, fresh, nullptr);
        if (fm.edges.size() != fresh.edges.size() || fm.silhouettes != fresh.silhouettes ||
            fm.creases != fresh.creases || fm.locations != fresh.locations || fm.face_normals != fresh.face_normals)
          row.problems.push_back("(m) differs from an uncached build of its view");
      }
      if (fc.edges.size() != fb.edges.size() || fc.silhouettes != fb.silhouettes || fc.creases != fb.creases ||
          fc.locations.size() != fb.locations.size())
        row.problems.push_back("(c) differs from (b)");
      if (fb.cache_hits) row.problems.push_back("(b) reports cache hits without a cache");
      if ((fb.computed & kNeedsB) != kNeedsB || (fall.computed & kNeedAll) != kNeedAll || !(floc.computed & kNeedLocations))
        row.problems.push_back("a build computed less than asked");
      if (floc.computed & kNeedEdges) row.problems.push_back("locations-only build computed edges");
      row.rss_mib = peakRssMiB();
      rows.push_back(std::move(row));
    }

  // ---- Report ----
  std::printf("Torus soups (closed, %s), one display-list batch, positions as floats%s; %d repetitions after one "
              "warm-up, interleaved; times in ms, best / median. meshoptimizer %d.%d gets packed float3 "
              "positions (its best case); restyle also transforms to eye space.\n\n",
              "every triangle's corners written out", normals ? " plus normals" : "", reps,
              MESHOPTIMIZER_VERSION / 1000, (MESHOPTIMIZER_VERSION % 1000) / 10);
  std::printf("| triangles | soup | restyle weld+edges+flags (b) | meshopt weld | meshopt weld+adjacency | (b) / meshopt weld "
              "| restyle cached (c) | (b) / cached | restyle cached, view turning (m) | (b) / (m) |\n");
  std::printf("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", fmtCount(r.triangles).c_str(), r.soup.c_str(),
                fmtMs(r.b).c_str(), fmtMs(r.weld).c_str(), fmtMs(r.weld_adj).c_str(),
                fmtRatio(r.b.median() / r.weld.median()).c_str(), fmtMs(r.c).c_str(),
                fmtRatio(r.b.median() / r.c.median()).c_str(), fmtMs(r.moving).c_str(),
                fmtRatio(r.b.median() / r.moving.median()).c_str());
  std::printf("\nRatios are of medians. (b): needs edges,silhouettes,creases (with what they imply), no cache. "
              "(c): the same, the mesh already in a FrameCache (unchanged display list) and the view unchanged, built "
              "again into the same Frame: the whole frame is kept (its content keys are still hashed). (m): the same "
              "while the view turns by 0.01 rad every frame: the mesh, edges and adjacency come from the cache, the "
              "eye-space locations, face normals, facing and flags are redone.\n\n");

  std::printf("| triangles | soup | restyle locations only | restyle all needs | ns per corner (b) | locations | meshopt unique "
              "| vertices | edges | silhouettes | creases | peak RSS MiB | checks |\n");
  std::printf("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
  bool all_ok = true;
  for (const Row& r : rows) {
    std::string checks = r.problems.empty() ? "ok" : std::to_string(r.problems.size()) + " failed";
    all_ok = all_ok && r.problems.empty();
    char ns[32];
    std::snprintf(ns, sizeof ns, "%.1f", r.b.median() * 1e6 / r.corners);
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.0f | %s |\n", fmtCount(r.triangles).c_str(),
                r.soup.c_str(), fmtMs(r.loc).c_str(), fmtMs(r.all).c_str(), ns, fmtCount(r.locations).c_str(),
                fmtCount(r.meshopt_unique).c_str(), fmtCount(r.vertices).c_str(), fmtCount(r.edges).c_str(),
                fmtCount(r.silhouettes).c_str(), fmtCount(r.creases).c_str(), r.rss_mib, checks.c_str());
  }
  std::printf("\nChecks: checkFrame; locations = meshoptimizer's unique vertices = U·V on the exact soup (the "
              "perturbed soup must weld to the same count: meshoptimizer welds only bitwise-equal vertices); "
              "E = 3F/2, no boundary or non-manifold edge; silhouettes and creases equal a brute-force double-precision "
              "reference built on meshoptimizer's indexed mesh; the cached build equals the uncached one.\n");
  for (const Row& r : rows)
    for (const std::string& p : r.problems)
      std::printf("- check failed, %s triangles %s: %s\n", fmtCount(r.triangles).c_str(), r.soup.c_str(), p.c_str());

  // Steps of (b) and (c), from the repetition closest to the median.
  std::vector<std::string> names;
  for (const Row& r : rows)
    for (const auto* steps : {&r.b_steps, &r.c_steps, &r.moving_steps})
      for (const StepTime& st : *steps)
        if (std::find(names.begin(), names.end(), st.step) == names.end()) names.push_back(st.step);
  if (!names.empty()) {
    std::printf("\nWhere (b), (c) and (m) spend their time (Frame::times of the repetition nearest the median, ms):\n\n");
    std::printf("| triangles | soup | build |");
    for (const std::string& n : names) std::printf(" %s |", n.c_str());
    std::printf("\n| ---: | --- | --- |");
    for (size_t i = 0; i < names.size(); ++i) std::printf(" ---: |");
    std::printf("\n");
    for (const Row& r : rows)
      for (int k = 0; k < 3; ++k) {
        const auto& steps = k == 2 ? r.moving_steps : k ? r.c_steps : r.b_steps;
        std::printf("| %s | %s | %s |", fmtCount(r.triangles).c_str(), r.soup.c_str(),
                    k == 2 ? "(m) cached, turning" : k ? "(c) cached" : "(b)");
        for (const std::string& n : names) {
          double ms = -1;
          for (const StepTime& st : steps)
            if (st.step == n) ms = (ms < 0 ? 0 : ms) + st.ms;
          if (ms < 0) std::printf(" |");
          else std::printf(" %.3f |", ms);
        }
        std::printf("\n");
      }
  }

  // Goals (issue 3), on the exact soup's medians.
  const Row* largest = nullptr;
  for (const Row& r : rows)
    if (r.soup == "exact" && (!largest || r.triangles > largest->triangles)) largest = &r;
  std::printf("\nGoals (issue 3), judged on the medians of the exact soup:\n\n");
  if (largest) {
    double rb = largest->b.median(), rw = largest->weld.median();
    bool at1m = largest->triangles >= 1000000;
    std::printf("- Weld + edges + flags for %s%s triangles in less time than meshoptimizer's weld alone: %s "
                "(%.1f ms against %.1f ms, %s).\n",
                at1m ? "all " : "", fmtCount(largest->triangles).c_str(), rb < rw ? "**met**" : "**not met**", rb, rw,
                fmtRatio(rb / rw).c_str());
    if (!at1m) std::printf("  (The issue asks this at 1,000,000 triangles; this run's largest size is smaller.)\n");
    std::string failed;
    double worst = INFINITY;
    for (const Row& r : rows) {
      if (r.soup != "exact") continue;
      double ratio = r.b.median() / r.c.median();
      worst = std::min(worst, ratio);
      if (!(ratio >= 20)) failed += (failed.empty() ? "" : ", ") + fmtCount(r.triangles);
    }
    std::printf("- Cached path for unchanged geometry at least 20× faster than a rebuild: %s (smallest ratio %s%s%s).\n",
                failed.empty() ? "**met** at every size" : "**not met**", fmtRatio(worst).c_str(),
                failed.empty() ? "" : "; below 20× at ", failed.c_str());
    double worst_moving = INFINITY;
    for (const Row& r : rows)
      if (r.soup == "exact") worst_moving = std::min(worst_moving, r.b.median() / r.moving.median());
    std::printf("  With the view turning (m), where the matrices and view-dependent flags are redone every frame, "
                "the cached path is %s faster than a rebuild at worst%s.\n",
                fmtRatio(worst_moving).c_str(), worst_moving >= 20 ? " (also 20× or more)" : " (below 20×)");
  } else {
    std::printf("- not judged: no exact soup in this run.\n");
  }
  if (!all_ok) std::printf("- Some output checks failed (listed above): the timings compare unequal work.\n");
  return all_ok ? 0 : 1;
}
