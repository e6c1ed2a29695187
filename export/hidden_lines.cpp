// Hidden-line removal and chaining for vector art (vector.h): a CPU depth
// buffer, visible runs of a segment against it, and the greedy chaining of
// runs into polylines.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "export/vector.h"

namespace restyle::exporter {

DepthBuffer::DepthBuffer(uint32_t width, uint32_t height) : w_(width), h_(height), z_(size_t(width) * height, 1.0f) {}

float DepthBuffer::at(float x, float y) const {
  if (!(x >= 0) || !(y >= 0)) return 1.0f;
  const auto i = uint32_t(x), j = uint32_t(y);
  if (i >= w_ || j >= h_) return 1.0f;
  return z_[size_t(j) * w_ + i];
}

void DepthBuffer::triangle(const std::array<float, 3>& a, const std::array<float, 3>& b, const std::array<float, 3>& c,
                           float offset_pixels) {
  // Doubles throughout: the edge functions of long thin triangles lose the
  // pixels along their edges in float.
  const double ax = a[0], ay = a[1], bx = b[0], by = b[1], cx = c[0], cy = c[1];
  const double area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
  if (!(std::fabs(area) > 1e-12) || !std::isfinite(area)) return;
  // The depth plane z = z0 + dzdx (x - ax) + dzdy (y - ay).
  const double dzdx = ((b[2] - a[2]) * (cy - ay) - (c[2] - a[2]) * (by - ay)) / area;
  const double dzdy = ((c[2] - a[2]) * (bx - ax) - (b[2] - a[2]) * (cx - ax)) / area;
  const double offset = double(offset_pixels) * (std::fabs(dzdx) + std::fabs(dzdy));
  const double x0 = std::max(0.0, std::floor(std::min({ax, bx, cx})));
  const double x1 = std::min(double(w_) - 1, std::ceil(std::max({ax, bx, cx})));
  const double y0 = std::max(0.0, std::floor(std::min({ay, by, cy})));
  const double y1 = std::min(double(h_) - 1, std::ceil(std::max({ay, by, cy})));
  if (x0 > x1 || y0 > y1) return;
  const double s = area > 0 ? 1.0 : -1.0;
  // Edge function of p against edge (p0, p1), positive inside for either winding.
  auto edge = [s](double p0x, double p0y, double p1x, double p1y, double px, double py) {
    return s * ((p1x - p0x) * (py - p0y) - (p1y - p0y) * (px - p0x));
  };
  // Top-left rule, so a pixel centre on an edge shared by two triangles is
  // written by exactly one of them (matters for the offset, not the depth).
  auto owns = [s](double p0x, double p0y, double p1x, double p1y) {
    const double dx = s * (p1x - p0x), dy = s * (p1y - p0y);
    return dy < 0 || (dy == 0 && dx > 0);
  };
  const bool t0 = owns(bx, by, cx, cy), t1 = owns(cx, cy, ax, ay), t2 = owns(ax, ay, bx, by);
  for (double y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    float* row = z_.data() + size_t(y) * w_;
    for (double x = x0; x <= x1; ++x) {
      const double px = x + 0.5;
      const double e0 = edge(bx, by, cx, cy, px, py), e1 = edge(cx, cy, ax, ay, px, py), e2 = edge(ax, ay, bx, by, px, py);
      if (e0 < 0 || e1 < 0 || e2 < 0) continue;
      if ((e0 == 0 && !t0) || (e1 == 0 && !t1) || (e2 == 0 && !t2)) continue;
      const double z = std::min(1.0, a[2] + dzdx * (px - ax) + dzdy * (py - ay) + offset);
      float& d = row[size_t(x)];
      if (z < d) d = float(z);
    }
  }
}

std::vector<Run> visibleRuns(const DepthBuffer& depth, const std::array<float, 3>& a, const std::array<float, 3>& b,
                             float step, float bias, float min_run, float max_gap) {
  std::vector<Run> runs;
  const double dx = b[0] - a[0], dy = b[1] - a[1], len = std::sqrt(dx * dx + dy * dy);
  if (!std::isfinite(len)) return runs;
  const uint32_t n = std::max<uint32_t>(1, uint32_t(std::min(1e7, std::ceil(len / std::max(step, 1e-3f)))));
  // Window depth is affine in screen position along a projected segment,
  // so the sample depth is a plain lerp.
  auto visible = [&](uint32_t i) {
    const double t = double(i) / n;
    const double x = a[0] + t * dx, y = a[1] + t * dy, z = a[2] + t * (b[2] - a[2]);
    return z - bias <= double(depth.at(float(x), float(y))) + 1e-7;
  };
  int32_t start = -1;
  for (uint32_t i = 0; i <= n; ++i) {
    const bool v = visible(i);
    if (v && start < 0) start = int32_t(i);
    if ((!v || i == n) && start >= 0) {
      const uint32_t last = v ? i : i - 1;
      Run r;
      r.t0 = start == 0 ? 0.0f : float((start - 0.5) / n);
      r.t1 = last == n ? 1.0f : float((last + 0.5) / n);
      runs.push_back(r);
      start = -1;
    }
  }
  // Gaps shorter than max_gap pixels are the buffer's pixel noise (a sample
  // falling on the next triangle's pixel at a crease), not occlusion.
  std::vector<Run> merged;
  for (const Run& r : runs) {
    if (!merged.empty() && (r.t0 - merged.back().t1) * len < max_gap) merged.back().t1 = r.t1;
    else merged.push_back(r);
  }
  std::vector<Run> out;
  for (const Run& r : merged)
    if ((r.t1 - r.t0) * len >= min_run || (r.t0 == 0 && r.t1 == 1)) out.push_back(r);
  return out;
}

std::vector<Chain> chainPieces(const std::vector<ChainPiece>& pieces) {
  std::vector<Chain> chains;
  // Ends per (class, location).
  auto key = [](uint32_t cls, uint32_t loc) { return (uint64_t(cls) << 32) | loc; };
  std::unordered_map<uint64_t, std::vector<std::pair<uint32_t, uint8_t>>> at;
  for (uint32_t i = 0; i < pieces.size(); ++i)
    for (uint8_t e = 0; e < 2; ++e)
      if (pieces[i].location[e] != scene::kNone) at[key(pieces[i].cls, pieces[i].location[e])].push_back({i, e});
  auto degree = [&](uint32_t cls, uint32_t loc) {
    if (loc == scene::kNone) return size_t(0);
    auto it = at.find(key(cls, loc));
    return it == at.end() ? size_t(0) : it->second.size();
  };
  std::vector<uint8_t> used(pieces.size(), 0);
  auto direction = [](const Point2& p, const Point2& q) {
    const float dx = q[0] - p[0], dy = q[1] - p[1], l = std::sqrt(dx * dx + dy * dy);
    return l > 0 ? Point2{dx / l, dy / l} : Point2{0, 0};
  };
  // Walks from piece i entered at end e, as far as it goes.
  auto walk = [&](uint32_t i, uint8_t e) {
    Chain c;
    c.cls = pieces[i].cls;
    const uint32_t first_loc = pieces[i].location[e];
    c.points = {pieces[i].p[e], pieces[i].p[1 - e]};
    used[i] = 1;
    uint32_t loc = pieces[i].location[1 - e];
    Point2 dir = direction(pieces[i].p[e], pieces[i].p[1 - e]);
    while (loc != scene::kNone) {
      auto it = at.find(key(c.cls, loc));
      if (it == at.end()) break;
      // The straightest continuation, as line-drawing tools chain strokes.
      int32_t best = -1;
      uint8_t best_end = 0;
      float best_dot = -2;
      for (const auto& [j, ej] : it->second) {
        if (used[j]) continue;
        const Point2 d = direction(pieces[j].p[ej], pieces[j].p[1 - ej]);
        const float dot = d[0] * dir[0] + d[1] * dir[1];
        if (dot > best_dot) best_dot = dot, best = int32_t(j), best_end = ej;
      }
      if (best < 0) break;
      const ChainPiece& p = pieces[uint32_t(best)];
      used[uint32_t(best)] = 1;
      c.points.push_back(p.p[1 - best_end]);
      const Point2 d = direction(p.p[best_end], p.p[1 - best_end]);
      if (d[0] != 0 || d[1] != 0) dir = d;
      loc = p.location[1 - best_end];
    }
    if (loc != scene::kNone && loc == first_loc && c.points.size() > 2) {
      c.closed = true;
      c.points.pop_back();
    }
    return c;
  };
  // Chains start where a path ends: a free end or a junction.
  for (uint32_t i = 0; i < pieces.size(); ++i) {
    if (used[i]) continue;
    for (uint8_t e = 0; e < 2 && !used[i]; ++e)
      if (degree(pieces[i].cls, pieces[i].location[e]) != 2) chains.push_back(walk(i, e));
  }
  // Then the loops.
  for (uint32_t i = 0; i < pieces.size(); ++i)
    if (!used[i]) chains.push_back(walk(i, 0));
  return chains;
}

}  // namespace restyle::exporter
