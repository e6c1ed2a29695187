// Welding tolerance against the truth (issue 6, benchmark 3, "welding
// tolerance: false merges and false splits on scenes with known topology and
// perturbed copies, against time").
//
// Every scene is built from meshes whose topology is known (a closed torus,
// a sphere, a cube whose corners are split by per-face colours and normals,
// two cubes touching face on face with their corners apart, two sheets a
// known gap apart in one object or in two), then written out as a triangle
// soup: every triangle's corners separately, as a program drawing with
// glBegin(GL_TRIANGLES) does. The first copy of each true location is
// exact; every later copy is moved by a known distance in a random
// direction. buildFrame (needs: edges) welds them, and each corner's frame
// location is compared with its true location:
//
//   false merge  a frame location that holds k > 1 true locations counts
//                k - 1 (true locations that lost their identity)
//   false split  a true location spread over k > 1 frame locations counts
//                k - 1 (extra locations: they open the mesh, each split
//                corner leaving boundary edges behind)
//
// Two sweeps:
//   relative  the perturbation and the gaps as multiples of the tolerance
//             in force (0.1x ... 10x), at several tolerances: below 1x a
//             copy must weld and a gap must close, above it must not (the
//             contract in scene/frame.h, BuildOptions::weld_tolerance)
//   absolute  a "noisy program": the copies a fixed 1e-5 of the extent
//             apart, the gaps a fixed 1e-3 of the extent, and the
//             tolerance swept from 1e-7 to 1e-2: splits while the
//             tolerance is below the noise, merges once it passes the gap
//             and the mesh's own edge length, the time per build alongside
//
// Checks (exit status 1 when one fails; the tables still print):
// checkFrame on every build, every corner's frame location within the
// object's plus the frame's tolerance of the corner (the weld's bound), and
// every triangle accounted for.
//
// Usage: restyle_bench_weld [--reps N] [--plots DIR] [--quick]
// --plots DIR writes DIR/weld-perturbation.png and DIR/weld-tolerance.png
// (gnuplot); --quick runs fewer tolerances (for a smoke test).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bench/plot.h"
#include "bench/stats.h"
#include "scene/frame.h"
#include "scene/stream.h"
#include "scene/weld.h"
#include "tests/unit/frame_testing.h"

namespace rs = restyle::scene;
namespace rt = restyle::scene::testing;
using rt::operator*;

