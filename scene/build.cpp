// Scene reconstruction: a Stream to a Frame (HijackGL §3: welded locations,
// edges with their faces, silhouettes and creases; Mohr & Gleicher §3).
//
// The work is split by range (a run of batches under one modelview and
// projection). Each range's object-space mesh (objects.cpp: locations
// welded in object space, vertices, primitives, and edges with their faces)
// depends only on its data, so the FrameCache keeps it across frames.
//
// Per frame the meshes' locations go to eye space, where they weld across
// ranges (a cube drawn as six quads under six matrices becomes one closed
// mesh of 8 locations). A range whose eye-space bounding box, grown by the
// tolerance, meets no other range's of its projection, and whose modelview
// provably keeps its locations more than the tolerance apart, cannot weld
// with anything: its locations, vertices, triangles and edges are its
// mesh's, renumbered, exactly what the full weld would give. Only the other
// ranges go through the eye-space weld and have their edges rebuilt. Then
// the view-dependent steps (view.cpp).
//
// With a cache, the working arrays of the last frame are kept (FrameWork):
// building into the same Frame again keeps everything when nothing changed,
// and the topology when only the matrices did.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "scene/build_internal.h"

namespace restyle::scene {

namespace {

using Clock = std::chrono::steady_clock;

bool g_shortcuts = true;
std::atomic<uint64_t> g_stamp{0};

class StepTimer {
 public:
  explicit StepTimer(Frame& f) : f_(f), t_(Clock::now()) {}
  void done(const char* step) {
    const auto now = Clock::now();
    f_.times.push_back({step, std::chrono::duration<double, std::milli>(now - t_).count()});
    t_ = now;
  }

 private:
  Frame& f_;
  Clock::time_point t_;
};

uint64_t doubleBits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  return u;
}

}  // namespace

void setBuildShortcuts(bool enabled) { g_shortcuts = enabled; }
bool buildShortcuts() { return g_shortcuts; }
BuildStats& buildStats() {
  static thread_local BuildStats s;
  return s;
}

namespace {

// Whether no location of range ia lies within `margin` of a location of
// range ib in every axis (the distance the boxes' test uses), for ranges
// whose boxes overlap. The smaller range's locations inside the other's box
// (grown by the margin) are the candidates, then the other's inside theirs;
// those are compared sorted by x. A pair within the margin, or more
// comparisons than it is worth (then they are welded, as overlapping boxes
// always were), answers false. Locations that are not finite (NaN) are
// never within anything.
bool locationsApart(const std::vector<D3>& eye, const std::vector<uint32_t>& off, const std::vector<RangeEye>& re,
                    uint32_t ia, uint32_t ib, double margin, std::vector<D3>& near_a, std::vector<D3>& near_b) {
  if (off[ia + 1] - off[ia] > off[ib + 1] - off[ib]) std::swap(ia, ib);
  const auto collect = [&](uint32_t range, const double lo[3], const double hi[3], std::vector<D3>& out) {
    out.clear();
    for (uint32_t l = off[range]; l < off[range + 1]; ++l) {
      const D3& p = eye[l];
      if (p[0] >= lo[0] - margin && p[0] <= hi[0] + margin && p[1] >= lo[1] - margin && p[1] <= hi[1] + margin &&
          p[2] >= lo[2] - margin && p[2] <= hi[2] + margin)
        out.push_back(p);
    }
  };
  collect(ia, re[ib].lo, re[ib].hi, near_a);
  if (near_a.empty()) return true;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (const D3& p : near_a)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  collect(ib, lo, hi, near_b);
  if (near_b.empty()) return true;
  std::sort(near_b.begin(), near_b.end(), [](const D3& p, const D3& q) { return p[0] < q[0]; });
  size_t budget = 4 * (near_a.size() + near_b.size()) + 100000;
  for (const D3& p : near_a) {
    auto it = std::lower_bound(near_b.begin(), near_b.end(), p[0] - margin,
                               [](const D3& q, double x) { return q[0] < x; });
    for (; it != near_b.end() && (*it)[0] <= p[0] + margin; ++it) {
      if (budget-- == 0) return false;
      if (std::fabs((*it)[1] - p[1]) <= margin && std::fabs((*it)[2] - p[2]) <= margin) return false;
    }
  }
  return true;
}

}  // namespace

