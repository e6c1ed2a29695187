// Scene reconstruction: a Stream to a Frame (HijackGL §3: welded locations,
// edges with their faces, silhouettes and creases; Mohr & Gleicher §3).
//
// The work is split by object (a run of batches under one modelview and
// projection). Each object's object-space mesh (welded locations, vertices,
// primitives, edges with their faces, face normals) depends only on its
// data, so it is cached across frames; only the matrices and the view-
// dependent flags are redone per frame. Objects are then joined in eye
// space at their open locations (those on a boundary edge, a line or a
// point): a cube drawn as six quads under six matrices becomes one closed
// mesh of 8 locations.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "scene/frame.h"
#include "scene/weld.h"

namespace restyle::scene {

// ---------------------------------------------------------------------------
// Needs.

namespace {
constexpr const char* kNeedNames[kNeedCount] = {"locations", "edges",         "face_normals",
                                                "silhouettes", "creases",      "vertex_normals",
                                                "smooth_normals", "screen",    "objects"};
}

const char* needName(uint32_t bit_index) { return bit_index < kNeedCount ? kNeedNames[bit_index] : "?"; }

uint32_t closeNeeds(uint32_t n) {
  n |= kNeedLocations;
  if (n & (kNeedSilhouettes | kNeedCreases)) n |= kNeedEdges | kNeedFaceNormals;
  if (n & kNeedSmoothNormals) n |= kNeedFaceNormals;
  return n & kNeedAll;
}

bool parseNeeds(const std::string& list, uint32_t& needs, std::string& error) {
  needs = 0;
  size_t at = 0;
  while (at <= list.size()) {
    const size_t comma = std::min(list.find(',', at), list.size());
    const std::string name = list.substr(at, comma - at);
    at = comma + 1;
    if (name.empty()) continue;
    if (name == "all") { needs |= kNeedAll; continue; }
    uint32_t k = 0;
    while (k < kNeedCount && name != kNeedNames[k]) ++k;
    if (k == kNeedCount) {
      error = "unknown need '" + name + "' (known: all";
      for (const char* n : kNeedNames) error += std::string(", ") + n;
      error += ")";
      return false;
    }
    needs |= 1u << k;
  }
  needs = closeNeeds(needs);
  return true;
}

void Frame::clear() {
  computed = 0;
  times.clear();
  locations.clear();
  vertices.clear();
  normals.clear();
  colors.clear();
  texcoords.clear();
  triangles.clear();
  segments.clear();
  points.clear();
  degenerate = dropped = 0;
  edges.clear();
  edge_faces.clear();
  boundary = nonmanifold = silhouettes = creases = 0;
  face_normals.clear();
  corner_normals.clear();
  screen.clear();
  objects.clear();
  cache_hits = 0;
}

// ---------------------------------------------------------------------------
// The cached object-space mesh.

struct FrameCache::Mesh {
  uint64_t fingerprint = 0;  // of the object-space data: the object's id
  // Per Stream vertex of the object's batches, in order: its local vertex
  // (kNone when its position is not finite).
  std::vector<uint32_t> stream_vertex;
  // Local vertices: a local location and the Stream vertex holding its
  // attribute values (batch index relative to the object, vertex in batch).
  std::vector<uint32_t> vertex_location;
  std::vector<std::array<uint32_t, 2>> vertex_source;
  std::vector<uint64_t> vertex_attributes;  // hash of the attribute values
  // Local locations, object space (x/w, y/w, z/w), welded in object space.
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<uint32_t, 3>> triangles;  // local vertices
  std::vector<std::array<uint32_t, 2>> segments;
  std::vector<uint32_t> points;
  uint64_t dropped = 0;