namespace {

using Clock = std::chrono::steady_clock;

using restyle::bench::median;

// One object of a scene: an indexed mesh under its own modelview (a new
// modelview makes a new object, so the cross-object weld in eye space runs).
struct Part {
  rt::Mesh mesh;
  rt::Mat4 modelview = rt::identity();
};

struct Scene {
  std::string name;
  std::vector<Part> parts;
};

enum class Kind { Torus, Sphere, SplitCube, TouchingCubes, SheetsOneObject, SheetsTwoObjects, FineTorus };

const char* kindName(Kind k) {
  switch (k) {
    case Kind::Torus: return "closed torus 48x24";
    case Kind::Sphere: return "sphere (icosphere, 1,280 triangles)";
    case Kind::SplitCube: return "cube, corners split by per-face colours";
    case Kind::TouchingCubes: return "two cubes touching, corners apart";
    case Kind::SheetsOneObject: return "two sheets a gap apart, one object";
    case Kind::SheetsTwoObjects: return "two sheets a gap apart, two objects";
    case Kind::FineTorus: return "closed torus 256x128";
  }
  return "?";
}

bool hasGap(Kind k) { return k == Kind::SheetsOneObject || k == Kind::SheetsTwoObjects; }

rt::Mesh appended(rt::Mesh a, const rt::Mesh& b) {
  const uint32_t base = uint32_t(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  a.colors.insert(a.colors.end(), b.colors.begin(), b.colors.end());
  for (uint32_t i : b.triangles) a.triangles.push_back(base + i);
  return a;
}

// The sheets are 8x8 grids over [-1,1]^2; the second one `gap` above the
// first (in its data, or through its own modelview).
Scene makeScene(Kind k, double gap) {
  Scene s;
  s.name = kindName(k);
  switch (k) {
    case Kind::Torus: s.parts.push_back({rt::torus(48, 24), rt::identity()}); break;
    case Kind::Sphere: s.parts.push_back({rt::icosphere(3), rt::identity()}); break;
    case Kind::SplitCube: s.parts.push_back({rt::coloredCube(), rt::identity()}); break;
    case Kind::TouchingCubes:
      // Cube B's face x = -1 lies on cube A's face x = 1, shifted by half a
      // side in y and a quarter in z: the faces touch, no corner is shared.
      s.parts.push_back({rt::cube(), rt::identity()});
      s.parts.push_back({rt::cube(), rt::translate(2, 0.5, 0.25)});
      break;
    case Kind::SheetsOneObject: {
      rt::Mesh top = rt::grid(8, 8);
      for (auto& p : top.positions) p[2] = float(gap);
      s.parts.push_back({appended(rt::grid(8, 8), top), rt::identity()});
      break;
    }
    case Kind::SheetsTwoObjects:
      s.parts.push_back({rt::grid(8, 8), rt::identity()});
      s.parts.push_back({rt::grid(8, 8), rt::translate(0, 0, gap)});
      break;
    case Kind::FineTorus: s.parts.push_back({rt::torus(256, 128), rt::identity()}); break;
  }
  return s;
}

rt::Vec3 eyeOf(const rt::Mat4& mv, const std::array<float, 3>& p) {
  const rt::Vec4 e = rt::apply(mv, {p[0], p[1], p[2], 1.0});
  return {e[0], e[1], e[2]};
}

// The tolerance buildFrame uses for a set of points (scene/weld.h's rule).
struct Box {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void add(const rt::Vec3& p) {
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  double tolerance(double relative) const { return rs::weldTolerance(relative, lo, hi); }
  double extent() const {
    double e2 = 0;
    for (int k = 0; k < 3; ++k) e2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return std::sqrt(e2);
  }
};

struct Tolerances {
  std::vector<double> part;  // each object's, in object space
  double frame = 0;          // the cross-object weld's, in eye space
  double extent = 0;         // of the whole frame in eye space
};

Tolerances tolerancesOf(const Scene& s, double relative) {
  Tolerances t;
  Box all;
  for (const Part& p : s.parts) {
    Box b;
    for (const auto& q : p.mesh.positions) {
      b.add({q[0], q[1], q[2]});
      all.add(eyeOf(p.modelview, q));
    }
    t.part.push_back(b.tolerance(relative));
  }
  t.frame = all.tolerance(relative);
  t.extent = all.extent();
  return t;
}

// The soup of a scene: every corner written out, the first copy of each
// true location exact, later ones moved by `perturb[part]` in a random
// direction. truth[c] is corner c's true location.
struct Soup {
  rs::Stream stream;
  std::vector<uint32_t> truth;
  std::vector<rt::Vec3> eye;   // each corner's eye-space position as written (after float rounding)
  std::vector<uint32_t> part;  // each corner's part
  uint32_t true_locations = 0;
  uint64_t copies = 0;         // corners that are not the first copy of their true location
};

rt::Vec3 randomDirection(rt::Rng& rng) {
  for (;;) {
    const rt::Vec3 d{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double n = rt::norm(d);
    if (n > 0.1 && n <= 1) return rt::mul(d, 1 / n);
  }
}

Soup makeSoup(const Scene& s, const std::vector<double>& perturb, uint64_t seed) {
  Soup out;
  rt::StreamBuilder b(rt::orthoView());
  rt::Rng rng(seed);
  for (size_t pi = 0; pi < s.parts.size(); ++pi) {
    const Part& p = s.parts[pi];
    // True locations: equal positions in the indexed mesh (the split cube
    // has 24 positions at 8 places).
    std::map<std::array<float, 3>, uint32_t> ids;
    std::vector<uint32_t> id_of(p.mesh.positions.size());
    for (size_t i = 0; i < p.mesh.positions.size(); ++i) {
      auto [it, fresh] = ids.emplace(p.mesh.positions[i], out.true_locations);
      if (fresh) ++out.true_locations;
      id_of[i] = it->second;
    }
    std::vector<uint8_t> seen(out.true_locations, 0);
    rt::Mesh soup;
    for (uint32_t i : p.mesh.triangles) {
      std::array<float, 3> q = p.mesh.positions[i];
      const uint32_t id = id_of[i];
      if (seen[id]) {
        const rt::Vec3 d = rt::mul(randomDirection(rng), perturb[pi]);
        for (int k = 0; k < 3; ++k) q[k] = float(double(q[k]) + d[k]);
        ++out.copies;
      }
      seen[id] = 1;
      soup.triangles.push_back(uint32_t(soup.positions.size()));
      soup.positions.push_back(q);
      if (!p.mesh.normals.empty()) soup.normals.push_back(p.mesh.normals[i]);
      if (!p.mesh.colors.empty()) soup.colors.push_back(p.mesh.colors[i]);
      out.truth.push_back(id);
      out.eye.push_back(eyeOf(p.modelview, q));
      out.part.push_back(uint32_t(pi));
    }
    b.addTriangles(soup, p.modelview);
  }
  out.stream = std::move(b.stream);
  return out;
}

struct Result {
  uint64_t merges = 0, splits = 0;            // counts as defined at the top
  uint64_t merged_true = 0, split_true = 0;   // true locations in a merge / split
  uint64_t locations = 0, boundary = 0;
  double ms = 0;                              // median time per build
  bool skipped = false;
};

int g_failures = 0;
void fail(const std::string& what) {
  ++g_failures;
  if (g_failures <= 20) std::fprintf(stderr, "restyle_bench_weld: check failed: %s\n", what.c_str());
}

Result measure(const Scene& scene, const Soup& soup, const Tolerances& tol, double relative, int reps,
               rs::Frame& frame) {
  rs::BuildOptions o;
  o.needs = rs::kNeedEdges;
  o.weld_tolerance = relative;
  std::vector<double> ms;
  for (int r = 0; r < reps + 1; ++r) {
    const auto t0 = Clock::now();
    rs::buildFrame(soup.stream, o, frame);
    const double t = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (r > 0) ms.push_back(t);  // the first build warms the Frame's arrays
  }
  Result res;
  res.ms = median(ms);
  const std::string label = scene.name + " at " + std::to_string(relative);
  if (std::string p = rs::checkFrame(frame); !p.empty()) fail(label + ": " + p);
  if (frame.triangles.size() * 3 != soup.truth.size()) {
    fail(label + ": " + std::to_string(frame.triangles.size()) + " triangles of " +
         std::to_string(soup.truth.size() / 3));
    return res;
  }
  res.locations = frame.locations.size();
  res.boundary = frame.boundary;
  std::vector<std::vector<uint32_t>> of_truth(soup.true_locations), of_location(frame.locations.size());
  double worst = 0;
  for (size_t c = 0; c < soup.truth.size(); ++c) {
    const uint32_t loc = frame.vertices[frame.triangles[c / 3].v[c % 3]].location;
    of_truth[soup.truth[c]].push_back(loc);
    of_location[loc].push_back(soup.truth[c]);
    // The weld's bound: a corner joins a representative within the object's
    // tolerance, which joins one within the frame's (and float rounding).
    const double d = rt::norm(rt::sub(rt::v3(frame.locations[loc]), soup.eye[c]));
    const double bound = tol.part[soup.part[c]] + tol.frame + 4e-7 * (1 + rt::norm(soup.eye[c]));
    worst = std::max(worst, d / bound);
  }
  if (worst > 1) fail(label + ": a corner's location is " + std::to_string(worst) + "x the weld's bound away");
  for (auto* sets : {&of_truth, &of_location}) {
    for (auto& v : *sets) {
      std::sort(v.begin(), v.end());
      v.erase(std::unique(v.begin(), v.end()), v.end());
    }
  }
  std::vector<uint8_t> merged(soup.true_locations, 0);
  for (const auto& v : of_location)
    if (v.size() > 1) {
      res.merges += v.size() - 1;
      for (uint32_t id : v) merged[id] = 1;
    }
  for (const auto& v : of_truth)
    if (v.size() > 1) res.splits += v.size() - 1, ++res.split_true;
  res.merged_true = uint64_t(std::count(merged.begin(), merged.end(), uint8_t(1)));
  return res;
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
std::string fmtMs(double v) {
  char b[32];
  std::snprintf(b, sizeof b, v >= 10 ? "%.1f" : v >= 1 ? "%.2f" : "%.3f", v);
  return b;
}
std::string fmtG(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

const std::vector<Kind> kAllKinds = {Kind::Torus,           Kind::Sphere,           Kind::SplitCube,
                                     Kind::TouchingCubes,   Kind::SheetsOneObject,  Kind::SheetsTwoObjects,
                                     Kind::FineTorus};

}  // namespace

int main(int argc, char** argv) {
  int reps = 5;
  bool quick = false;
  std::string plots;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--plots" && i + 1 < argc) plots = argv[++i];
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "usage: restyle_bench_weld [--reps N] [--plots DIR] [--quick]\n");
      return 2;
    }
  }
  rs::Frame frame;
  const auto t_start = Clock::now();

  // ---- Sweep 1: perturbations and gaps relative to the tolerance in force.
  const std::vector<double> factors = {0, 0.1, 0.5, 0.9, 1.1, 2, 10};
  const std::vector<double> rel_tols = quick ? std::vector<double>{1e-6} : std::vector<double>{1e-7, 1e-6, 1e-5, 1e-4};
  const double kDefault = 1e-6;
  // [tolerance][kind][factor]
  std::vector<std::vector<std::vector<Result>>> rel(rel_tols.size());
  std::vector<std::vector<Soup>> soups_at_default;  // for the counts column
  std::vector<uint64_t> true_locs(kAllKinds.size()), copies(kAllKinds.size());
  for (size_t ti = 0; ti < rel_tols.size(); ++ti) {
    rel[ti].resize(kAllKinds.size());
    for (size_t ki = 0; ki < kAllKinds.size(); ++ki) {
      const Kind kind = kAllKinds[ki];
      for (double f : factors) {
        if (hasGap(kind) && f == 0) {
          // A gap of 0 puts the two sheets in one place: no truth to count against.
          rel[ti][ki].push_back(Result{});
          rel[ti][ki].back().skipped = true;
          continue;
        }
        // The gap scenes: the gap is f times the tolerance that decides it
        // (the object's for one object, the frame's across two); the
        // copies are exact there, so what is measured is the gap alone.
        Scene scene = makeScene(kind, 0);
        Tolerances tol = tolerancesOf(scene, rel_tols[ti]);
        std::vector<double> perturb(scene.parts.size(), 0);
        if (hasGap(kind)) {
          const double g = f * (kind == Kind::SheetsOneObject ? tol.part[0] : tol.frame);
          scene = makeScene(kind, g);
          tol = tolerancesOf(scene, rel_tols[ti]);
        } else {
          for (size_t p = 0; p < perturb.size(); ++p) perturb[p] = f * tol.part[p];
        }
        const Soup soup = makeSoup(scene, perturb, 0x5eed + ki);
        true_locs[ki] = soup.true_locations;
        copies[ki] = soup.copies;
        rel[ti][ki].push_back(measure(scene, soup, tol, rel_tols[ti], kind == Kind::FineTorus ? reps : 1, frame));
      }
    }
  }

  std::printf("Each scene is a triangle soup (every triangle's corners written separately; the first copy of each "
              "true location exact, every later copy moved by the given distance in a random direction) built by "
              "`buildFrame` with needs edges, under an orthographic view and identity modelviews (eye space = object "
              "space, so the tolerance in force is known: `weldTolerance` of scene/weld.h, the relative tolerance "
              "times the diagonal of the points' box). *merges*: for every frame location holding k > 1 true "
              "locations, k − 1; *splits*: for every true location spread over k > 1 frame locations, k − 1. In the "
              "gap scenes the copies are exact and the gap is the multiple of the tolerance (the object's for one "
              "object, the cross-object weld's for two; a gap of 0 is no test) and elsewhere it is the perturbation. The "
              "cross-object weld's tolerance is relative to the whole frame's extent: two objects side by side weld "
              "copies a little farther apart than one object does (the touching cubes at 1.1×).\n\n");
  for (size_t ti = 0; ti < rel_tols.size(); ++ti) {
    if (rel_tols[ti] != kDefault) continue;
    std::printf("At the default tolerance (%g of the extent), merges / splits for each perturbation or gap, as a "
                "multiple of the tolerance:\n\n",
                kDefault);
    std::printf("| scene | true locations | copies |");
    for (double f : factors) std::printf(" %s× |", fmtG(f).c_str());
    std::printf(" boundary edges at the first column / 1.1× | ms per build (first column) |\n| --- | ---: | ---: |");
    for (size_t i = 0; i < factors.size(); ++i) std::printf(" :---: |");
    std::printf(" ---: | ---: |\n");
    for (size_t ki = 0; ki < kAllKinds.size(); ++ki) {
      std::printf("| %s | %s | %s |", kindName(kAllKinds[ki]), fmtCount(true_locs[ki]).c_str(),
                  fmtCount(copies[ki]).c_str());
      for (const Result& r : rel[ti][ki]) {
        if (r.skipped) std::printf(" – |");
        else std::printf(" %s / %s |", fmtCount(r.merges).c_str(), fmtCount(r.splits).c_str());
      }
      const Result& r0 = rel[ti][ki][rel[ti][ki][0].skipped ? 1 : 0];
      std::printf(" %s / %s | %s |\n", fmtCount(r0.boundary).c_str(), fmtCount(rel[ti][ki][4].boundary).c_str(),
                  fmtMs(r0.ms).c_str());
    }
  }
  // The same contract at the other tolerances: where the result departs
  // from the ideal (no split and no merge below 1x; every copy split and no
  // gap closed above), summed over the scenes.
  std::printf("\nAt every tolerance, summed over the scenes: *wrong* counts the merges and splits the tolerance "
              "does not ask for (a split below 1×, a merge of a gap above 1×, any merge in the other scenes), "
              "*expected* those it does (every perturbed copy split above 1×, every gap closed below it).\n\n");
  std::printf("| tolerance |");
  for (double f : factors) std::printf(" %s× wrong / expected |", fmtG(f).c_str());
  std::printf("\n| ---: |");
  for (size_t i = 0; i < factors.size(); ++i) std::printf(" :---: |");
  std::printf("\n");
  // For the plot: the share of perturbed copies left apart, per tolerance.
  std::vector<std::string> split_rows;
  for (size_t ti = 0; ti < rel_tols.size(); ++ti) {
    std::printf("| %g |", rel_tols[ti]);
    for (size_t fi = 0; fi < factors.size(); ++fi) {
      uint64_t wrong = 0, expected = 0, split = 0, all_copies = 0, closed = 0, gaps = 0;
      for (size_t ki = 0; ki < kAllKinds.size(); ++ki) {
        const Result& r = rel[ti][ki][fi];
        if (r.skipped) continue;
        if (hasGap(kAllKinds[ki])) {
          // Closing the gap merges the 81 points of one sheet into the other's.
          const uint64_t sheet = true_locs[ki] / 2;
          ++gaps;
          if (r.merges >= sheet) ++closed;
          (factors[fi] < 1 ? expected : wrong) += r.merges;
          wrong += r.splits;
        } else {
          wrong += r.merges;
          (factors[fi] < 1 ? wrong : expected) += r.splits;
          split += r.splits;
          all_copies += copies[ki];
        }
      }
      std::printf(" %s / %s |", fmtCount(wrong).c_str(), fmtCount(expected).c_str());
      char b[128];
      std::snprintf(b, sizeof b, "%g %g %s", factors[fi] == 0 ? 0.03 : factors[fi],
                    all_copies ? double(split) / double(all_copies) : 0.0,
                    gaps ? fmtG(double(closed) / double(gaps)).c_str() : "NaN");
      split_rows.push_back(std::string(b));
    }
    split_rows.push_back("");
    split_rows.push_back("");
    std::printf("\n");
  }

  // ---- Sweep 2: a noisy program, the tolerance swept.
  const double kNoise = 1e-5, kGap = 1e-3;  // of the extent
  const std::vector<Kind> noisy = {Kind::Torus, Kind::Sphere, Kind::TouchingCubes, Kind::SheetsOneObject,
                                   Kind::SheetsTwoObjects, Kind::FineTorus};
  const std::vector<double> sweep =
      quick ? std::vector<double>{1e-6, 1e-4, 1e-2}
            : std::vector<double>{1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2};
  std::vector<std::vector<Result>> abs(sweep.size());
  std::vector<uint64_t> noisy_true(noisy.size());
  for (size_t ti = 0; ti < sweep.size(); ++ti)
    for (size_t ki = 0; ki < noisy.size(); ++ki) {
      const Kind kind = noisy[ki];
      Scene scene = makeScene(kind, 0);
      const double extent = tolerancesOf(scene, 1).extent;
      if (hasGap(kind)) scene = makeScene(kind, kGap * extent);
      const Tolerances tol = tolerancesOf(scene, sweep[ti]);
      const std::vector<double> perturb(scene.parts.size(), kNoise * extent);
      const Soup soup = makeSoup(scene, perturb, 0xabc + ki);
      noisy_true[ki] = soup.true_locations;
      abs[ti].push_back(measure(scene, soup, tol, sweep[ti], reps, frame));
    }
  std::printf("\nA noisy program: every copy of a location %g of the scene's extent from the first (a program that "
              "recomputes its vertices per triangle, in float), the sheets %g of the extent apart, and the tolerance "
              "swept. Merges / splits, and the median time per build (ms, needs edges, %d repetitions; the 256x128 "
              "torus has 65,536 triangles).\n\n",
              kNoise, kGap, reps);
  std::printf("| tolerance |");
  for (Kind k : noisy) std::printf(" %s |", kindName(k));
  std::printf(" ms per build (torus 256x128) |\n| ---: |");
  for (size_t i = 0; i < noisy.size(); ++i) std::printf(" :---: |");
  std::printf(" ---: |\n");
  std::vector<std::string> tol_rows;
  for (size_t ti = 0; ti < sweep.size(); ++ti) {
    std::printf("| %g |", sweep[ti]);
    std::string row = fmtG(sweep[ti]);
    for (size_t ki = 0; ki < noisy.size(); ++ki) {
      const Result& r = abs[ti][ki];
      std::printf(" %s / %s |", fmtCount(r.merges).c_str(), fmtCount(r.splits).c_str());
      char b[96];
      std::snprintf(b, sizeof b, " %g %g %g", double(r.merged_true) / double(noisy_true[ki]),
                    double(r.split_true) / double(noisy_true[ki]), r.ms);
      row += b;
    }
    std::printf(" %s |\n", fmtMs(abs[ti].back().ms).c_str());
    tol_rows.push_back(row);
  }
  std::printf("\nTotal %.1f s. Checks: ", std::chrono::duration<double>(Clock::now() - t_start).count());
  if (g_failures) std::printf("**%d failed** (see stderr).\n", g_failures);
  else
    std::printf("checkFrame on every build; every corner's location within its object's plus the frame's tolerance "
                "of the corner; every triangle kept; ok.\n");

  if (!plots.empty()) {
    std::string error;
    std::string s = restyle::bench::datablock("d", split_rows);
    s += "set title 'Perturbed copies and gaps against the weld tolerance (" + std::to_string(rel_tols.size()) +
         " tolerances, all scenes)'\n"
         "set logscale x\nset xlabel 'perturbation or gap, in tolerances (0 drawn at 0.03)'\n"
         "set ylabel 'share'\nset yrange [-0.05:1.05]\nset key outside right\nset grid\n"
         "set arrow from 1, graph 0 to 1, graph 1 nohead dt 2\n"
         "plot for [i=0:" +
         std::to_string(rel_tols.size() - 1) +
         "] $d index i using 1:2 with linespoints lw 2 title sprintf('copies left apart, tolerance %s', word('";
    for (double t : rel_tols) s += fmtG(t) + " ";
    s += "', i+1)), for [i=0:" + std::to_string(rel_tols.size() - 1) +
         "] $d index i using 1:3 with linespoints dt 3 title sprintf('gaps closed, tolerance %s', word('";
    for (double t : rel_tols) s += fmtG(t) + " ";
    s += "', i+1))\n";
    if (!restyle::bench::gnuplot(s, plots + "/weld-perturbation.png", error, 1100, 560)) fail(error);

    std::string t = restyle::bench::datablock("d", tol_rows);
    t += "set multiplot layout 2,1 title 'A noisy program (copies " + fmtG(kNoise) + ", gaps " + fmtG(kGap) +
         " of the extent): errors and time against the tolerance'\n"
         "set logscale x\nset grid\nset key outside right\nset lmargin at screen 0.08\nset rmargin at screen 0.6\n"
         "set ylabel 'share of true locations'\n"
         "set yrange [-0.05:1.05]\nset format x ''\nplot ";
    for (size_t ki = 0; ki < noisy.size(); ++ki) {
      const int c = int(2 + 3 * ki);
      t += std::string(ki ? ", " : "") + "$d using 1:" + std::to_string(c) + " with linespoints lc " +
           std::to_string(ki + 1) + " lw 2 title '" + kindName(noisy[ki]) + ": merged', $d using 1:" +
           std::to_string(c + 1) + " with linespoints lc " + std::to_string(ki + 1) + " dt 2 title 'split'";
    }
    t += "\nset format x '%g'\nset xlabel 'relative weld tolerance (BuildOptions::weld_tolerance)'\n"
         "set ylabel 'ms per build'\nset autoscale y\nset logscale y\nplot ";
    for (size_t ki = 0; ki < noisy.size(); ++ki)
      t += std::string(ki ? ", " : "") + "$d using 1:" + std::to_string(4 + 3 * ki) + " with linespoints lc " +
           std::to_string(ki + 1) + " lw 2 title '" + kindName(noisy[ki]) + "'";
    t += "\nunset multiplot\n";
    if (!restyle::bench::gnuplot(t, plots + "/weld-tolerance.png", error, 1000, 760)) fail(error);
  }
  return g_failures ? 1 : 0;
}