void buildFrame(const Stream& s, const BuildOptions& options, Frame& f, FrameCache* cache) {
  using Mesh = FrameCache::Mesh;
  const uint32_t needs = closeNeeds(options.needs);
  const bool want_edges = needs & kNeedEdges;
  Scratch& sc = scratch();
  FrameWork& w = cache ? static_cast<FrameWork&>(cache->work()) : sc.work;
  const bool shortcuts = g_shortcuts;
  // Whether f holds what this cache built last (and may be kept in part).
  const bool ours = cache && shortcuts && w.frame == &f && w.stamp != 0 && f.build_stamp == w.stamp;
  f.times.clear();
  w.frame = nullptr;
  w.stamp = 0;
  StepTimer timer(f);

  // Ranges: a new one where the modelview (or the projection) changes, and
  // one for each draw captured after its vertex stage (its positions are in
  // eye space: the modelview says nothing of where one object ends).
  std::vector<ObjectRange>& ranges = w.ranges;
  ranges.clear();
  auto captured = [&s](uint32_t b) { return s.batches[b].eye_space != EyeSpace::FixedFunction; };
  for (uint32_t b = 0; b < s.batches.size(); ++b) {
    const Transform& t = s.transforms[s.batches[b].transform];
    if (!ranges.empty() && !captured(b) && !captured(ranges.back().first_batch)) {
      const Transform& prev = s.transforms[s.batches[ranges.back().first_batch].transform];
      if (prev.modelview == t.modelview && prev.projection == t.projection && prev.viewport == t.viewport) {
        ranges.back().batch_count++;
        continue;
      }
    }
    ranges.push_back({b, 1, s.batches[b].transform});
  }
  const size_t nr = ranges.size();
  // Objects: a new one where the modelview changes (the papers'
  // assumption), and one per captured draw; a projection change alone
  // continues the object.
  std::vector<uint32_t>& object_of = w.object_of_range;
  object_of.assign(nr, 0);
  uint32_t object_count = 0;
  for (size_t i = 0; i < nr; ++i) {
    const bool same = i > 0 && !captured(ranges[i].first_batch) && !captured(ranges[i - 1].first_batch) &&
                      s.transforms[ranges[i].transform].modelview == s.transforms[ranges[i - 1].transform].modelview;
    if (!same) ++object_count;
    object_of[i] = object_count - 1;
  }

  // Content keys: the fingerprint of the data and the options that shape
  // the object-space mesh. A display list's or buffer's version is not
  // enough: a list's vertices take attributes current at the call, and one
  // buffer may be drawn in several parts.
  std::vector<uint64_t>& keys = w.keys;
  keys.assign(nr, 0);
  if (cache)
    for (size_t i = 0; i < nr; ++i)
      keys[i] = mix64(objectContentKey(s, ranges[i]) ^ mix64(doubleBits(options.weld_tolerance)));
  // What the topology is built from, and what the whole frame is.
  uint64_t layout_sig = mix64(needs ^ 0x4c61796f7574ull) ^ doubleBits(options.weld_tolerance);
  layout_sig = mix64(layout_sig + s.batches.size());
  for (size_t i = 0; i < nr; ++i) {
    const uint64_t words[3] = {keys[i], uint64_t(ranges[i].first_batch) << 32 | ranges[i].batch_count, object_of[i]};
    layout_sig = hashBytes(words, sizeof words, layout_sig);
  }
  uint64_t frame_sig = mix64(layout_sig ^ doubleBits(options.crease_degrees));
  frame_sig = hashBytes(s.transforms.data(), s.transforms.size() * sizeof(Transform), frame_sig);
  for (const Batch& b : s.batches) frame_sig = mix64(frame_sig ^ (b.transform + 0x9e3779b97f4a7c15ull));

  // Object-space meshes, from the cache or built.
  std::vector<std::shared_ptr<const Mesh>>& held = w.held;
  held.assign(nr, nullptr);
  std::vector<Mesh*>& mesh = w.mesh;
  mesh.assign(nr, nullptr);
  std::vector<uint8_t>& hit = w.hit;
  hit.assign(nr, 0);
  if (cache) {
    bool all = true;
    for (size_t i = 0; i < nr; ++i) {
      held[i] = cache->find(keys[i]);
      all = all && held[i];
    }
    if (ours && all && frame_sig == w.frame_signature && f.computed == needs) {
      // Nothing changed since this cache built f: it stands as it is.
      buildStats().kept_frames++;
      f.cache_hits = nr;
      for (Object& o : f.objects) o.cached = true;
      timer.done("object_meshes");
      w.frame = &f;
      w.stamp = f.build_stamp;
      return;
    }
  }
  if (sc.meshes.size() < nr && !cache) sc.meshes.resize(nr);
  // The last mesh to be built (if large) builds its edges on a second
  // thread from when its locations are known, while this thread goes on
  // (no other mesh is built meanwhile: they share the builder's scratch).
  size_t early = kNone;
  if (want_edges && shortcuts) {
    std::vector<uint64_t> seen_keys;
    for (size_t i = 0; i < nr; ++i) {
      if (cache && (held[i] || std::find(seen_keys.begin(), seen_keys.end(), keys[i]) != seen_keys.end())) continue;
      if (cache) seen_keys.push_back(keys[i]);
      early = i;
    }
  }
  std::thread early_edges;
  JoinGuard join_early{early_edges};
  std::vector<std::pair<uint64_t, std::shared_ptr<Mesh>>> built_now;  // meshes built in this frame, by key
  std::shared_ptr<Mesh> early_mesh;  // inserted once its edges are done
  for (size_t i = 0; i < nr; ++i) {
    EdgeWork* helper = i == early ? &sc.edge_work[1] : nullptr;
    std::thread* thread = i == early ? &early_edges : nullptr;
    if (cache) {
      if (!held[i]) {
        // The same data twice in this frame: the second finds the first.
        for (const auto& [k, m] : built_now)
          if (k == keys[i]) held[i] = m;
        if (!held[i]) {
          auto m = std::make_shared<Mesh>();
          buildObjectMesh(s, ranges[i], options, *m, helper, thread);
          built_now.push_back({keys[i], m});
          if (i == early && early_edges.joinable()) early_mesh = m;
          else cache->insert(keys[i], m);
          held[i] = m;
        } else {
          hit[i] = 1;
        }
      } else {
        hit[i] = 1;
      }
      mesh[i] = const_cast<Mesh*>(held[i].get());  // made non-const by insert()
    } else {
      if (!sc.meshes[i]) sc.meshes[i] = std::make_unique<Mesh>();
      mesh[i] = sc.meshes[i].get();
      buildObjectMesh(s, ranges[i], options, *mesh[i], helper, thread);
    }
  }
  const bool early_running = early_edges.joinable();
  uint64_t hits = 0;
  for (size_t i = 0; i < nr; ++i) hits += hit[i];
  timer.done("object_meshes");

  // Eye space: every range's locations under its modelview (positions that
  // overflow or are not finite are marked NaN and dropped), and their
  // bounding boxes.
  std::vector<uint32_t>& off = w.off;
  off.assign(nr + 1, 0);
  for (size_t i = 0; i < nr; ++i) off[i + 1] = off[i] + uint32_t(mesh[i]->positions.size());
  const uint32_t nall = off[nr];
  std::vector<D3>& eye = w.eye;  // by range, concatenated; the frame's locations when every range is one to one
  eye.resize(nall);
  std::vector<RangeEye>& re = w.re;
  re.assign(nr, RangeEye{});
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < nr; ++i) {
    const auto& mv = s.transforms[ranges[i].transform].modelview;
    const Mesh& m = *mesh[i];
    RangeEye& r = re[i];
    r.affine = mv[3] == 0 && mv[7] == 0 && mv[11] == 0 && mv[15] == 1;
    double rlo[3] = {INFINITY, INFINITY, INFINITY}, rhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    bool all_finite = true;
    D3* out = eye.data() + off[i];
    const size_t n = m.positions.size();
    if (r.affine) {
      const double a[12] = {mv[0], mv[1], mv[2], mv[4], mv[5], mv[6], mv[8], mv[9], mv[10], mv[12], mv[13], mv[14]};
      double hlo[2][3], hhi[2][3];
      bool hfinite[2] = {true, true};
      parallelHalves(n, 300000, [&](size_t b0, size_t e0) {
        const int h = b0 == 0 ? 0 : 1;
        double lo3[3] = {INFINITY, INFINITY, INFINITY}, hi3[3] = {-INFINITY, -INFINITY, -INFINITY};
        bool fin = true;
        for (size_t l = b0; l < e0; ++l) {
          const D3& q = m.positions[l];
          // The same arithmetic as mul4 with w = 1 (the last row gives w = 1 exactly).
          const D3 p = {a[0] * q[0] + a[3] * q[1] + a[6] * q[2] + a[9], a[1] * q[0] + a[4] * q[1] + a[7] * q[2] + a[10],
                        a[2] * q[0] + a[5] * q[1] + a[8] * q[2] + a[11]};
          const bool ok = std::fabs(p[0]) < 1e37 && std::fabs(p[1]) < 1e37 && std::fabs(p[2]) < 1e37;
          if (!ok) {
            out[l] = {NAN, NAN, NAN};
            fin = false;
            continue;
          }
          out[l] = p;
          for (int k = 0; k < 3; ++k) { lo3[k] = std::min(lo3[k], p[k]); hi3[k] = std::max(hi3[k], p[k]); }
        }
        for (int k = 0; k < 3; ++k) hlo[h][k] = lo3[k], hhi[h][k] = hi3[k];
        hfinite[h] = fin;
        if (e0 == n && b0 == 0) {  // all in one call
          for (int k = 0; k < 3; ++k) hlo[1][k] = INFINITY, hhi[1][k] = -INFINITY;
          hfinite[1] = true;
        }
      });
      for (int k = 0; k < 3; ++k) {
        rlo[k] = std::min(hlo[0][k], hlo[1][k]);
        rhi[k] = std::max(hhi[0][k], hhi[1][k]);
      }
      all_finite = hfinite[0] && hfinite[1];
    } else {
      for (size_t l = 0; l < n; ++l) {
        const D3& q = m.positions[l];
        const auto e = mul4(mv, {q[0], q[1], q[2], 1.0});
        D3 p = {e[0], e[1], e[2]};
        if (e[3] != 1.0) p = {e[0] / e[3], e[1] / e[3], e[2] / e[3]};
        const bool ok = e[3] != 0 && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) &&
                        std::fabs(p[0]) < 1e37 && std::fabs(p[1]) < 1e37 && std::fabs(p[2]) < 1e37;
        if (!ok) {
          out[l] = {NAN, NAN, NAN};
          all_finite = false;
          continue;
        }
        out[l] = p;
        for (int k = 0; k < 3; ++k) { rlo[k] = std::min(rlo[k], p[k]); rhi[k] = std::max(rhi[k], p[k]); }
      }
    }
    r.all_finite = all_finite;
    double rows = 0, shift = 0;
    const double obj = m.largest;
    for (int row = 0; row < 3; ++row) {
      rows = std::max(rows, double(std::fabs(mv[row])) + std::fabs(mv[4 + row]) + std::fabs(mv[8 + row]));
      shift = std::max(shift, double(std::fabs(mv[12 + row])));
    }
    r.rounding = 1e-13 * (rows * obj + shift);
    for (int k = 0; k < 3; ++k) {
      r.lo[k] = rlo[k];
      r.hi[k] = rhi[k];
      lo[k] = std::min(lo[k], rlo[k]);
      hi[k] = std::max(hi[k], rhi[k]);
    }
  }
  // One tolerance for the frame, relative to the extent of all of it.
  const double tolerance = weldTolerance(options.weld_tolerance, lo, hi);
  {
    // Groups: ranges that share a projection and viewport weld together.
    std::vector<uint32_t>& group_first = w.group_first;  // the first range of each group
    group_first.clear();
    for (size_t i = 0; i < nr; ++i) {
      const Transform& t = s.transforms[ranges[i].transform];
      uint32_t g = 0;
      while (g < group_first.size()) {
        const Transform& u = s.transforms[ranges[group_first[g]].transform];
        if (u.projection == t.projection && u.viewport == t.viewport) break;
        ++g;
      }
      if (g == group_first.size()) group_first.push_back(uint32_t(i));
      re[i].group = g;
    }
    // One to one: nothing of another range of its group within the
    // tolerance (boxes apart by more than it along some axis), and no two
    // of its own locations brought within it (they are at least the mesh's
    // separation apart, and the modelview shrinks no distance by more than
    // its smallest singular value). Rounding in the eye-space coordinates
    // is allowed for on both counts.
    double worst_rounding = 0;
    for (const RangeEye& r : re) worst_rounding = std::max(worst_rounding, r.rounding);
    const double margin = tolerance * (1 + 1e-6) + 4 * worst_rounding;
    for (size_t i = 0; i < nr; ++i) re[i].one_to_one = shortcuts && re[i].affine && re[i].all_finite;
    // Sweep along x: ranges sorted by their lower x; each is compared with
    // the later ones that start before it ends (plus the margin). A range
    // with locations that are not finite in eye space is compared through
    // its finite ones (the others weld with nothing).
    std::vector<uint32_t>& all = w.all;
    all.clear();
    for (size_t i = 0; i < nr; ++i)
      if (!mesh[i]->positions.empty() && re[i].lo[0] <= re[i].hi[0]) all.push_back(uint32_t(i));
    std::sort(all.begin(), all.end(),
              [&](uint32_t a, uint32_t b) { return re[a].lo[0] < re[b].lo[0] || (re[a].lo[0] == re[b].lo[0] && a < b); });
    // Ranges whose boxes overlap are still apart when no location of one
    // is within the margin of a location of the other (an object standing
    // on a floor, one inside a ring): locationsApart.
    for (size_t x = 0; x < all.size(); ++x) {
      RangeEye& a = re[all[x]];
      for (size_t y = x + 1; y < all.size() && re[all[y]].lo[0] <= a.hi[0] + margin; ++y) {
        RangeEye& b = re[all[y]];
        if (a.group != b.group || (!a.one_to_one && !b.one_to_one)) continue;
        bool apart = false;
        for (int k = 0; k < 3 && !apart; ++k) apart = b.lo[k] > a.hi[k] + margin || a.lo[k] > b.hi[k] + margin;
        if (!apart) apart = locationsApart(eye, off, re, all[x], all[y], margin, w.near_a, w.near_b);
        if (!apart) a.one_to_one = b.one_to_one = false;
      }
    }
    // Then the ranges' own locations, for those still one to one.
    for (size_t i = 0; i < nr; ++i) {
      RangeEye& r = re[i];
      if (!r.one_to_one || mesh[i]->positions.size() < 2) continue;
      const double stretch = smallestStretch(upper(s.transforms[ranges[i].transform].modelview));
      const double need = (tolerance * (1 + 1e-9) + 4 * r.rounding) / stretch;
      r.one_to_one = stretch > 0 && std::isfinite(need) && proveSeparation(*mesh[i], need);
    }
  }
  bool all_one_to_one = true;
  for (const RangeEye& r : re) all_one_to_one = all_one_to_one && r.one_to_one;

  // Edges of the one-to-one ranges come from their meshes (built once, kept
  // by the cache); those not built yet are built on a second thread while
  // this one assembles the vertices and triangles and their normals.
  std::vector<uint32_t> missing_edges;
  size_t missing_triangles = 0;
  if (want_edges)
    for (size_t i = 0; i < nr; ++i)
      if (re[i].one_to_one && !mesh[i]->has_edges && !(early_running && i == early)) {
        missing_edges.push_back(uint32_t(i));
        missing_triangles += mesh[i]->triangles.size();
      }
  auto buildMissingEdges = [&](EdgeWork& ew) {
    for (uint32_t i : missing_edges) buildObjectEdges(*mesh[i], ew);
  };
  std::thread edge_thread;
  JoinGuard join_edges{edge_thread};
  if (missing_triangles >= 100000 && !early_running && std::thread::hardware_concurrency() > 1) {
    try {
      edge_thread = std::thread(buildMissingEdges, std::ref(sc.edge_work[1]));
    } catch (...) {  // no thread to be had: built below
    }
  }
  const bool edges_threaded = edge_thread.joinable() || early_running;

  // What the frame's topology will be, to see whether f already has it
  // (it cannot when edges are still being built).
  size_t want_vertices = 0, want_triangles = 0, want_segments = 0, want_points = 0;
  for (size_t i = 0; i < nr; ++i) {
    const Mesh& m = *mesh[i];
    want_vertices += m.vertex_count;
    want_triangles += m.triangles.size();
    want_segments += m.segments.size();
    want_points += m.points.size();
  }
  bool keep_topology = ours && all_one_to_one && missing_edges.empty() && !early_running && w.layout_signature != 0 &&
                       w.layout_signature == layout_sig && f.vertices.size() == want_vertices &&
                       f.triangles.size() == want_triangles && f.segments.size() == want_segments &&
                       f.points.size() == want_points && f.locations.size() == nall;
  if (keep_topology && want_edges) {
    size_t edges = 0, faces = 0;
    for (size_t i = 0; i < nr; ++i) {
      edges += mesh[i]->topology.edges.size();
      faces += mesh[i]->topology.edge_faces.size();
    }
    keep_topology = f.edges.size() == edges && f.edge_faces.size() == faces;
  }
  if (!keep_topology) resetFrame(f, needs);
  else buildStats().kept_topologies++;
  for (const RangeEye& r : re) (r.one_to_one ? buildStats().one_to_one_ranges : buildStats().welded_ranges)++;
  timer.done("weld");

  std::vector<uint32_t>& loc_base = w.range_loc_base;
  std::vector<uint32_t>& vert_base = w.range_vert_base;
  std::vector<uint32_t>& tri_base = w.range_tri_base;
  loc_base.resize(nr);
  vert_base.resize(nr);
  tri_base.resize(nr + 1);
  std::vector<uint32_t>& seg_base = w.seg_base;
  seg_base.assign(nr + 1, 0);
  bool any_attributes = false;
  for (size_t i = 0; i < nr; ++i) any_attributes = any_attributes || !mesh[i]->plain;

  // The program's normals go to eye space with sign(det) * cofactor: the
  // inverse transpose up to scale, defined for singular matrices too.
  const bool want_normals = needs & kNeedVertexNormals;
  std::vector<M3>& normal_matrix = w.normal_matrix;
  normal_matrix.resize(want_normals ? nr : 0);
  for (size_t i = 0; i < normal_matrix.size(); ++i) {
    const M3 mv = upper(s.transforms[ranges[i].transform].modelview);
    normal_matrix[i] = cofactor(mv);
    if (determinant(mv) < 0)
      for (auto& row : normal_matrix[i].m)
        for (double& x : row) x = -x;
  }

  // Vertices and primitives of welded ranges, by (range, local vertex).
  std::vector<uint32_t>& vertex_of = sc.u32c;
  std::vector<uint32_t>& voff = w.voff;
  voff.assign(nr + 1, 0);
  if (keep_topology) {
    // Only the view changed: the locations move; flags and normals are redone below.
    for (size_t i = 0; i < nr; ++i) loc_base[i] = off[i];
    // (The triangles' and edges' view-dependent flags are set afresh by
    // the steps that compute them, with the same needs as last time.)
    f.silhouettes = f.creases = 0;
    f.normals.clear();
    f.computed = 0;
    uint32_t v = 0, t = 0, sg = 0;
    for (size_t i = 0; i < nr; ++i) {
      vert_base[i] = v;
      tri_base[i] = t;
      seg_base[i] = sg;
      v += mesh[i]->vertex_count;
      t += uint32_t(mesh[i]->triangles.size());
      sg += uint32_t(mesh[i]->segments.size());
    }
    tri_base[nr] = t;
    seg_base[nr] = sg;
  } else {
    // Locations. One-to-one ranges keep theirs; the others weld in eye
    // space, in order, across ranges of one group.
    std::vector<uint32_t>& global_loc = sc.u32a;  // per concatenated location, for welded ranges
    if (!all_one_to_one) {
      std::vector<D3>& concatenated = sc.d3;
      concatenated.swap(eye);
      eye.clear();
      eye.reserve(nall);
      global_loc.assign(nall, kNone);
      size_t welded = 0;
      for (size_t i = 0; i < nr; ++i)
        if (!re[i].one_to_one) welded += off[i + 1] - off[i];
      sc.welder.reset(welded, tolerance, concatenated.data());
      std::vector<uint32_t>& rep = sc.u32b;
      rep.resize(nall);
      for (size_t i = 0; i < nr; ++i) {
        const uint32_t n = off[i + 1] - off[i];
        if (re[i].one_to_one) {
          loc_base[i] = uint32_t(eye.size());
          eye.insert(eye.end(), concatenated.begin() + off[i], concatenated.begin() + off[i + 1]);
          continue;
        }
        loc_base[i] = kNone;
        sc.welder.weldRange(off[i], n, re[i].group, rep.data() + off[i]);
        for (uint32_t at = off[i]; at < off[i + 1]; ++at) {
          const uint32_t r = rep[at];
          if (r == GridWelder::kSkipped) continue;
          if (r == at) {
            global_loc[at] = uint32_t(eye.size());
            eye.push_back(concatenated[at]);
          } else {
            global_loc[at] = global_loc[r];
          }
        }
      }
    } else {
      for (size_t i = 0; i < nr; ++i) loc_base[i] = off[i];
    }

    // Vertices: a location and attribute values; the same pair from
    // different ranges is one vertex (only welded ranges can share one).
    // Plain one-to-one ranges write theirs in place; the rest append.
    KeyMap& ids = sc.map;
    if (!all_one_to_one) {
      for (size_t i = 0; i < nr; ++i) voff[i + 1] = voff[i] + (re[i].one_to_one ? 0 : mesh[i]->vertex_count);
      ids.reset(voff[nr] + 16);
      vertex_of.assign(voff[nr], kNone);
    }
    // All one to one: every vertex is new, written in place; else appended.
    if (all_one_to_one) f.vertices.resize(want_vertices);
    else f.vertices.clear();
    size_t nv = 0;
    std::vector<std::array<float, 4>> colors, texcoords;  // per vertex, deduplicated below
    w.vertex_index.clear();
    if (any_attributes) w.vertex_index.reserve(want_vertices);
    auto emit = [&](size_t i, uint32_t v, uint32_t loc) {
      const Mesh& m = *mesh[i];
      Vertex out;
      out.location = loc;
      out.batch = ranges[i].first_batch + m.vertexBatch(v);
      if (!m.plain) {
        const Batch& bt = s.batches[out.batch];
        const VertexLayout lay = layoutOf(bt.attribs);
        const float* d = s.vertices(bt) + size_t(m.vertex_source[v][1]) * lay.stride;
        if (lay.color >= 0) {
          out.color = uint32_t(colors.size());
          colors.push_back({d[lay.color], d[lay.color + 1], d[lay.color + 2], d[lay.color + 3]});
        }
        // The coordinates of the unit whose texture a style samples.
        const int32_t tc = lay.texcoord[stateTextureUnit(s.states[bt.state])];
        if (tc >= 0) {
          const float* t = d + tc;
          out.texcoord = uint32_t(texcoords.size());
          texcoords.push_back({t[0], t[1], t[2], t[3]});
        }
      }
      if (any_attributes) w.vertex_index.push_back(m.vertex_source.empty() ? 0 : m.vertex_source[v][1]);
      if (all_one_to_one) f.vertices[nv] = out;
      else f.vertices.push_back(out);
      ++nv;
    };
    for (size_t i = 0; i < nr; ++i) {
      const Mesh& m = *mesh[i];
      vert_base[i] = uint32_t(nv);
      if (re[i].one_to_one) {
        const uint32_t lb = loc_base[i];
        if (m.plain && m.vertex_source.empty()) {
          if (!all_one_to_one) f.vertices.resize(nv + m.vertex_count);
          Vertex* out = f.vertices.data() + nv;
          const uint32_t batch = ranges[i].first_batch;
          for (uint32_t v = 0; v < m.vertex_count; ++v) out[v] = {lb + v, kNone, kNone, kNone, batch};
          nv += m.vertex_count;
          if (any_attributes) w.vertex_index.resize(nv, 0);
        } else {
          for (uint32_t v = 0; v < m.vertex_count; ++v) emit(i, v, lb + m.vertexLocation(v));
        }
        continue;
      }
      for (uint32_t v = 0; v < m.vertex_count; ++v) {
        const uint32_t loc = global_loc[off[i] + m.vertexLocation(v)];
        if (loc == kNone) continue;
        bool inserted;
        const uint64_t attributes = m.plain ? 0 : m.vertex_attributes[v];
        const uint64_t key = mix64(attributes ^ (uint64_t(loc) * 0x9e3779b97f4a7c15ull));
        const uint32_t g = ids.findOrInsert(key, uint32_t(nv), inserted);
        vertex_of[voff[i] + v] = g;
        if (inserted) emit(i, v, loc);
      }
    }
    // Attribute values, deduplicated.
    auto dedup = [&](std::vector<std::array<float, 4>>& values, std::vector<std::array<float, 4>>& unique,
                     uint32_t Vertex::*field) {
      if (values.empty()) return;
      KeyMap& vids = sc.map2;
      vids.reset(values.size());
      std::vector<uint32_t> remap(values.size());
      for (size_t k = 0; k < values.size(); ++k) {
        bool inserted;
        remap[k] = vids.findOrInsert(hashBytes(values[k].data(), 16, 2), uint32_t(unique.size()), inserted);
        if (inserted) unique.push_back(values[k]);
      }
      for (Vertex& v : f.vertices)
        if (v.*field != kNone) v.*field = remap[v.*field];
    };
    dedup(colors, f.colors, &Vertex::color);
    dedup(texcoords, f.texcoords, &Vertex::texcoord);

    // Primitives. Degenerate: fewer than three distinct (eye-space)
    // locations. One-to-one ranges write theirs in place.
    std::vector<U3>& tl = w.triangle_locations;
    size_t nt = 0;
    if (all_one_to_one) {
      f.triangles.resize(want_triangles);
      tl.resize(want_triangles);
    } else {
      f.triangles.clear();
      tl.clear();
    }
    for (size_t i = 0; i < nr; ++i) {
      const Mesh& m = *mesh[i];
      tri_base[i] = uint32_t(nt);
      seg_base[i] = uint32_t(f.segments.size());
      const uint32_t obj = object_of[i];
      if (re[i].one_to_one) {
        const uint32_t vb = vert_base[i], lb = loc_base[i];
        const U3* ml = m.triangleLocations();
        const size_t n = m.triangles.size();
        if (!all_one_to_one) {
          f.triangles.resize(nt + n);
          tl.resize(nt + n);
        }
        Triangle* out = f.triangles.data() + nt;
        U3* tout = tl.data() + nt;
        for (size_t t = 0; t < n; ++t) {
          const U3& v = m.triangles[t];
          const U3& l = ml[t];
          Triangle& tr = out[t];
          tr.v = {v[0] + vb, v[1] + vb, v[2] + vb};
          tr.edge = {kNone, kNone, kNone};
          tr.object = obj;
          tr.flags = (l[0] == l[1] || l[1] == l[2] || l[0] == l[2]) ? uint32_t(kTriangleDegenerate) : 0u;
          tout[t] = {l[0] + lb, l[1] + lb, l[2] + lb};
        }
        nt += n;
        f.degenerate += m.degenerate;
        for (const U2& sg : m.segments) f.segments.push_back({{sg[0] + vb, sg[1] + vb}, kNone});
        for (uint32_t p : m.points) f.points.push_back(p + vb);
        f.dropped += m.dropped;
        continue;
      }
      auto gv = [&](uint32_t lv) { return vertex_of[voff[i] + lv]; };
      for (const U3& lt : m.triangles) {
        Triangle tri;
        tri.v = {gv(lt[0]), gv(lt[1]), gv(lt[2])};
        if (tri.v[0] == kNone || tri.v[1] == kNone || tri.v[2] == kNone) { f.dropped++; continue; }
        const uint32_t a = f.vertices[tri.v[0]].location, b = f.vertices[tri.v[1]].location,
                       c = f.vertices[tri.v[2]].location;
        tri.object = obj;
        if (a == b || b == c || a == c) {
          tri.flags = kTriangleDegenerate;
          f.degenerate++;
        }
        f.triangles.push_back(tri);
        tl.push_back({a, b, c});
        ++nt;
      }
      for (const U2& sg : m.segments) {
        const uint32_t a = gv(sg[0]), b = gv(sg[1]);
        if (a == kNone || b == kNone) { f.dropped++; continue; }
        f.segments.push_back({{a, b}, kNone});
      }
      for (uint32_t p : m.points) {
        if (gv(p) == kNone) { f.dropped++; continue; }
        f.points.push_back(gv(p));
      }
      f.dropped += m.dropped;
    }
    tri_base[nr] = uint32_t(nt);
    seg_base[nr] = uint32_t(f.segments.size());
  }
  // Locations, in float.
  const size_t nloc = eye.size();
  f.locations.resize(nloc);
  parallelHalves(nloc, 400000, [&](size_t b, size_t e) {
    for (size_t l = b; l < e; ++l) f.locations[l] = toFloat(eye[l]);
  });
  f.computed |= kNeedLocations;

  // The program's normals, per vertex, deduplicated after the transform.
  if (want_normals) {
    KeyMap& normal_ids = sc.map2;
    normal_ids.reset(1024);
    std::vector<uint32_t>& range_of_batch = w.range_of_batch;
    range_of_batch.assign(s.batches.size(), 0);
    for (size_t i = 0; i < nr; ++i)
      for (uint32_t b = 0; b < ranges[i].batch_count; ++b) range_of_batch[ranges[i].first_batch + b] = uint32_t(i);
    for (size_t v = 0; v < f.vertices.size(); ++v) {
      Vertex& vx = f.vertices[v];
      vx.normal = kNone;
      const Batch& bt = s.batches[vx.batch];
      if (!(bt.attribs & kAttribNormal)) continue;
      const VertexLayout lay = layoutOf(bt.attribs);
      const float* d = s.vertices(bt) + size_t(w.vertex_index[v]) * lay.stride;
      const D3 n =
          normalized(normal_matrix[range_of_batch[vx.batch]].apply({d[lay.normal], d[lay.normal + 1], d[lay.normal + 2]}));
      const std::array<float, 3> nf = toFloat(n);
      bool inserted;
      vx.normal = normal_ids.findOrInsert(hashBytes(nf.data(), sizeof nf, 1), uint32_t(f.normals.size()), inserted);
      if (inserted) f.normals.push_back(nf);
    }
    f.computed |= kNeedVertexNormals;
  }
  timer.done("vertices");

  // Objects, with ids from the object-space data: stable while they move.
  if (needs & kNeedObjects) {
    for (size_t i = 0; i < nr; ++i)
      if (!mesh[i]->has_fingerprint) {
        mesh[i]->fingerprint = objectFingerprint(s, ranges[i]);
        mesh[i]->has_fingerprint = true;
      }
    std::vector<uint64_t>& object_fp = w.object_fp;
    object_fp.assign(object_count, 0);
    for (size_t i = 0; i < nr; ++i) object_fp[object_of[i]] = mix64(object_fp[object_of[i]] ^ mesh[i]->fingerprint);
    // Identical geometry drawn twice gets two ids, in drawing order: the
    // objects sorted by (fingerprint, order) number each run of equal
    // fingerprints (kept arrays: no allocation in a steady frame).
    std::vector<std::pair<uint64_t, uint32_t>>& order = w.object_order;
    order.resize(object_count);
    for (uint32_t o = 0; o < object_count; ++o) order[o] = {object_fp[o], o};
    std::sort(order.begin(), order.end());
    f.objects.assign(object_count, Object{});
    for (size_t k = 0, repeat = 0; k < order.size(); ++k) {
      repeat = k > 0 && order[k].first == order[k - 1].first ? repeat + 1 : 0;
      Object& ob = f.objects[order[k].second];
      ob.id = mix64(order[k].first + repeat * 0x9e3779b97f4a7c15ull);
      ob.cached = true;
    }
    for (size_t i = 0; i < nr; ++i) {
      Object& o = f.objects[object_of[i]];
      if (o.batch_count == 0) {
        o.transform = ranges[i].transform;
        o.first_batch = ranges[i].first_batch;
        o.first_triangle = tri_base[i];
      }
      o.batch_count += ranges[i].batch_count;
      o.triangle_count += tri_base[i + 1] - tri_base[i];
      o.cached = o.cached && hit[i];
    }
    f.computed |= kNeedObjects;
  }

  // Face normals from the eye-space locations, in the program's winding,
  // and facing (while the edges may still be being built).
  const bool want_sil = needs & kNeedSilhouettes, want_crease = needs & kNeedCreases;
  if (needs & kNeedFaceNormals) {
    computeFaceNormals(f, w, s, want_sil, !edges_threaded);
    f.computed |= kNeedFaceNormals;
    timer.done("face_normals");
  }

  if (edge_thread.joinable()) edge_thread.join();
  else buildMissingEdges(sc.edge_work[0]);
  if (early_running) {
    early_edges.join();
    mesh[early]->has_edges = true;
  }
  if (cache) {
    for (uint32_t i : missing_edges) cache->refresh(keys[i]);
    if (early_mesh) cache->insert(keys[early], early_mesh);
  }
  if (want_edges && !keep_topology) {
    assembleEdges(f, w, sc, ranges, mesh, re, loc_base, tri_base, seg_base, nloc, all_one_to_one, !cache);
    timer.done("edges");
  }
  if (want_edges) f.computed |= kNeedEdges;

  if (want_sil || want_crease) {
    computeEdgeFlags(f, w, want_sil, want_crease, options.crease_degrees);
    if (want_sil) f.computed |= kNeedSilhouettes;
    if (want_crease) f.computed |= kNeedCreases;
    timer.done("flags");
  }
  if (needs & kNeedSmoothNormals) {
    computeSmoothNormals(f, w, options.crease_degrees);
    f.computed |= kNeedSmoothNormals;
    timer.done("smooth_normals");
  }
  if (needs & kNeedScreen) {
    computeScreen(f, s);
    f.computed |= kNeedScreen;
    timer.done("screen");
  }

  f.cache_hits = hits;
  if (!keep_topology || f.topology_stamp == 0) f.topology_stamp = ++g_stamp;
  f.content_signature = cache ? layout_sig : 0;
  if (cache && shortcuts) {
    w.frame = &f;
    w.stamp = ++g_stamp;
    f.build_stamp = w.stamp;
    w.frame_signature = frame_sig;
    w.layout_signature = all_one_to_one ? layout_sig : 0;
  }
}

}  // namespace restyle::scene
