// Object-space meshes: one range of batches (drawn under one modelview and
// projection) welded in object space into locations, vertices and
// primitives, and on demand its edges. These depend only on the object's
// data, so the FrameCache keeps them from frame to frame.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "scene/build_internal.h"

namespace restyle::scene {

// ---------------------------------------------------------------------------
// Small helpers shared by the builder.

M3 upper(const std::array<float, 16>& a) {
  M3 r;
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 3; ++c) r.m[row][c] = a[c * 4 + row];
  return r;
}

// The cofactor matrix: transforms cross products (and so normals) exactly,
// defined even for singular matrices.
M3 cofactor(const M3& a) {
  const auto& m = a.m;
  M3 c;
  c.m[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  c.m[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  c.m[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  c.m[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
  c.m[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
  c.m[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
  c.m[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
  c.m[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
  c.m[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  return c;
}

double determinant(const M3& a) {
  const auto& m = a.m;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

double smallestStretch(const M3& a) {
  // A = m^T m, symmetric positive semi-definite; its smallest eigenvalue by
  // the trigonometric solution of the characteristic cubic.
  double A[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a.m[k][i] * a.m[k][j];
      A[i][j] = s;
    }
  const double tr = A[0][0] + A[1][1] + A[2][2];
  if (!(tr > 0) || !std::isfinite(tr)) return 0;
  const double q = tr / 3;
  const double p1 = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
  double lambda_min;
  if (p1 <= 1e-30 * tr * tr) {
    lambda_min = std::min({A[0][0], A[1][1], A[2][2]});
  } else {
    const double p2 = (A[0][0] - q) * (A[0][0] - q) + (A[1][1] - q) * (A[1][1] - q) + (A[2][2] - q) * (A[2][2] - q) +
                      2 * p1;
    const double p = std::sqrt(p2 / 6);
    double B[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) B[i][j] = (A[i][j] - (i == j ? q : 0)) / p;
    const double detB = B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) -
                        B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0]) +
                        B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]);
    const double r = std::clamp(detB / 2, -1.0, 1.0);
    const double phi = std::acos(r) / 3;
    lambda_min = q + 2 * p * std::cos(phi + 2 * M_PI / 3);
  }
  // Rounding in the eigenvalue is a few ulps of the trace: take it off.
  const double safe = lambda_min - 1e-12 * tr;
  return safe > 0 ? std::sqrt(safe) : 0;
}

void KeyMap::reset(size_t expected) {
  size_t cap = 1024;
  while (cap < expected / 2) cap <<= 1;
  slots_.assign(cap, Slot{kEmptyKey, 0});
  used_ = 0;
}

void KeyMap::grow() {
  spare_.swap(slots_);
  slots_.assign(spare_.size() * 2, Slot{kEmptyKey, 0});
  used_ = 0;
  bool ignored;
  for (const Slot& s : spare_)
    if (s.key != kEmptyKey) findOrInsert(s.key, s.value, ignored);
}

Scratch& scratch() {
  static thread_local Scratch s;
  return s;
}

// ---------------------------------------------------------------------------
// The mesh.

void FrameCache::Mesh::clear() {
  fingerprint = 0;
  has_fingerprint = false;
  positions.clear();
  tolerance = separation = largest = 0;
  plain = false;
  vertex_count = 0;
  vertex_location.clear();
  vertex_source.clear();
  vertex_attributes.clear();
  // (triangles keeps its size: buildObjectMesh writes over it.)
  triangle_locations.clear();
  segments.clear();
  points.clear();
  dropped = degenerate = 0;
  has_edges = false;
  topology.clear();
}

size_t FrameCache::Mesh::bytes() const {
  return positions.size() * sizeof(D3) + vertex_location.size() * 4 + vertex_source.size() * 8 +
         vertex_attributes.size() * 8 + triangles.size() * 12 + triangle_locations.size() * 12 + segments.size() * 8 +
         points.size() * 4 + topology.bytes() + sizeof(Mesh);
}

namespace {

// Recent points: a small direct-mapped table from the bits of a point (x,
// y, z, w) to its location. Consecutive primitives share corners, so most
// lookups end here, before any conversion or grid search; a point found
// here gets the location a weld would give it again (the weld is
// deterministic).
struct RecentPoint {
  uint32_t bits[4];
  uint32_t location;  // kUnset: empty
};
constexpr size_t kRecent = 16384;
constexpr uint32_t kUnset = 0xfffffffeu;

inline uint64_t pointHash(const uint32_t* b) {
  return mix64((uint64_t(b[0]) << 32 | b[1]) * 0x9e3779b97f4a7c15ull ^ (uint64_t(b[2]) << 32 | b[3]));
}
inline bool sameBits(const uint32_t* a, const uint32_t* b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3];
}

struct ObjectScratch {
  GridWelder welder;
  std::vector<RecentPoint> recent;
  std::vector<uint32_t> location_of, stream_vertex, plain;
};
ObjectScratch& objectScratch() {
  static thread_local ObjectScratch s;
  return s;
}

// A finite position of a vertex (x/w, y/w, z/w), or false.
inline bool positionOf(const float* p, D3& q) {
  const double w = p[3];
  q = {p[0], p[1], p[2]};
  if (w != 1.0) q = {p[0] / w, p[1] / w, p[2] / w};
  return w != 0 && std::isfinite(w) && std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
}

// Hashes n bytes for a key; 8 MiB or more in two halves, the second on
// another thread.
uint64_t hashLarge(const void* data, size_t n, uint64_t seed) {
  constexpr size_t kSplit = size_t(8) << 20;
  if (n < kSplit) return hashBulk(data, n, seed);
  const size_t mid = (n / 2) & ~size_t(63);
  const auto* p = static_cast<const uint8_t*>(data);
  uint64_t h[2];
  parallelHalves(2, 2, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      h[i] = i == 0 ? hashBulk(p, mid, seed) : hashBulk(p + mid, n - mid, seed ^ 0x9e3779b97f4a7c15ull);
  });
  return mix64(h[0] ^ mix64(h[1] + n));
}

// Grows lo/hi over the finite positions of n vertices. Where w = 1 the
// float bounds are the double ones: four lanes at a time.
void boundsOf(const float* d, uint32_t n, uint32_t stride, double* lo, double* hi) {
  auto slow = [&](const float* p) {
    D3 q;
    if (!positionOf(p, q)) return;
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], q[k]); hi[k] = std::max(hi[k], q[k]); }
  };
#if defined(__SSE2__)
  __m128 vlo = _mm_set1_ps(INFINITY), vhi = _mm_set1_ps(-INFINITY);
  const __m128 inf = _mm_set1_ps(INFINITY);
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  for (uint32_t v = 0; v < n; ++v) {
    const float* p = d + size_t(v) * stride;
    const __m128 x = _mm_loadu_ps(p);
    // x, y, z finite (|c| < inf is false for NaN too) and w == 1.
    const int finite = _mm_movemask_ps(_mm_cmplt_ps(_mm_and_ps(x, abs_mask), inf));
    if ((finite & 7) == 7 && p[3] == 1.0f) {
      vlo = _mm_min_ps(vlo, x);
      vhi = _mm_max_ps(vhi, x);
    } else {
      slow(p);
    }
  }
  float flo[4], fhi[4];
  _mm_storeu_ps(flo, vlo);
  _mm_storeu_ps(fhi, vhi);
  for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], double(flo[k])); hi[k] = std::max(hi[k], double(fhi[k])); }