  size_t bytes() const {
    return stream_vertex.size() * 4 + vertex_location.size() * 20 + positions.size() * 24 + triangles.size() * 12 +
           segments.size() * 8 + points.size() * 4 + sizeof(Mesh);
  }
};

void FrameCache::clear() {
  lru_.clear();
  map_.clear();
  bytes_ = 0;
}

std::shared_ptr<const FrameCache::Mesh> FrameCache::find(uint64_t key) {
  auto it = map_.find(key);
  if (it == map_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.first);
  return it->second.second;
}

// Evicted meshes stay alive while a frame being built holds them.
std::shared_ptr<const FrameCache::Mesh> FrameCache::insert(uint64_t key, Mesh&& mesh) {
  auto m = std::make_shared<Mesh>(std::move(mesh));
  const size_t b = m->bytes();
  if (auto it = map_.find(key); it != map_.end()) {
    bytes_ -= it->second.second->bytes();
    lru_.erase(it->second.first);
    map_.erase(it);
  }
  lru_.push_front(key);
  map_[key] = {lru_.begin(), m};
  bytes_ += b;
  // Drop the least recently used, but never the entry just inserted (the
  // frame being built holds it).
  while (bytes_ > max_bytes_ && lru_.size() > 1) {
    const uint64_t victim = lru_.back();
    auto it = map_.find(victim);
    bytes_ -= it->second.second->bytes();
    map_.erase(it);
    lru_.pop_back();
  }
  return m;
}

namespace {

using Clock = std::chrono::steady_clock;
using D3 = std::array<double, 3>;

D3 sub(const D3& a, const D3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
D3 cross(const D3& a, const D3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double length(const D3& a) { return std::sqrt(dot(a, a)); }
D3 normalized(const D3& a) {
  const double l = length(a);
  if (!(l > 0) || !std::isfinite(l)) return {0, 0, 0};
  return {a[0] / l, a[1] / l, a[2] / l};
}
std::array<float, 3> toFloat(const D3& a) { return {float(a[0]), float(a[1]), float(a[2])}; }
D3 toDouble(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// Upper 3x3 of a column-major 4x4: m(r, c) = a[c * 4 + r].
struct M3 {
  double m[3][3];
  D3 apply(const D3& v) const {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
  }
};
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

std::array<double, 4> mul4(const std::array<float, 16>& a, const std::array<double, 4>& v) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row)
    r[row] = a[row] * v[0] + a[4 + row] * v[1] + a[8 + row] * v[2] + a[12 + row] * v[3];
  return r;
}

bool isOrthographic(const std::array<float, 16>& p) { return p[3] == 0 && p[7] == 0 && p[11] == 0; }

// Open-addressing map from a 64-bit key to a 32-bit value, reused across calls.
class KeyMap {
 public:
  // Starts at a fraction of `expected` and grows: tables far larger than the
  // caches cost a miss per probe.
  void reset(size_t expected) {
    size_t cap = 1024;
    while (cap < expected / 2) cap <<= 1;
    keys_.assign(cap, kEmptyKey);
    values_.resize(cap);
    used_ = 0;
  }
  // Returns the value for key, inserting `value` when absent (inserted = true).
  uint32_t findOrInsert(uint64_t key, uint32_t value, bool& inserted) {
    if (key == kEmptyKey) key = kEmptyKey - 1;  // the one key that cannot be stored: folded
    if ((used_ + 1) * 2 > keys_.size()) grow();
    const size_t mask = keys_.size() - 1;
    for (size_t at = mix64(key) & mask;; at = (at + 1) & mask) {
      if (keys_[at] == key) { inserted = false; return values_[at]; }
      if (keys_[at] == kEmptyKey) {
        keys_[at] = key;
        values_[at] = value;
        ++used_;
        inserted = true;
        return value;
      }
    }
  }

 private:
  static constexpr uint64_t kEmptyKey = ~uint64_t(0);
  void grow() {
    std::vector<uint64_t> k;
    std::vector<uint32_t> v;
    k.swap(keys_);
    v.swap(values_);
    keys_.assign(k.size() * 2, kEmptyKey);
    values_.resize(k.size() * 2);
    used_ = 0;
    bool ignored;
    for (size_t i = 0; i < k.size(); ++i)
      if (k[i] != kEmptyKey) findOrInsert(k[i], v[i], ignored);
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t used_ = 0;
};

// Exact duplicates of a point (same bits of x, y, z, w) found by hashing,
// before the tolerance weld sees only the distinct points.
class ExactPoints {
 public:
  void reset() {
    slots_.assign(4096, kNone);
    points_.clear();
    recent_.assign(kRecent, Recent{{}, kNone});
  }
  // The index of p among the distinct points so far (added when new).
  uint32_t find(const float* p, bool& inserted) {
    std::array<uint32_t, 4> bits;
    std::memcpy(bits.data(), p, 16);
    const uint64_t h = hash(bits);
    // Consecutive primitives share corners: a small direct-mapped table of
    // recent points answers most lookups without touching the big one.
    Recent& r = recent_[h & (kRecent - 1)];
    if (r.id != kNone && same(r.bits, bits)) { inserted = false; return r.id; }
    if ((points_.size() + 1) * 2 > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t at = h & mask;; at = (at + 1) & mask) {
      const uint32_t i = slots_[at];
      if (i == kNone) {
        slots_[at] = uint32_t(points_.size());
        points_.push_back(bits);
        inserted = true;
        r = {bits, slots_[at]};
        return slots_[at];
      }
      if (same(points_[i], bits)) {
        inserted = false;
        r = {bits, i};
        return i;
      }
    }
  }
  size_t size() const { return points_.size(); }
  const std::array<uint32_t, 4>& bits(uint32_t i) const { return points_[i]; }

 private:
  static constexpr size_t kRecent = 16384;
  struct Recent {
    std::array<uint32_t, 4> bits;
    uint32_t id;
  };
  static bool same(const std::array<uint32_t, 4>& a, const std::array<uint32_t, 4>& b) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2] && a[3] == b[3];
  }
  static uint64_t hash(const std::array<uint32_t, 4>& b) {
    return mix64((uint64_t(b[0]) << 32 | b[1]) * 0x9e3779b97f4a7c15ull ^ (uint64_t(b[2]) << 32 | b[3]));
  }
  void grow() {
    slots_.assign(slots_.size() * 2, kNone);
    const size_t mask = slots_.size() - 1;
    for (uint32_t i = 0; i < points_.size(); ++i) {
      size_t at = hash(points_[i]) & mask;
      while (slots_[at] != kNone) at = (at + 1) & mask;
      slots_[at] = i;
    }
  }
  std::vector<uint32_t> slots_;
  std::vector<std::array<uint32_t, 4>> points_;
  std::vector<Recent> recent_;
};

// Reused working memory (one per thread).
struct Scratch {
  GridWelder welder;
  ExactPoints exact;
  std::vector<uint32_t> exact_of, location_of, plain;
  std::vector<D3> distinct;
  KeyMap map, map2;
  std::vector<uint32_t> u32, u32b;
};
Scratch& scratch() {
  static thread_local Scratch s;
  return s;
}

struct ObjectRange {
  uint32_t first_batch, batch_count, transform;
};

// Builds the object-space mesh of batches [first, first + count).
FrameCache::Mesh buildMesh(const Stream& s, const ObjectRange& o, const BuildOptions& opt) {
  FrameCache::Mesh m;
  Scratch& sc = scratch();
  // Exact duplicates first (the common case: programs send shared corners
  // with identical bits), then the tolerance weld over the distinct points.
  // Positions are x/w, y/w, z/w; not finite (or w = 0) drops the vertex.
  size_t nverts = 0;
  for (uint32_t b = 0; b < o.batch_count; ++b) nverts += s.batches[o.first_batch + b].vertex_count;
  std::vector<uint32_t>& exact_of = sc.exact_of;
  exact_of.resize(nverts);
  sc.exact.reset();
  std::vector<D3>& distinct = sc.distinct;
  distinct.clear();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  uint64_t h = 0x5265737479ull;
  {
    size_t at = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t stride = layoutOf(bt.attribs).stride;
      const float* d = s.vertices(bt);
      h = hashBytes(d, size_t(bt.vertex_count) * stride * sizeof(float), h);
      h = hashBytes(s.batchIndices(bt), size_t(bt.index_count) * 4, h ^ (uint64_t(bt.primitive) << 40 | bt.attribs));
      for (uint32_t v = 0; v < bt.vertex_count; ++v, ++at) {
        const float* p = d + size_t(v) * stride;
        bool inserted;
        const uint32_t e = sc.exact.find(p, inserted);
        exact_of[at] = e;
        if (!inserted) continue;
        const double w = p[3];
        D3 q = {p[0], p[1], p[2]};
        if (w != 1.0) q = {p[0] / w, p[1] / w, p[2] / w};
        const bool ok = w != 0 && std::isfinite(w) && std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
        if (!ok) q = {NAN, NAN, NAN};
        distinct.push_back(q);
        if (!ok) continue;
        for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], q[k]); hi[k] = std::max(hi[k], q[k]); }
      }
    }
  }
  m.fingerprint = h;
  std::vector<uint32_t>& location_of = sc.location_of;
  location_of.assign(distinct.size(), kNone);
  m.positions.reserve(distinct.size());
  sc.welder.reset(distinct.size(), weldTolerance(opt.weld_tolerance, lo, hi));
  for (uint32_t e = 0; e < distinct.size(); ++e) {
    const D3& q = distinct[e];
    if (std::isnan(q[0])) continue;
    const uint32_t rep = sc.welder.weld(q, e);
    if (rep == e) {
      location_of[e] = uint32_t(m.positions.size());
      m.positions.push_back(q);
    } else {
      location_of[e] = location_of[rep];
    }
  }

  // Vertices: a location and the attribute values (everything after the
  // position in the interleaved record) under the batch's attribute set.
  sc.map.reset(nverts);
  std::vector<uint32_t>& plain = sc.plain;  // vertices of attribute-less batches, by location
  plain.assign(m.positions.size(), kNone);
  m.vertex_location.reserve(m.positions.size());
  m.vertex_source.reserve(m.positions.size());
  m.vertex_attributes.reserve(m.positions.size());
  m.stream_vertex.assign(nverts, kNone);
  {
    size_t at = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t stride = layoutOf(bt.attribs).stride;
      const float* d = s.vertices(bt);
      for (uint32_t v = 0; v < bt.vertex_count; ++v, ++at) {
        const uint32_t loc = location_of[exact_of[at]];
        if (loc == kNone) continue;
        const uint64_t attributes =
            bt.attribs ? hashBytes(d + size_t(v) * stride + 4, (stride - 4) * sizeof(float), bt.attribs) : 0;
        uint32_t lv;
        bool inserted;
        if (!bt.attribs) {
          inserted = plain[loc] == kNone;
          if (inserted) plain[loc] = uint32_t(m.vertex_location.size());
          lv = plain[loc];
        } else {
          lv = sc.map.findOrInsert(mix64(attributes ^ (uint64_t(loc) * 0x9e3779b97f4a7c15ull)),
                                   uint32_t(m.vertex_location.size()), inserted);
        }
        if (inserted) {
          m.vertex_location.push_back(loc);
          m.vertex_source.push_back({b, v});
          m.vertex_attributes.push_back(attributes);
        }
        m.stream_vertex[at] = lv;
      }
    }
  }

  // Primitives, in local vertices.
  {
    size_t base = 0;
    for (uint32_t b = 0; b < o.batch_count; ++b) {
      const Batch& bt = s.batches[o.first_batch + b];
      const uint32_t* idx = s.batchIndices(bt);
      auto lv = [&](uint32_t i) { return m.stream_vertex[base + idx[i]]; };
      if (bt.primitive == Primitive::Triangles) {
        for (uint32_t i = 0; i + 2 < bt.index_count; i += 3) {
          const std::array<uint32_t, 3> t = {lv(i), lv(i + 1), lv(i + 2)};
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
  }

  return m;
}

// The cache key of an object: its content (vertex data and indices) and
// the options that shape its mesh. A display list's or buffer's version is
// not enough: a list's vertices take attributes current at the call, and one
// buffer may be drawn in several parts.
uint64_t objectKey(const Stream& s, const ObjectRange& o, const BuildOptions& opt) {
  uint64_t h = mix64(o.batch_count);
  const double params[1] = {opt.weld_tolerance};
  h = hashBytes(params, sizeof params, h);
  for (uint32_t b = 0; b < o.batch_count; ++b) {
    const Batch& bt = s.batches[o.first_batch + b];
    const uint64_t words[2] = {uint64_t(bt.vertex_count) << 32 | bt.index_count,
                               uint64_t(bt.attribs) << 8 | uint64_t(bt.primitive)};
    h = hashBytes(words, sizeof words, h);
    h = hashBytes(s.vertices(bt), size_t(bt.vertex_count) * layoutOf(bt.attribs).stride * sizeof(float), h);
    h = hashBytes(s.batchIndices(bt), size_t(bt.index_count) * 4, h);
  }
  return h;
}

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

}  // namespace

void buildFrame(const Stream& s, const BuildOptions& options, Frame& f, FrameCache* cache) {
  f.clear();
  const uint32_t needs = closeNeeds(options.needs);
  const bool want_edges = needs & kNeedEdges;
  StepTimer timer(f);
  Scratch& sc = scratch();

  // Objects: a new one where the modelview (or the projection) changes.
  std::vector<ObjectRange> ranges;
  for (uint32_t b = 0; b < s.batches.size(); ++b) {
    const Transform& t = s.transforms[s.batches[b].transform];
    if (!ranges.empty()) {
      const Transform& prev = s.transforms[s.batches[ranges.back().first_batch].transform];
      if (prev.modelview == t.modelview && prev.projection == t.projection && prev.viewport == t.viewport) {
        ranges.back().batch_count++;
        continue;
      }
    }
    ranges.push_back({b, 1, s.batches[b].transform});
  }

  // Object-space meshes, from the cache or built.
  std::vector<std::shared_ptr<const FrameCache::Mesh>> meshes(ranges.size());
  std::vector<uint8_t> hit(ranges.size(), 0);
  std::vector<uint32_t> range_of_triangle;
  // Locations in double precision: face normals and facing are computed from
  // these, not from the float copies (grazing faces of fine meshes).
  std::vector<D3> eye_of_location;
  for (size_t i = 0; i < ranges.size(); ++i) {
    if (cache) {
      const uint64_t key = objectKey(s, ranges[i], options);
      if (auto m = cache->find(key)) {
        meshes[i] = m;
        hit[i] = 1;
        f.cache_hits++;
        continue;
      }
      meshes[i] = cache->insert(key, buildMesh(s, ranges[i], options));
    } else {
      meshes[i] = std::make_shared<const FrameCache::Mesh>(buildMesh(s, ranges[i], options));
    }
  }
  timer.done("object_meshes");

  // The program's normals go to eye space with sign(det) * cofactor: the
  // inverse transpose up to scale, defined for singular matrices too.
  std::vector<M3> normal_matrix(ranges.size());
  for (size_t i = 0; i < ranges.size(); ++i) {
    const M3 mv = upper(s.transforms[ranges[i].transform].modelview);
    normal_matrix[i] = cofactor(mv);
    if (determinant(mv) < 0)
      for (auto& row : normal_matrix[i].m)
        for (double& x : row) x = -x;
  }

  // Locations in eye space, welded across all objects that share a
  // projection and viewport (object-space welding has already merged each
  // object's own duplicates). Positions that overflow are dropped.
  std::vector<uint32_t> loc_base(ranges.size());
  size_t nloc = 0;
  for (size_t i = 0; i < ranges.size(); ++i) {
    loc_base[i] = uint32_t(nloc);
    nloc += meshes[i]->positions.size();
  }
  std::vector<uint32_t>& global_loc = sc.u32b;  // per (object, local location), concatenated
  global_loc.assign(nloc, kNone);
  std::vector<D3> eye(nloc);
  std::vector<uint8_t> finite(nloc, 0);
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < ranges.size(); ++i) {
    const auto& mv = s.transforms[ranges[i].transform].modelview;
    const FrameCache::Mesh& m = *meshes[i];
    for (size_t l = 0; l < m.positions.size(); ++l) {
      const auto e = mul4(mv, {m.positions[l][0], m.positions[l][1], m.positions[l][2], 1.0});
      D3 p = {e[0], e[1], e[2]};
      if (e[3] != 1.0) p = {e[0] / e[3], e[1] / e[3], e[2] / e[3]};
      const bool ok = e[3] != 0 && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) &&
                      std::fabs(p[0]) < 1e37 && std::fabs(p[1]) < 1e37 && std::fabs(p[2]) < 1e37;
      eye[loc_base[i] + l] = p;
      finite[loc_base[i] + l] = ok;
      if (ok)
        for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], p[k]); hi[k] = std::max(hi[k], p[k]); }
    }
  }
  {
    std::vector<uint32_t> group(ranges.size());
    for (size_t i = 0; i < ranges.size(); ++i) {
      const Transform& t = s.transforms[ranges[i].transform];
      group[i] = uint32_t(i);
      for (size_t j = 0; j < i; ++j) {
        const Transform& u = s.transforms[ranges[j].transform];
        if (u.projection == t.projection && u.viewport == t.viewport) { group[i] = group[j]; break; }
      }
    }
    sc.welder.reset(nloc, weldTolerance(options.weld_tolerance, lo, hi));
    for (size_t i = 0; i < ranges.size(); ++i) {
      for (size_t l = 0; l < meshes[i]->positions.size(); ++l) {
        const uint32_t at = loc_base[i] + uint32_t(l);
        if (!finite[at]) continue;
        const uint32_t rep = sc.welder.weld(eye[at], at, group[i]);
        if (rep == at) {
          global_loc[at] = uint32_t(f.locations.size());
          f.locations.push_back(toFloat(eye[at]));
          eye_of_location.push_back(eye[at]);
        } else {
          global_loc[at] = global_loc[rep];
        }
      }
    }
  }
  timer.done("weld");

  // Vertices: a location and attribute values; the same pair from different
  // objects is one vertex.
  const bool want_normals = needs & kNeedVertexNormals;
  {
    KeyMap& ids = sc.map;
    ids.reset(nloc + 16);
    KeyMap& normal_ids = sc.map2;
    normal_ids.reset(want_normals ? 1024 : 16);
    std::vector<uint32_t>& vertex_of = sc.u32;  // per (object, local vertex), concatenated
    vertex_of.clear();
    std::vector<uint32_t> vert_base(ranges.size());
    std::vector<std::array<float, 4>> colors, texcoords;  // per vertex, deduplicated below
    for (size_t i = 0; i < ranges.size(); ++i) {
      const FrameCache::Mesh& m = *meshes[i];
      vert_base[i] = uint32_t(vertex_of.size());
      for (size_t v = 0; v < m.vertex_location.size(); ++v) {
        const uint32_t loc = global_loc[loc_base[i] + m.vertex_location[v]];
        if (loc == kNone) { vertex_of.push_back(kNone); continue; }
        bool inserted;
        const uint64_t key = mix64(m.vertex_attributes[v] ^ (uint64_t(loc) * 0x9e3779b97f4a7c15ull));
        const uint32_t g = ids.findOrInsert(key, uint32_t(f.vertices.size()), inserted);
        vertex_of.push_back(g);
        if (!inserted) continue;
        const uint32_t bi = ranges[i].first_batch + m.vertex_source[v][0];
        const Batch& bt = s.batches[bi];
        const VertexLayout lay = layoutOf(bt.attribs);
        const float* d = s.vertices(bt) + size_t(m.vertex_source[v][1]) * lay.stride;
        Vertex out;
        out.location = loc;
        out.batch = bi;
        if (lay.color >= 0) {
          out.color = uint32_t(colors.size());
          colors.push_back({d[lay.color], d[lay.color + 1], d[lay.color + 2], d[lay.color + 3]});
        }
        if (lay.texcoord[0] >= 0) {
          const float* t = d + lay.texcoord[0];
          out.texcoord = uint32_t(texcoords.size());
          texcoords.push_back({t[0], t[1], t[2], t[3]});
        }
        if (want_normals && lay.normal >= 0) {
          const D3 n = normalized(normal_matrix[i].apply({d[lay.normal], d[lay.normal + 1], d[lay.normal + 2]}));
          const std::array<float, 3> nf = toFloat(n);
          out.normal = normal_ids.findOrInsert(hashBytes(nf.data(), sizeof nf, 1), uint32_t(f.normals.size()), inserted);
          if (inserted) f.normals.push_back(nf);
        }
        f.vertices.push_back(out);
      }
    }
    // Attribute values, deduplicated.
    auto dedup = [&](std::vector<std::array<float, 4>>& values, std::vector<std::array<float, 4>>& unique,
                     uint32_t Vertex::*field) {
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

    // Primitives. Degenerate: fewer than three distinct (eye-space) locations.
    for (size_t i = 0; i < ranges.size(); ++i) {
      const FrameCache::Mesh& m = *meshes[i];
      auto gv = [&](uint32_t lv) { return vertex_of[vert_base[i] + lv]; };
      for (const auto& lt : m.triangles) {
        Triangle tri;
        tri.v = {gv(lt[0]), gv(lt[1]), gv(lt[2])};
        if (tri.v[0] == kNone || tri.v[1] == kNone || tri.v[2] == kNone) { f.dropped++; continue; }
        const uint32_t a = f.vertices[tri.v[0]].location, b = f.vertices[tri.v[1]].location,
                       c = f.vertices[tri.v[2]].location;
        tri.object = uint32_t(i);
        if (a == b || b == c || a == c) {
          tri.flags = kTriangleDegenerate;
          f.degenerate++;
        }
        f.triangles.push_back(tri);
      }
      for (const auto& sg : m.segments) {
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
  }
  f.computed |= kNeedLocations;
  if (want_normals) f.computed |= kNeedVertexNormals;
  timer.done("vertices");

  // Objects: a new one where the modelview changes (the papers'
  // assumption); a projection change alone continues the object. Triangles
  // name their object; until here they name their range.
  {
    std::vector<uint32_t> object_of(ranges.size(), 0);
    std::vector<uint64_t> fingerprint;
    for (size_t i = 0; i < ranges.size(); ++i) {
      const bool same = i > 0 && s.transforms[ranges[i].transform].modelview ==
                                     s.transforms[ranges[i - 1].transform].modelview;
      if (!same) fingerprint.push_back(0);
      object_of[i] = uint32_t(fingerprint.size() - 1);
      fingerprint.back() = mix64(fingerprint.back() ^ meshes[i]->fingerprint);
    }
    range_of_triangle.resize(f.triangles.size());
    for (size_t t = 0; t < f.triangles.size(); ++t) {
      range_of_triangle[t] = f.triangles[t].object;
      f.triangles[t].object = object_of[range_of_triangle[t]];
    }
    if (needs & kNeedObjects) {
      std::unordered_map<uint64_t, uint32_t> seen;
      f.objects.resize(fingerprint.size());
      for (size_t o = 0; o < fingerprint.size(); ++o) {
        // Identical geometry drawn twice gets two ids, in drawing order.
        f.objects[o].id = mix64(fingerprint[o] + seen[fingerprint[o]]++ * 0x9e3779b97f4a7c15ull);
        f.objects[o].cached = true;
      }
      for (size_t i = 0; i < ranges.size(); ++i) {
        Object& o = f.objects[object_of[i]];
        if (o.batch_count == 0) {
          o.transform = ranges[i].transform;
          o.first_batch = ranges[i].first_batch;
        }
        o.batch_count += ranges[i].batch_count;
        o.cached = o.cached && hit[i];
      }
      uint32_t t = 0;
      for (size_t o = 0; o < f.objects.size(); ++o) {
        f.objects[o].first_triangle = t;
        while (t < f.triangles.size() && f.triangles[t].object == o) ++t;
        f.objects[o].triangle_count = t - f.objects[o].first_triangle;
      }
      f.computed |= kNeedObjects;
    }
  }

  // Edges, by bucketing each half-edge (and segment) under its smaller
  // location: no hash table, and buckets are as small as vertex degrees.
  if (want_edges) {
    const size_t nt = f.triangles.size(), ns = f.segments.size(), nl = f.locations.size();
    std::vector<uint32_t> bucket(nl + 1, 0);
    struct HalfEdge { uint32_t hi, ref; };  // ref: 3 * triangle + corner, or kSegment | segment
    constexpr uint32_t kSegment = 0x80000000u;
    auto ends = [&](uint32_t ref, uint32_t& a, uint32_t& b) {
      if (ref & kSegment) {
        const Segment& sg = f.segments[ref & ~kSegment];
        a = f.vertices[sg.v[0]].location, b = f.vertices[sg.v[1]].location;
      } else {
        const Triangle& t = f.triangles[ref / 3];
        a = f.vertices[t.v[ref % 3]].location, b = f.vertices[t.v[(ref % 3 + 1) % 3]].location;
      }
    };
    auto each = [&](auto&& fn) {
      for (uint32_t t = 0; t < nt; ++t)
        if (!(f.triangles[t].flags & kTriangleDegenerate))
          for (uint32_t k = 0; k < 3; ++k) fn(3 * t + k);
      for (uint32_t i = 0; i < ns; ++i) fn(kSegment | i);
    };
    each([&](uint32_t ref) {
      uint32_t a, b;
      ends(ref, a, b);
      if (a != b) bucket[std::min(a, b) + 1]++;
    });
    for (size_t l = 0; l < nl; ++l) bucket[l + 1] += bucket[l];
    std::vector<HalfEdge> half(bucket[nl]);
    {
      std::vector<uint32_t> fill(bucket.begin(), bucket.end() - 1);
      each([&](uint32_t ref) {
        uint32_t a, b;
        ends(ref, a, b);
        if (a != b) half[fill[std::min(a, b)]++] = {std::max(a, b), ref};
      });
    }
    std::vector<uint32_t> edge_of_half(half.size());
    for (size_t l = 0; l < nl; ++l) {
      const uint32_t first = bucket[l], last = bucket[l + 1];
      const bool sorted = last - first > 32;  // a fan's centre: sort instead of scanning
      if (sorted)
        std::sort(half.begin() + first, half.begin() + last,
                  [](const HalfEdge& x, const HalfEdge& y) { return x.hi < y.hi || (x.hi == y.hi && x.ref < y.ref); });
      for (uint32_t i = first; i < last; ++i) {
        uint32_t e = kNone;
        if (sorted) {
          if (i > first && half[i - 1].hi == half[i].hi) e = edge_of_half[i - 1];
        } else {
          for (uint32_t j = first; j < i && e == kNone; ++j)
            if (half[j].hi == half[i].hi) e = edge_of_half[j];
        }
        if (e == kNone) {
          e = uint32_t(f.edges.size());
          Edge ed;
          ed.location = {uint32_t(l), half[i].hi};
          f.edges.push_back(ed);
        }
        edge_of_half[i] = e;
        const uint32_t ref = half[i].ref;
        if (ref & kSegment) {
          f.segments[ref & ~kSegment].edge = e;
          f.edges[e].flags |= kEdgeDrawn;
        } else {
          f.triangles[ref / 3].edge[ref % 3] = e;
          f.edges[e].face_count++;
        }
      }
    }
    uint32_t total = 0;
    for (Edge& e : f.edges) {
      e.first_face = total;
      total += e.face_count;
      e.face_count = 0;
    }
    f.edge_faces.resize(total);
    for (uint32_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k)
        if (const uint32_t e = f.triangles[t].edge[k]; e != kNone) {
          Edge& ed = f.edges[e];
          f.edge_faces[ed.first_face + ed.face_count++] = t;
        }
    for (Edge& e : f.edges) {
      if (e.face_count == 1) { e.flags |= kEdgeBoundary; f.boundary++; }
      if (e.face_count >= 3) { e.flags |= kEdgeNonManifold; f.nonmanifold++; }
    }
    f.computed |= kNeedEdges;
    timer.done("edges");
  }

  // Face normals from the eye-space locations, in the program's winding.
  std::vector<D3> face_normal_d;
  if (needs & kNeedFaceNormals) {
    f.face_normals.resize(f.triangles.size());
    face_normal_d.assign(f.triangles.size(), {0, 0, 0});
    for (size_t t = 0; t < f.triangles.size(); ++t) {
      Triangle& tr = f.triangles[t];
      if (tr.flags & kTriangleDegenerate) { f.face_normals[t] = {0, 0, 0}; continue; }
      const D3& a = eye_of_location[f.vertices[tr.v[0]].location];
      const D3& b = eye_of_location[f.vertices[tr.v[1]].location];
      const D3& c = eye_of_location[f.vertices[tr.v[2]].location];
      const D3 n = normalized(cross(sub(b, a), sub(c, a)));
      face_normal_d[t] = n;
      f.face_normals[t] = toFloat(n);
      if (n[0] == 0 && n[1] == 0 && n[2] == 0) tr.flags |= kTriangleZeroArea;
    }
    f.computed |= kNeedFaceNormals;
    timer.done("face_normals");
  }

  // Silhouettes and creases, per edge, with the faces' windings made
  // consistent across the edge first.
  const bool want_sil = needs & kNeedSilhouettes, want_crease = needs & kNeedCreases;
  if (want_sil || want_crease) {
    const double crease = options.crease_degrees * M_PI / 180.0;
    // Facing: dot of the normal with the direction to the eye (perspective:
    // the eye at the origin; orthographic: +z).
    std::vector<int8_t> facing(f.triangles.size(), 0);
    if (want_sil) {
      for (size_t t = 0; t < f.triangles.size(); ++t) {
        Triangle& tr = f.triangles[t];
        if (tr.flags & (kTriangleDegenerate | kTriangleZeroArea)) continue;
        const D3& n = face_normal_d[t];
        const Transform& xf = s.transforms[ranges[range_of_triangle[t]].transform];
        const D3& p = eye_of_location[f.vertices[tr.v[0]].location];
        const double d = isOrthographic(xf.projection) ? n[2] : -dot(n, p);
        facing[t] = d > 0 ? 1 : (d < 0 ? -1 : 0);
        if (facing[t] > 0) tr.flags |= kTriangleFront;
      }
    }
    // +1 when triangle t runs a -> b, -1 when b -> a.
    auto direction = [&](uint32_t t, uint32_t a, uint32_t b) {
      const Triangle& tr = f.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const uint32_t p = f.vertices[tr.v[k]].location, q = f.vertices[tr.v[(k + 1) % 3]].location;
        if (p == a && q == b) return 1;
        if (p == b && q == a) return -1;
      }
      return 0;
    };
    for (Edge& e : f.edges) {
      // Only an edge with exactly two faces has a well-defined pair of
      // neighbours; non-manifold edges (coincident or fin faces) stay unflagged.
      if (e.face_count != 2) continue;
      const uint32_t f0 = f.edge_faces[e.first_face];
      const int d0 = direction(f0, e.location[0], e.location[1]);
      const D3& n0 = face_normal_d[f0];
      for (uint32_t k = 1; k < e.face_count; ++k) {
        const uint32_t fk = f.edge_faces[e.first_face + k];
        // Consistent windings traverse a shared edge in opposite directions.
        const double flip = direction(fk, e.location[0], e.location[1]) == d0 ? -1.0 : 1.0;
        if (want_sil && facing[f0] != 0 && facing[fk] != 0 && facing[f0] != flip * facing[fk]) e.flags |= kEdgeSilhouette;
        if (want_crease) {
          const D3& nk = face_normal_d[fk];
          if ((n0[0] || n0[1] || n0[2]) && (nk[0] || nk[1] || nk[2])) {
            const D3 m = {flip * nk[0], flip * nk[1], flip * nk[2]};
            if (std::atan2(length(cross(n0, m)), dot(n0, m)) > crease) e.flags |= kEdgeCrease;
          }
        }
      }
      if (e.flags & kEdgeSilhouette) f.silhouettes++;
      if (e.flags & kEdgeCrease) f.creases++;
    }
    if (want_sil) f.computed |= kNeedSilhouettes;
    if (want_crease) f.computed |= kNeedCreases;
    timer.done("flags");
  }

  // Smooth normals per triangle corner: angle-weighted face normals of the
  // triangles around the location, except across creases.
  if (needs & kNeedSmoothNormals) {
    const double cos_crease = std::cos(options.crease_degrees * M_PI / 180.0);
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
    f.computed |= kNeedSmoothNormals;
    timer.done("smooth_normals");
  }

  // Window coordinates per vertex with its batch's projection and viewport.
  if (needs & kNeedScreen) {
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
    f.computed |= kNeedScreen;
    timer.done("screen");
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

std::string checkFrame(const Frame& f) {
  const size_t nl = f.locations.size(), nv = f.vertices.size();
  for (size_t v = 0; v < nv; ++v) {
    const Vertex& x = f.vertices[v];
    if (x.location >= nl) return "vertex " + std::to_string(v) + ": location out of range";
    if (x.normal != kNone && x.normal >= f.normals.size()) return "vertex " + std::to_string(v) + ": normal out of range";
    if (x.color != kNone && x.color >= f.colors.size()) return "vertex " + std::to_string(v) + ": colour out of range";
    if (x.texcoord != kNone && x.texcoord >= f.texcoords.size())
      return "vertex " + std::to_string(v) + ": texcoord out of range";
  }
  const bool edges = f.computed & kNeedEdges;
  uint64_t degenerate = 0;
  for (size_t t = 0; t < f.triangles.size(); ++t) {
    const Triangle& tr = f.triangles[t];
    const std::string at = "triangle " + std::to_string(t) + ": ";
    for (uint32_t v : tr.v)
      if (v >= nv) return at + "vertex out of range";
    if ((f.computed & kNeedObjects) && tr.object >= f.objects.size()) return at + "object out of range";
    const uint32_t l[3] = {f.vertices[tr.v[0]].location, f.vertices[tr.v[1]].location, f.vertices[tr.v[2]].location};
    const bool distinct = l[0] != l[1] && l[1] != l[2] && l[0] != l[2];
    if (distinct == bool(tr.flags & kTriangleDegenerate)) return at + "degenerate flag wrong";
    if (!distinct) {
      degenerate++;
      for (uint32_t e : tr.edge)
        if (e != kNone) return at + "degenerate but in adjacency";
      continue;
    }
    if (!edges) continue;
    for (int k = 0; k < 3; ++k) {
      const uint32_t e = tr.edge[k];
      if (e >= f.edges.size()) return at + "edge out of range";
      const Edge& ed = f.edges[e];
      const uint32_t a = std::min(l[k], l[(k + 1) % 3]), b = std::max(l[k], l[(k + 1) % 3]);
      if (ed.location[0] != a || ed.location[1] != b) return at + "edge does not join its corners";
      bool listed = false;
      for (uint32_t i = 0; i < ed.face_count; ++i) listed |= f.edge_faces[ed.first_face + i] == t;
      if (!listed) return at + "not among its edge's faces";
    }
  }
  if (degenerate != f.degenerate) return "degenerate count wrong";
  if (edges) {
    uint64_t boundary = 0, nonmanifold = 0;
    for (size_t e = 0; e < f.edges.size(); ++e) {
      const Edge& ed = f.edges[e];
      const std::string at = "edge " + std::to_string(e) + ": ";
      if (ed.location[0] >= ed.location[1] || ed.location[1] >= nl) return at + "bad locations";
      if (uint64_t(ed.first_face) + ed.face_count > f.edge_faces.size()) return at + "faces out of range";
      for (uint32_t i = 0; i < ed.face_count; ++i)
        if (f.edge_faces[ed.first_face + i] >= f.triangles.size()) return at + "face out of range";
      if ((ed.face_count == 1) != bool(ed.flags & kEdgeBoundary)) return at + "boundary flag wrong";
      if ((ed.face_count >= 3) != bool(ed.flags & kEdgeNonManifold)) return at + "non-manifold flag wrong";
      if (ed.face_count == 0 && !(ed.flags & kEdgeDrawn)) return at + "no faces and not drawn";
      boundary += ed.face_count == 1;
      nonmanifold += ed.face_count >= 3;
    }
    if (boundary != f.boundary || nonmanifold != f.nonmanifold) return "edge counts wrong";
  }
  if ((f.computed & kNeedFaceNormals) && f.face_normals.size() != f.triangles.size()) return "face normals missing";
  if ((f.computed & kNeedScreen) && f.screen.size() != nv) return "screen positions missing";
  for (const auto& p : f.screen)
    for (float c : p)
      if (!std::isfinite(c)) return "screen position not finite";
  return {};
}

}  // namespace restyle::scene
