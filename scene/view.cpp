// The view-dependent steps of the Frame builder, redone every frame from the
// eye-space locations: face normals and facing, silhouette and crease flags,
// smooth corner normals and screen positions.
#include <algorithm>
#include <cmath>

#include "scene/build_internal.h"

namespace restyle::scene {

void computeFaceNormals(Frame& f, FrameWork& w, const Stream& s, bool want_facing, bool threads) {
  const size_t nt = f.triangles.size();
  f.face_normals.resize(nt);
  w.face_normals.resize(nt);
  w.facing.resize(nt);
  for (size_t r = 0; r < w.ranges.size(); ++r) {
    const uint32_t first = w.range_tri_base[r], last = w.range_tri_base[r + 1];
    // Facing: dot of the normal with the direction to the eye (perspective:
    // the eye at the origin; orthographic: +z).
    const bool ortho = isOrthographic(s.transforms[w.ranges[r].transform].projection);
    parallelHalves(last - first, threads ? 200000 : ~size_t(0), [&](size_t b, size_t e) {
      for (size_t t = first + b; t < first + e; ++t) {
        Triangle& tr = f.triangles[t];
        // The view-dependent bits are set here from scratch (a kept
        // topology still has last frame's).
        uint32_t flags = tr.flags & ~uint32_t(kTriangleZeroArea | kTriangleFront);
        if (flags & kTriangleDegenerate) {
          f.face_normals[t] = {0, 0, 0};
          w.face_normals[t] = {0, 0, 0};
          w.facing[t] = kNoNormal;
          tr.flags = flags;
          continue;
        }
        const U3& l = w.triangle_locations[t];
        const D3& a = w.eye[l[0]];
        const D3& b3 = w.eye[l[1]];
        const D3& c = w.eye[l[2]];
        const D3 x = cross(sub(b3, a), sub(c, a));
        const double len = length(x);
        if (!(len > 0) || !std::isfinite(len)) {
          w.face_normals[t] = {0, 0, 0};
          f.face_normals[t] = {0, 0, 0};
          w.facing[t] = kNoNormal;
          tr.flags = flags | kTriangleZeroArea;
          continue;
        }
        const double inv = 1 / len;
        const D3 n = {x[0] * inv, x[1] * inv, x[2] * inv};
        w.face_normals[t] = n;
        f.face_normals[t] = toFloat(n);
        int8_t facing = 0;
        if (want_facing) {
          const double d = ortho ? n[2] : -dot(n, a);
          facing = d > 0 ? 1 : (d < 0 ? -1 : 0);
          if (facing > 0) flags |= kTriangleFront;
        }
        w.facing[t] = facing;
        tr.flags = flags;
      }
    });
  }
}

// Silhouettes and creases, per edge with exactly two faces, with the faces'
// windings made consistent across the edge first (FrameWork::same_direction).
void computeEdgeFlags(Frame& f, FrameWork& w, bool want_sil, bool want_crease, double crease_degrees) {
  const double crease = crease_degrees * M_PI / 180.0;
  // The dihedral angle is atan2(|n0 x m|, n0 . m); it is above the
  // threshold exactly when n0 . m is below cos(threshold), which decides
  // every pair but those within a hair of it: those take the atan2.
  const double cos_crease = std::cos(crease);
  constexpr double kHair = 1e-9;
  uint64_t counts[2][2] = {{0, 0}, {0, 0}};
  parallelHalves(f.edges.size(), 300000, [&](size_t b, size_t end) {
    uint64_t sil = 0, cre = 0;
    for (size_t i = b; i < end; ++i) {
      Edge& e = f.edges[i];
      // Only an edge with exactly two faces has a well-defined pair of
      // neighbours; non-manifold edges (coincident or fin faces) stay unflagged.
      if (e.face_count != 2) continue;
      uint32_t flags = e.flags & ~uint32_t(kEdgeSilhouette | kEdgeCrease);  // set here from scratch
      const uint32_t f0 = f.edge_faces[e.first_face], f1 = f.edge_faces[e.first_face + 1];
      const int8_t a = w.facing[f0], c = w.facing[f1];
      if (a == kNoNormal || c == kNoNormal) {  // a face without a normal: neither
        e.flags = flags;
        continue;
      }
      // Consistent windings traverse a shared edge in opposite directions:
      // faces that run it the same way have one winding flipped.
      const bool same = w.same_direction[i];
      if (want_sil && a != 0 && c != 0 && ((a != c) != same)) {
        flags |= kEdgeSilhouette;
        ++sil;
      }
      if (want_crease) {
        const D3& n0 = w.face_normals[f0];
        const D3& n1 = w.face_normals[f1];
        const D3 m = same ? D3{-n1[0], -n1[1], -n1[2]} : n1;
        const double d = dot(n0, m);
        bool above;
        if (d < cos_crease - kHair) above = true;
        else if (d > cos_crease + kHair) above = false;
        else above = std::atan2(length(cross(n0, m)), d) > crease;
        if (above) {
          flags |= kEdgeCrease;
          ++cre;
        }
      }
      e.flags = flags;
    }
    counts[b == 0][0] = sil;
    counts[b == 0][1] = cre;
  });
  f.silhouettes += counts[0][0] + counts[1][0];
  f.creases += counts[0][1] + counts[1][1];
}

// Smooth normals per triangle corner: angle-weighted face normals of the
// triangles around the location, except across creases.
void computeSmoothNormals(Frame& f, FrameWork& w, double crease_degrees) {
  const std::vector<D3>& face_normal_d = w.face_normals;
  const double cos_crease = std::cos(crease_degrees * M_PI / 180.0);
  std::vector<uint32_t> first(f.locations.size() + 1, 0), around;
  for (const Triangle& t : f.triangles)
    if (!(t.flags & kTriangleDegenerate))
      for (uint32_t v : t.v) first[f.vertices[v].location + 1]++;
  for (size_t l = 0; l < f.locations.size(); ++l) first[l + 1] += first[l];
  around.resize(first.back());
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (uint32_t t = 0; t < f.triangles.size(); ++t)
    if (!(f.triangles[t].flags & kTriangleDegenerate))
      for (uint32_t v : f.triangles[t].v) around[fill[f.vertices[v].location]++] = t;
  auto cornerAngle = [&](uint32_t t, uint32_t loc) {
    const Triangle& tr = f.triangles[t];
    int k = 0;
    while (k < 3 && f.vertices[tr.v[k]].location != loc) ++k;
    const D3 p = toDouble(f.locations[loc]);
    const D3 a = sub(toDouble(f.locations[f.vertices[tr.v[(k + 1) % 3]].location]), p);
    const D3 b = sub(toDouble(f.locations[f.vertices[tr.v[(k + 2) % 3]].location]), p);
    return std::atan2(length(cross(a, b)), dot(a, b));
  };
  f.corner_normals.assign(f.triangles.size() * 3, {0, 0, 0});
  for (uint32_t t = 0; t < f.triangles.size(); ++t) {
    const Triangle& tr = f.triangles[t];
    const D3& nt = face_normal_d[t];
    for (int k = 0; k < 3; ++k) {
      if (tr.flags & kTriangleDegenerate) { f.corner_normals[3 * t + k] = f.face_normals[t]; continue; }
      const uint32_t loc = f.vertices[tr.v[k]].location;
      D3 sum = {0, 0, 0};
      for (uint32_t a = first[loc]; a < first[loc + 1]; ++a) {
        const uint32_t u = around[a];
        const D3& nu = face_normal_d[u];
        if (u != t && dot(nu, nt) < cos_crease) continue;
        const double w = cornerAngle(u, loc);
        sum = {sum[0] + w * nu[0], sum[1] + w * nu[1], sum[2] + w * nu[2]};
      }
      const D3 n = normalized(sum);
      f.corner_normals[3 * t + k] = (n[0] || n[1] || n[2]) ? toFloat(n) : f.face_normals[t];
    }
  }
}

// Window coordinates per vertex with its batch's projection and viewport.
void computeScreen(Frame& f, const Stream& s) {
  f.screen.resize(f.vertices.size());
  for (size_t v = 0; v < f.vertices.size(); ++v) {
    const Transform& xf = s.transforms[s.batches[f.vertices[v].batch].transform];
    const auto& p = f.locations[f.vertices[v].location];
    const auto c = mul4(xf.projection, {p[0], p[1], p[2], 1.0});
    // Behind the eye, or not in front of the near plane: no division.
    if (!(c[3] > 0) || c[2] < -c[3]) {
      f.screen[v] = {0, 0, 0, float(std::min(c[3], 0.0))};
      continue;
    }
    const double x = c[0] / c[3], y = c[1] / c[3], z = c[2] / c[3];
    const auto& vp = xf.viewport;
    const auto& dr = xf.depth_range;
    auto finite = [](double d) { return float(std::isfinite(d) ? std::clamp(d, -1e30, 1e30) : 0.0); };
    f.screen[v] = {finite(vp[0] + (x + 1) * 0.5 * vp[2]), finite(vp[1] + (y + 1) * 0.5 * vp[3]),
                   finite(dr[0] + (z + 1) * 0.5 * (dr[1] - dr[0])), finite(c[3])};
  }
}

bool clipScreenSegment(const Stream& s, const Frame& f, uint32_t v0, uint32_t v1, std::array<float, 3>& a,
                       std::array<float, 3>& b) {
  if (v0 >= f.vertices.size() || v1 >= f.vertices.size()) return false;
  const Transform& xf = s.transforms[s.batches[f.vertices[v0].batch].transform];
  auto clip = [&](uint32_t v) {
    const auto& p = f.locations[f.vertices[v].location];
    return mul4(xf.projection, {p[0], p[1], p[2], 1.0});
  };
  std::array<double, 4> c0 = clip(v0), c1 = clip(v1);
  // Distance to the near plane (z = -w) in clip space: inside when >= 0.
  const double d0 = c0[2] + c0[3], d1 = c1[2] + c1[3];
  if (d0 < 0 && d1 < 0) return false;
  auto lerp = [](const std::array<double, 4>& p, const std::array<double, 4>& q, double t) {
    return std::array<double, 4>{p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2]),
                                 p[3] + t * (q[3] - p[3])};
  };
  if (d0 < 0) c0 = lerp(c0, c1, d0 / (d0 - d1));
  if (d1 < 0) c1 = lerp(c1, c0, d1 / (d1 - d0));
  if (!(c0[3] > 0) || !(c1[3] > 0)) return false;  // the eye itself lies on the segment
  auto window = [&](const std::array<double, 4>& c, std::array<float, 3>& out) {
    const auto& vp = xf.viewport;
    const auto& dr = xf.depth_range;
    auto finite = [](double d) { return float(std::isfinite(d) ? std::clamp(d, -1e30, 1e30) : 0.0); };
    out = {finite(vp[0] + (c[0] / c[3] + 1) * 0.5 * vp[2]), finite(vp[1] + (c[1] / c[3] + 1) * 0.5 * vp[3]),
           finite(dr[0] + (c[2] / c[3] + 1) * 0.5 * (dr[1] - dr[0]))};
  };
  window(c0, a);
  window(c1, b);
  return true;
}

}  // namespace restyle::scene