#else
  for (uint32_t v = 0; v < n; ++v) slow(d + size_t(v) * stride);
#endif
}

// Whether 16 bytes at a and b are equal.
inline bool same16(const void* a, const void* b) {
#if defined(__SSE2__)
  const __m128i x = _mm_loadu_si128(static_cast<const __m128i*>(a));
  const __m128i y = _mm_loadu_si128(static_cast<const __m128i*>(b));
  return _mm_movemask_epi8(_mm_cmpeq_epi32(x, y)) == 0xffff;
#else
  return std::memcmp(a, b, 16) == 0;
#endif
}

}  // namespace

uint64_t objectFingerprint(const Stream& s, const ObjectRange& o) {
  uint64_t h = 0x5265737479ull;
  for (uint32_t b = 0; b < o.batch_count; ++b) {
    const Batch& bt = s.batches[o.first_batch + b];
    const uint32_t stride = layoutOf(bt.attribs).stride;
    if (bt.eye_space != EyeSpace::FixedFunction) {
      // Captured after its vertex stage: its vertices are in eye space and
      // move with it; its source (the draw and its input data) does not.
      const uint64_t words[2] = {uint64_t(bt.source.id) << 32 | bt.source.version, bt.vertex_count};
      h = hashBytes(words, sizeof words, h);
    } else {
      h = hashBytes(s.vertices(bt), size_t(bt.vertex_count) * stride * sizeof(float), h);
    }
    h = hashBytes(s.batchIndices(bt), size_t(bt.index_count) * 4, h ^ (uint64_t(bt.primitive) << 40 | bt.attribs));
  }
  return h;
}

