// Internal to scene/'s Frame builder (build.cpp, objects.cpp, edges.cpp,
// view.cpp, cache.cpp): the cached object-space mesh, reusable working
// memory and the steps shared between files. Not part of the Frame's API.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "scene/build_hooks.h"
#include "scene/frame.h"
#include "scene/weld.h"

namespace restyle::scene {

using D3 = std::array<double, 3>;
using U3 = std::array<uint32_t, 3>;
using U2 = std::array<uint32_t, 2>;

inline D3 sub(const D3& a, const D3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline D3 cross(const D3& a, const D3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double length(const D3& a) { return std::sqrt(dot(a, a)); }
inline D3 normalized(const D3& a) {
  const double l = length(a);
  if (!(l > 0) || !std::isfinite(l)) return {0, 0, 0};
  return {a[0] / l, a[1] / l, a[2] / l};
}
inline std::array<float, 3> toFloat(const D3& a) { return {float(a[0]), float(a[1]), float(a[2])}; }
inline D3 toDouble(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// Upper 3x3 of a column-major 4x4: m(r, c) = a[c * 4 + r].
struct M3 {
  double m[3][3];
  D3 apply(const D3& v) const {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
  }
};
M3 upper(const std::array<float, 16>& a);
M3 cofactor(const M3& a);
double determinant(const M3& a);
// A lower bound on the smallest singular value of m (how much it can
// shrink a distance), from the eigenvalues of m^T m.
double smallestStretch(const M3& m);

inline std::array<double, 4> mul4(const std::array<float, 16>& a, const std::array<double, 4>& v) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row)
    r[row] = a[row] * v[0] + a[4 + row] * v[1] + a[8 + row] * v[2] + a[12 + row] * v[3];
  return r;
}
inline bool isOrthographic(const std::array<float, 16>& p) { return p[3] == 0 && p[7] == 0 && p[11] == 0; }

// Open-addressing map from a 64-bit key to a 32-bit value, reused across calls.
class KeyMap {
 public:
  // Starts at a fraction of `expected` and grows: tables far larger than the
  // caches cost a miss per probe.
  void reset(size_t expected);
  // Returns the value for key, inserting `value` when absent (inserted = true).
  uint32_t findOrInsert(uint64_t key, uint32_t value, bool& inserted) {
    if (key == kEmptyKey) key = kEmptyKey - 1;  // the one key that cannot be stored: folded
    if ((used_ + 1) * 2 > slots_.size()) grow();
    const size_t mask = slots_.size() - 1;
    for (size_t at = mix64(key) & mask;; at = (at + 1) & mask) {
      Slot& s = slots_[at];
      if (s.key == key) { inserted = false; return s.value; }
      if (s.key == kEmptyKey) {
        s = {key, value};
        ++used_;
        inserted = true;
        return value;
      }
    }
  }

 private:
  static constexpr uint64_t kEmptyKey = ~uint64_t(0);
  struct Slot {
    uint64_t key;
    uint32_t value;
  };
  void grow();
  std::vector<Slot> slots_, spare_;
  size_t used_ = 0;
};

// Edges of a mesh given as location triples (and pairs for segments): one
// per unordered pair of distinct locations, numbered by their smaller
// location and then in the order their first half-edge comes (triangles in
// order, then segments), each with its faces (ascending) and flags
// (boundary, non-manifold, drawn).
struct EdgeSet {
  std::vector<Edge> edges;
  std::vector<uint32_t> edge_faces;
  std::vector<U3> triangle_edges;        // kNone for triangles with repeated locations
  std::vector<uint32_t> segment_edges;   // kNone for segments with both ends at one location
  std::vector<uint8_t> same_direction;   // 1 when an edge's first two faces run it the same way
  uint64_t boundary = 0, nonmanifold = 0;
  void clear();
  size_t bytes() const;
};
// Working memory of buildEdges (owned by the caller, so that a thread
// started for one frame leaves nothing behind).
struct EdgeWork {
  std::vector<uint32_t> bucket;
  std::vector<uint64_t> half;
  struct Local {
    uint32_t hi, count, face[2];  // its first two faces
    uint8_t dir0, same, drawn;
  };
  std::vector<Local> local;
  std::vector<uint32_t> slot;
  std::vector<U2> segments;
  std::vector<U3> triangles;
};
// Locations must be < location_count; fewer than 2^28 triangles and 2^30 segments.
// counted: work.bucket already holds countEdges' counts for this input.
void buildEdges(const U3* triangles, size_t triangle_count, const U2* segments, size_t segment_count,
                size_t location_count, EdgeSet& out, EdgeWork& work, bool counted = false);
// buildEdges' first pass: half-edges per smaller location, into work.bucket
// (from its third entry).
void countEdges(const U3* triangles, size_t triangle_count, const U2* segments, size_t segment_count,
                size_t location_count, EdgeWork& work);

struct ObjectRange {
  uint32_t first_batch, batch_count, transform;
};

// The cached object-space mesh of one range of batches.
struct FrameCache::Mesh {
  uint64_t fingerprint = 0;  // objectFingerprint, when has_fingerprint
  bool has_fingerprint = false;
  // Locations in object space (x/w, y/w, z/w), welded in object space with
  // `tolerance`; no two are closer than `separation` (infinite with fewer
  // than two).
  std::vector<D3> positions;
  double tolerance = 0, separation = 0;
  double largest = 0;  // the largest |coordinate| of the positions
  // Vertices: a location and the Stream vertex holding the attribute values
  // (batch relative to the object, vertex in the batch), and a hash of those.
  // plain: no batch has attributes; vertex v is location v, and
  // vertex_location and vertex_attributes are left empty (vertex_source too
  // when the object is one batch).
  bool plain = false;
  uint32_t vertex_count = 0;
  std::vector<uint32_t> vertex_location;
  std::vector<U2> vertex_source;
  std::vector<uint64_t> vertex_attributes;
  // Primitives, in local vertices, and the triangles' local locations
  // (triangle_locations is empty when plain: then they are the vertices).
  std::vector<U3> triangles;
  std::vector<U3> triangle_locations;
  std::vector<U2> segments;
  std::vector<uint32_t> points;
  uint64_t dropped = 0, degenerate = 0;
  // Edges in local locations and triangles, once asked for.
  bool has_edges = false;
  EdgeSet topology;

  uint32_t vertexLocation(uint32_t v) const { return plain ? v : vertex_location[v]; }
  uint32_t vertexBatch(uint32_t v) const { return vertex_source.empty() ? 0 : vertex_source[v][0]; }
  const U3* triangleLocations() const { return plain ? triangles.data() : triangle_locations.data(); }
  void clear();
  size_t bytes() const;
};

// The fingerprint of batches [first, first + count) that object ids come
// from: their vertex data, indices, counts, primitives and attribute sets;
// for batches captured after a vertex stage, their source (the draw and
// the hash of its input data) in place of their eye-space vertices.
uint64_t objectFingerprint(const Stream& s, const ObjectRange& o);
// The same content hashed faster, for the cache's keys (large ones in two
// halves on two threads; the same value either way).
uint64_t objectContentKey(const Stream& s, const ObjectRange& o);

// Builds the object-space mesh (locations, vertices, primitives). Given a
// helper's edge work and a thread, a large mesh's edges are built on that
// thread from when its locations are known: the caller joins it, then sets
// has_edges. (location_of, in the calling thread's scratch, must not change
// until then: the caller builds no other mesh meanwhile.)
void buildObjectMesh(const Stream& s, const ObjectRange& o, const BuildOptions& opt, FrameCache::Mesh& m,
                     EdgeWork* helper = nullptr, std::thread* edges = nullptr);

// Joins a thread when it goes out of scope.
struct JoinGuard {
  std::thread& t;
  ~JoinGuard() {
    if (t.joinable()) t.join();
  }
};
// Whether no two locations of m are within d of each other: true at once
// when its separation shows it, else checked (on a grid; the proof raises
// m.separation for next time).
bool proveSeparation(FrameCache::Mesh& m, double d);
// Adds the edges to a mesh built without them.
void buildObjectEdges(FrameCache::Mesh& m, EdgeWork& work);

// Per range, from the eye-space pass.
struct RangeEye {
  double lo[3], hi[3];
  double rounding;  // a bound on the rounding error of its eye-space coordinates
  bool all_finite;  // every location finite and representable in eye space
  bool affine;      // the modelview's last row is 0 0 0 1
  uint32_t group;   // ranges of one projection and viewport share a group
  bool one_to_one;  // welds with nothing: its locations map one to one
};

// Working memory of one frame, kept from one build to the next: in the
// FrameCache (so that the next frame built into the same Frame can keep
// what did not change) or per thread when there is no cache.
struct FrameWork {
  // The frame these arrays describe, when buildFrame may reuse them.
  const Frame* frame = nullptr;
  uint64_t stamp = 0;
  uint64_t frame_signature = 0;   // everything the frame was built from
  uint64_t layout_signature = 0;  // what its topology was built from (0: not reusable)
  std::vector<ObjectRange> ranges;
  std::vector<uint64_t> keys;
  std::vector<uint32_t> range_loc_base, range_vert_base, range_tri_base, range_edge_base, object_of_range;
  std::vector<D3> eye;                  // per location, eye space, double precision
  std::vector<U3> triangle_locations;   // per triangle
  std::vector<uint8_t> same_direction;  // per edge
  std::vector<D3> face_normals;         // per triangle, double precision
  std::vector<int8_t> facing;           // per triangle: +1 towards the eye, -1 away, 0 edge-on (or not
                                        // computed), kNoNormal: degenerate or zero-area
  std::vector<uint32_t> vertex_index;   // per vertex: its vertex in its batch (for attributes)
  // buildFrame's per-range and per-batch scratch, kept so that a steady
  // frame allocates nothing.
  std::vector<std::shared_ptr<const FrameCache::Mesh>> held;
  std::vector<FrameCache::Mesh*> mesh;
  std::vector<uint8_t> hit;
  std::vector<RangeEye> re;
  std::vector<M3> normal_matrix;
  std::vector<uint32_t> off, group_first, all, seg_base, voff, range_of_batch, welded_edge;
  std::vector<D3> near_a, near_b;  // locationsApart's candidates
  std::vector<uint64_t> object_fp;
  std::vector<std::pair<uint64_t, uint32_t>> object_order;
};

struct FrameCache::Work : FrameWork {};

// Scratch memory, one per thread, reused from frame to frame.
struct Scratch {
  GridWelder welder;
  KeyMap map, map2;
  std::vector<uint32_t> u32a, u32b, u32c;
  std::vector<D3> d3;
  std::vector<U3> u3;
  std::vector<U2> u2;
  std::vector<std::unique_ptr<FrameCache::Mesh>> meshes;  // uncached builds' meshes, by range
  FrameWork work;                                        // uncached builds' frame work
  EdgeSet edges;
  EdgeWork edge_work[2];  // [0] this thread's, [1] a helper thread's
};
Scratch& scratch();

// Runs fn(begin, end) over [0, n) in two halves on two threads when n is at
// least `grain` (and the machine has two cores), else in one call.
template <class F>
void parallelHalves(size_t n, size_t grain, F&& fn) {
  static const bool two = std::thread::hardware_concurrency() > 1;
  if (n < grain || !two) {
    fn(size_t(0), n);
    return;
  }
  const size_t mid = n / 2;
  std::thread t;
  try {
    t = std::thread([&] { fn(mid, n); });
  } catch (...) {  // no thread to be had: all here
    fn(size_t(0), n);
    return;
  }
  fn(size_t(0), mid);
  t.join();
}


// Empties the frame but its step times, keeping the sizes of the arrays
// the steps rewrite in full (assemble.cpp).
void resetFrame(Frame& f, uint32_t needs);
// The frame's edges from the ranges' meshes and the welded ranges' own
// (assemble.cpp). may_take: a lone range's mesh may give up its arrays.
void assembleEdges(Frame& f, FrameWork& w, Scratch& sc, const std::vector<ObjectRange>& ranges,
                   const std::vector<FrameCache::Mesh*>& mesh, const std::vector<RangeEye>& re,
                   const std::vector<uint32_t>& loc_base, const std::vector<uint32_t>& tri_base,
                   const std::vector<uint32_t>& seg_base, size_t nloc, bool all_one_to_one, bool may_take);

constexpr int8_t kNoNormal = 2;

// The view-dependent steps (view.cpp), over the whole frame; they read the
// ranges, triangle spans, eye positions and triangle locations of the work.
void computeFaceNormals(Frame& f, FrameWork& w, const Stream& s, bool want_facing, bool threads);
void computeEdgeFlags(Frame& f, FrameWork& w, bool want_silhouettes, bool want_creases, double crease_degrees);
void computeSmoothNormals(Frame& f, FrameWork& w, double crease_degrees);
void computeScreen(Frame& f, const Stream& s);



}  // namespace restyle::scene