uint64_t objectContentKey(const Stream& s, const ObjectRange& o) {
  uint64_t h = 0x4b6579ull ^ o.batch_count;
  for (uint32_t b = 0; b < o.batch_count; ++b) {
    const Batch& bt = s.batches[o.first_batch + b];
    const uint32_t stride = layoutOf(bt.attribs).stride;
    const uint64_t words[2] = {uint64_t(bt.vertex_count) << 32 | bt.index_count,
                               uint64_t(bt.attribs) << 8 | uint64_t(bt.primitive)};
    h = hashBulk(words, sizeof words, h);
    h = hashLarge(s.vertices(bt), size_t(bt.vertex_count) * stride * sizeof(float), h);
    h = hashLarge(s.batchIndices(bt), size_t(bt.index_count) * 4, h);
  }
  return h;
}

void buildObjectMesh(const Stream& s, const ObjectRange& o, const BuildOptions& opt, FrameCache::Mesh& m,
                     EdgeWork* helper, std::thread* edges) {
  m.clear();
  ObjectScratch& sc = objectScratch();
  size_t nverts = 0;
  bool plain = true;
  for (uint32_t b = 0; b < o.batch_count; ++b) {
    const Batch& bt = s.batches[o.first_batch + b];
    nverts += bt.vertex_count;
    plain = plain && bt.attribs == 0;
  }
  m.plain = plain;
  const bool want_source = !plain || o.batch_count > 1;

  // The tolerance comes from the extent of the finite positions (x/w, y/w,
  // z/w; not finite, or w = 0, drops the vertex).
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t b = 0; b < o.batch_count; ++b) {
    const Batch& bt = s.batches[o.first_batch + b];
    const uint32_t stride = layoutOf(bt.attribs).stride;
    double part[2][6];  // (min and max commute: the same bounds however split)
    for (auto& p : part)
      for (int k = 0; k < 3; ++k) p[k] = INFINITY, p[3 + k] = -INFINITY;
    parallelHalves(bt.vertex_count, 400000, [&](size_t begin, size_t end) {
      double* p = part[begin == 0 ? 0 : 1];
      boundsOf(s.vertices(bt) + begin * stride, uint32_t(end - begin), stride, p, p + 3);
    });
    for (const auto& p : part)
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[3 + k]);
  }

  // Locations: each vertex welds to the earliest location within the
  // tolerance, or becomes one. The weld also measures how far apart the
  // locations are, up to 8 tolerances (when that keeps the cells small
  // against the extent), which lets the frame skip welding the object to
  // itself in eye space.
  const double tol = weldTolerance(opt.weld_tolerance, lo, hi);
  {
    double extent = 0;
    for (int k = 0; k < 3; ++k)
      if (hi[k] >= lo[k]) extent = std::max(extent, hi[k] - lo[k]);
    const double probe = std::max(tol, std::min(8 * tol, extent * 0x1p-14));
    m.tolerance = tol;
    sc.welder.reset(nverts / 4, tol, nullptr, probe);
  }
  std::vector<uint32_t>& location_of = sc.location_of;  // per vertex of the object's batches
  location_of.resize(nverts);
  sc.recent.assign(kRecent, RecentPoint{{0, 0, 0, 0}, kUnset});
  RecentPoint* recent = sc.recent.data();
  {
    size_t at = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t stride = layoutOf(bt.attribs).stride;
      const float* d = s.vertices(bt);
      const uint32_t nv = bt.vertex_count;
      // In blocks: first whether each vertex repeats one of the 6 before it
      // (a triangle shares two corners with the one before, a quad's second
      // triangle two with its first), else its hash and its recent entry
      // fetched; then, for those the recent table will likely not answer,
      // the position located and its grid cell fetched; then each vertex in
      // order.
      constexpr uint32_t kBlock = 256, kBack = 6;
      uint8_t back[kBlock];
      uint8_t located[kBlock];  // 1: q and where hold the position and its cell; 2: not finite
      uint64_t hashes[kBlock];
      D3 q[kBlock];
      GridWelder::Where where[kBlock];
      for (uint32_t v0 = 0; v0 < nv; v0 += kBlock) {
        const uint32_t n = std::min(kBlock, nv - v0);
        const float* pb = d + size_t(v0) * stride;
        const size_t st = stride;
        for (uint32_t i = 0; i < n; ++i) {
          const float* p = pb + i * st;
          uint8_t k = 0;
          if (v0 + i >= kBack) {
            if (same16(p - st, p)) k = 1;
            else if (same16(p - 2 * st, p)) k = 2;
            else if (same16(p - 3 * st, p)) k = 3;
            else if (same16(p - 4 * st, p)) k = 4;
            else if (same16(p - 5 * st, p)) k = 5;
            else if (same16(p - 6 * st, p)) k = 6;
          } else {
            for (uint32_t j = 1; j <= v0 + i && !k; ++j)
              if (same16(p - j * st, p)) k = uint8_t(j);
          }
          back[i] = k;
          located[i] = 0;
          if (k) continue;
          uint32_t bits[4];
          std::memcpy(bits, p, 16);
          hashes[i] = pointHash(bits);
          prefetchLine(&recent[hashes[i] & (kRecent - 1)]);
        }
        for (uint32_t i = 0; i < n; ++i) {
          if (back[i]) continue;
          const float* p = pb + i * st;
          const RecentPoint& r = recent[hashes[i] & (kRecent - 1)];
          if (r.location != kUnset && same16(r.bits, p)) continue;
          if (!positionOf(p, q[i])) {
            located[i] = 2;
            continue;
          }
          located[i] = 1;
          sc.welder.locate(q[i], where[i]);
          sc.welder.prefetchHome(where[i]);
        }
        uint32_t* out = location_of.data() + at;
        for (uint32_t i = 0; i < n; ++i) {
          if (back[i]) {
            out[i] = out[int64_t(i) - back[i]];
            continue;
          }
          const float* p = pb + i * st;
          RecentPoint& r = recent[hashes[i] & (kRecent - 1)];
          if (r.location != kUnset && same16(r.bits, p)) {
            out[i] = r.location;
            continue;
          }
          if (!located[i]) {
            located[i] = positionOf(p, q[i]) ? 1 : 2;
            if (located[i] == 1) sc.welder.locate(q[i], where[i]);
          }
          uint32_t loc = kNone;
          if (located[i] == 1) {
            const uint32_t next = uint32_t(m.positions.size());
            loc = sc.welder.weldAt(q[i], where[i], next);
            if (loc == next) {
              m.positions.push_back(q[i]);
              if (plain && want_source) m.vertex_source.push_back({b, v0 + i});
            }
          }
          std::memcpy(r.bits, p, 16);
          r.location = loc;
          out[i] = loc;
        }
        at += n;
      }
    }
  }
  // With the locations known, the edges can be built on a second thread
  // while this one goes on with the vertices and primitives (and the caller
  // with the rest of its frame). The triangles' locations are the
  // vertices' (dropping those with a vertex that is not finite, as below).
  if (helper && edges && nverts >= 150000 && std::thread::hardware_concurrency() > 1) {
    const uint32_t nloc = uint32_t(m.positions.size());
    auto work = [&s, o, &m, helper, nloc, &location_of] {
      std::vector<U3>& tri = helper->triangles;
      std::vector<U2>& seg = helper->segments;
      tri.clear();
      seg.clear();
      // The triangles, counted as they come (countEdges' pass, fused).
      helper->bucket.assign(nloc + 2, 0);
      uint32_t* count = helper->bucket.data() + 2;
      size_t base = 0;
      for (uint32_t b = 0; b < o.batch_count; ++b) {
        const Batch& bt = s.batches[o.first_batch + b];
        const uint32_t* idx = s.batchIndices(bt);
        const uint32_t* lo = location_of.data() + base;
        if (bt.primitive == Primitive::Triangles) {
          tri.reserve(tri.size() + bt.index_count / 3);
          for (uint32_t i = 0; i + 2 < bt.index_count; i += 3) {
            const U3 t = {lo[idx[i]], lo[idx[i + 1]], lo[idx[i + 2]]};
            if (t[0] == kNone || t[1] == kNone || t[2] == kNone) continue;
            tri.push_back(t);
            if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
            count[std::min(t[0], t[1])]++;
            count[std::min(t[1], t[2])]++;
            count[std::min(t[2], t[0])]++;
          }
        } else if (bt.primitive == Primitive::Lines) {
          for (uint32_t i = 0; i + 1 < bt.index_count; i += 2) {
            const U2 g = {lo[idx[i]], lo[idx[i + 1]]};
            if (g[0] == kNone || g[1] == kNone) continue;
            seg.push_back(g);
            if (g[0] != g[1]) count[std::min(g[0], g[1])]++;
          }
        }
        base += bt.vertex_count;
      }
      buildEdges(tri.data(), tri.size(), seg.data(), seg.size(), nloc, m.topology, *helper, true);
    };
    try {
      *edges = std::thread(work);
    } catch (...) {  // no thread: the caller builds them
    }
  }

  m.separation = m.positions.size() < 2 ? std::numeric_limits<double>::infinity()
                                        : (tol > 0 ? sc.welder.nearestMiss() : 0.0);
  for (int k = 0; k < 3; ++k)
    if (hi[k] >= lo[k]) m.largest = std::max({m.largest, std::fabs(lo[k]), std::fabs(hi[k])});

  // Vertices: a location and the attribute values (everything after the
  // position in the interleaved record) under the batch's attribute set.
  // Without attributes a vertex is its location.
  std::vector<uint32_t>& stream_vertex = sc.stream_vertex;
  if (plain) {
    m.vertex_count = uint32_t(m.positions.size());
  } else {
    Scratch& gs = scratch();
    gs.map.reset(nverts);
    std::vector<uint32_t>& plain_of = sc.plain;  // vertices of attribute-less batches, by location
    plain_of.assign(m.positions.size(), kNone);
    m.vertex_location.reserve(m.positions.size());
    m.vertex_source.reserve(m.positions.size());
    m.vertex_attributes.reserve(m.positions.size());
    stream_vertex.assign(nverts, kNone);
    size_t at = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t stride = layoutOf(bt.attribs).stride;
      const float* d = s.vertices(bt);
      for (uint32_t v = 0; v < bt.vertex_count; ++v, ++at) {
        const uint32_t loc = location_of[at];
        if (loc == kNone) continue;
        const uint64_t attributes =
            bt.attribs ? hashBytes(d + size_t(v) * stride + 4, (stride - 4) * sizeof(float), bt.attribs) : 0;
        uint32_t lv;
        bool inserted;
        if (!bt.attribs) {
          inserted = plain_of[loc] == kNone;
          if (inserted) plain_of[loc] = uint32_t(m.vertex_location.size());
          lv = plain_of[loc];
        } else {
          lv = gs.map.findOrInsert(mix64(attributes ^ (uint64_t(loc) * 0x9e3779b97f4a7c15ull)),
                                   uint32_t(m.vertex_location.size()), inserted);
        }
        if (inserted) {
          m.vertex_location.push_back(loc);
          m.vertex_source.push_back({b, v});
          m.vertex_attributes.push_back(attributes);
        }
        stream_vertex[at] = lv;
      }
    }
    m.vertex_count = uint32_t(m.vertex_location.size());
  }

  // Primitives, in local vertices; degenerate: fewer than three distinct
  // locations. Plain triangles are written in place over last time's.
  {
    size_t triangles = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b)
      if (s.batches[o.first_batch + b].primitive == Primitive::Triangles)
        triangles += s.batches[o.first_batch + b].index_count / 3;
    if (plain) m.triangles.resize(triangles);
    else m.triangles.clear();
    size_t at = 0;  // plain triangles written
    size_t base = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t* idx = s.batchIndices(bt);
      const uint32_t* lo_of = location_of.data() + base;
      const uint32_t* sv = stream_vertex.data() + base;
      auto lv = [&](uint32_t i) { return plain ? lo_of[idx[i]] : sv[idx[i]]; };
      if (bt.primitive == Primitive::Triangles && plain) {
        // Vertices are locations: written in place, degenerate ones counted.
        U3* out = m.triangles.data();
        uint64_t degenerate = 0;
        for (uint32_t i = 0; i + 2 < bt.index_count; i += 3) {
          const U3 t = {lo_of[idx[i]], lo_of[idx[i + 1]], lo_of[idx[i + 2]]};
          if (t[0] == kNone || t[1] == kNone || t[2] == kNone) { m.dropped++; continue; }
          out[at++] = t;
          degenerate += t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        }
        m.degenerate += degenerate;
      } else if (bt.primitive == Primitive::Triangles) {
        const uint32_t n = bt.index_count / 3;
        m.triangles.reserve(m.triangles.size() + n);
        for (uint32_t i = 0; i + 2 < bt.index_count; i += 3) {
          const U3 t = {lv(i), lv(i + 1), lv(i + 2)};
          if (t[0] == kNone || t[1] == kNone || t[2] == kNone) { m.dropped++; continue; }
          m.triangles.push_back(t);
        }
      } else if (bt.primitive == Primitive::Lines) {
        for (uint32_t i = 0; i + 1 < bt.index_count; i += 2) {
          const uint32_t a = lv(i), c = lv(i + 1);
          if (a == kNone || c == kNone) { m.dropped++; continue; }
          m.segments.push_back({a, c});
        }
      } else {
        for (uint32_t i = 0; i < bt.index_count; ++i) {
          if (lv(i) == kNone) { m.dropped++; continue; }
          m.points.push_back(lv(i));
        }
      }
      base += bt.vertex_count;
    }
    if (plain) m.triangles.resize(at);
    if (!plain) {
      m.triangle_locations.resize(m.triangles.size());
      for (size_t t = 0; t < m.triangles.size(); ++t) {
        U3& l = m.triangle_locations[t];
        for (int k = 0; k < 3; ++k) l[k] = m.vertex_location[m.triangles[t][k]];
        m.degenerate += l[0] == l[1] || l[1] == l[2] || l[0] == l[2];
      }
    }
  }

}

bool proveSeparation(FrameCache::Mesh& m, double d) {
  if (m.separation > d) return true;
  if (!(d > 0) || !std::isfinite(d)) return false;
  // Twice what is asked, so that the next frames (asking a little more or
  // less) find it proven. Cells 4r wide: a location compares with those in
  // its cell and, within r of a face, across it.
  const double r = 2 * d, cell = 4 * r, inv = 1 / cell;
  const size_t n = m.positions.size();
  struct Slot {
    uint64_t key;
    uint32_t head;
  };
  static thread_local std::vector<Slot> table;
  static thread_local std::vector<uint32_t> next;
  size_t cap = 1024;
  while (cap < 2 * n) cap <<= 1;
  table.assign(cap, Slot{0, kNone});
  next.resize(n);
  const size_t mask = cap - 1;
  auto cellKey = [](int64_t x, int64_t y, int64_t z) {
    return mix64((uint64_t(x) * 0x9e3779b97f4a7c15ull) ^ (uint64_t(y) * 0xc2b2ae3d27d4eb4full) ^ uint64_t(z));
  };
  auto slotOf = [&](uint64_t key, bool insert) -> Slot* {
    for (size_t at = key & mask;; at = (at + 1) & mask) {
      if (table[at].head == kNone) {
        if (!insert) return nullptr;
        table[at].key = key;
        return &table[at];
      }
      if (table[at].key == key) return &table[at];
    }
  };
  const double d2 = d * d;
  double min2 = r * r;
  for (uint32_t i = 0; i < n; ++i) {
    const D3& p = m.positions[i];
    int64_t c[3];
    int near[3];
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor(p[k] * inv);
      if (!(std::fabs(f) < 0x1p60)) return false;  // beyond what the cells can hold
      c[k] = int64_t(f);
      const double local = p[k] - f * cell;
      near[k] = local <= r ? -1 : (cell - local <= r ? 1 : 0);
    }
    for (int dz = 0; dz < 2; ++dz) {
      if (dz && !near[2]) break;
      for (int dy = 0; dy < 2; ++dy) {
        if (dy && !near[1]) break;
        for (int dx = 0; dx < 2; ++dx) {
          if (dx && !near[0]) break;
          const Slot* sl = slotOf(cellKey(c[0] + dx * near[0], c[1] + dy * near[1], c[2] + dz * near[2]), false);
          for (uint32_t j = sl ? sl->head : kNone; j != kNone; j = next[j]) {
            const D3& q = m.positions[j];
            const double e2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
            if (e2 <= d2) return false;
            min2 = std::min(min2, e2);
          }
        }
      }
    }
    Slot* home = slotOf(cellKey(c[0], c[1], c[2]), true);
    next[i] = home->head;
    home->head = i;
  }
  m.separation = std::max(m.separation, std::sqrt(min2));
  return m.separation > d;
}

void buildObjectEdges(FrameCache::Mesh& m, EdgeWork& work) {
  std::vector<U2>& seg = work.segments;
  seg.resize(m.segments.size());
  for (size_t i = 0; i < m.segments.size(); ++i)
    seg[i] = {m.vertexLocation(m.segments[i][0]), m.vertexLocation(m.segments[i][1])};
  buildEdges(m.triangleLocations(), m.triangles.size(), seg.data(), seg.size(), m.positions.size(), m.topology, work);
  m.has_edges = true;
}

}  // namespace restyle::scene
