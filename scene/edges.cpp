// Edges from location triples, by bucketing each half-edge (and segment)
// under its smaller location: no hash table, and buckets are as small as
// vertex degrees. Shared by the object-space meshes and the frame's
// cross-object part.
#include <algorithm>

#include "scene/build_internal.h"

namespace restyle::scene {

void EdgeSet::clear() {
  edges.clear();
  edge_faces.clear();
  triangle_edges.clear();
  segment_edges.clear();
  same_direction.clear();
  boundary = nonmanifold = 0;
}

size_t EdgeSet::bytes() const {
  return edges.size() * sizeof(Edge) + edge_faces.size() * 4 + triangle_edges.size() * 12 + segment_edges.size() * 4 +
         same_direction.size();
}

namespace {

// A half-edge, as 64 bits: its larger location (high word) and a
// reference (4 * triangle + corner, or kSegment | segment) shifted left by
// one over its direction bit (1 when it runs from the larger location to
// the smaller). Sorting them keeps triangles in order, then segments.
constexpr uint32_t kSegment = 0x40000000u;

}  // namespace

void countEdges(const U3* tri, size_t nt, const U2* seg, size_t ns, size_t nl, EdgeWork& w) {
  std::vector<uint32_t>& bucket = w.bucket;
  bucket.assign(nl + 2, 0);
  // Counts, shifted by two so that the scatter below leaves bucket[l + 1]
  // at the start of bucket l.
  uint32_t* count = bucket.data() + 2;
  for (size_t t = 0; t < nt; ++t) {
    const U3& l = tri[t];
    if (l[0] == l[1] || l[1] == l[2] || l[0] == l[2]) continue;
    count[std::min(l[0], l[1])]++;
    count[std::min(l[1], l[2])]++;
    count[std::min(l[2], l[0])]++;
  }
  for (size_t i = 0; i < ns; ++i)
    if (seg[i][0] != seg[i][1]) count[std::min(seg[i][0], seg[i][1])]++;
}

void buildEdges(const U3* tri, size_t nt, const U2* seg, size_t ns, size_t nl, EdgeSet& out, EdgeWork& w,
                bool counted) {
  // (triangle_edges, segment_edges and edge_faces keep their sizes: they
  // are written over in full, without first being filled with defaults.)
  out.edges.clear();
  out.same_direction.clear();
  out.boundary = out.nonmanifold = 0;
  if (!counted) countEdges(tri, nt, seg, ns, nl, w);
  std::vector<uint32_t>& bucket = w.bucket;
  out.triangle_edges.resize(nt);
  U3* tri_edge = out.triangle_edges.data();
  out.segment_edges.resize(ns);
  for (size_t l = 1; l <= nl; ++l) bucket[l + 1] += bucket[l];
  std::vector<uint64_t>& half = w.half;
  half.resize(bucket[nl + 1]);
  {
    uint64_t* h = half.data();
    uint32_t* fill = bucket.data() + 1;
    auto put = [&](uint32_t a, uint32_t b, uint32_t ref) {
      const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
      h[fill[lo]++] = uint64_t(hi) << 32 | (ref << 1) | uint32_t(a > b);
    };
    for (size_t t = 0; t < nt; ++t) {
      const uint32_t a = tri[t][0], b = tri[t][1], c = tri[t][2];
      if (a == b || b == c || a == c) {
        tri_edge[t] = {kNone, kNone, kNone};
        continue;
      }
      const uint32_t r = uint32_t(t) << 2;
      put(a, b, r);
      put(b, c, r | 1);
      put(c, a, r | 2);
    }
    for (size_t i = 0; i < ns; ++i) {
      const uint32_t a = seg[i][0], b = seg[i][1];
      if (a == b) {
        out.segment_edges[i] = kNone;
        continue;
      }
      const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
      h[fill[lo]++] = uint64_t(hi) << 32 | ((kSegment | uint32_t(i)) << 1) | uint32_t(a > b);
    }
    // Now bucket[l] is where bucket l starts and bucket[l + 1] where it ends.
  }
  out.edges.reserve(half.size() / 2 + 1);
  out.same_direction.reserve(half.size() / 2 + 1);
  out.edge_faces.resize(3 * nt);  // at most; trimmed at the end
  uint32_t* edge_faces = out.edge_faces.data();
  uint32_t faces = 0;
  // One bucket's edges: their larger location, face count, first face's
  // direction, whether the second runs the same way, and drawn.
  std::vector<EdgeWork::Local>& local = w.local;
  std::vector<uint32_t>& slot = w.slot;  // local edge of each half-edge of the bucket
  for (size_t l = 0; l < nl; ++l) {
    const uint32_t first = bucket[l], last = bucket[l + 1];
    if (first == last) continue;
    const uint32_t n = last - first;
    const bool sorted = n > 32;  // a fan's centre: sort instead of scanning
    if (sorted) std::sort(half.begin() + first, half.begin() + last);
    if (local.size() < n) local.resize(n), slot.resize(n);
    const uint32_t base = uint32_t(out.edges.size());
    uint32_t m = 0;
    bool crowded = false;  // an edge with three faces or more: faces laid out in a second pass
    for (uint32_t i = 0; i < n; ++i) {
      const uint64_t h = half[first + i];
      const uint32_t hi = uint32_t(h >> 32);
      uint32_t j;
      if (sorted) {
        j = m > 0 && local[m - 1].hi == hi ? m - 1 : m;
      } else {
        j = 0;
        while (j < m && local[j].hi != hi) ++j;
      }
      EdgeWork::Local& e = local[j];
      if (j == m) {
        e.hi = hi;
        e.count = 0;
        e.dir0 = e.same = e.drawn = 0;
        ++m;
      }
      slot[i] = j;
      const uint32_t code = uint32_t(h), ref = code >> 1;
      if (ref & kSegment) {
        out.segment_edges[ref & ~kSegment] = base + j;
        e.drawn = 1;
        continue;
      }
      const uint32_t t = ref >> 2;
      tri_edge[t][ref & 3] = base + j;
      // The first face's direction is kept until the second comes.
      if (e.count == 0) {
        e.dir0 = uint8_t(code & 1);
        e.face[0] = t;
      } else if (e.count == 1) {
        e.same = uint8_t(e.dir0 == (code & 1));
        e.face[1] = t;
      } else {
        crowded = true;
      }
      e.count++;
    }
    // The bucket's edges take consecutive runs of edge_faces, faces in
    // half-edge order (ascending triangles).
    for (uint32_t j = 0; j < m; ++j) {
      EdgeWork::Local& e = local[j];
      Edge ed;
      ed.location = {uint32_t(l), e.hi};
      ed.face_count = e.count;
      ed.first_face = faces;
      ed.flags = e.drawn ? uint32_t(kEdgeDrawn) : 0u;
      if (e.count == 1) { ed.flags |= kEdgeBoundary; out.boundary++; }
      if (e.count >= 3) { ed.flags |= kEdgeNonManifold; out.nonmanifold++; }
      out.edges.push_back(ed);
      out.same_direction.push_back(e.count >= 2 ? e.same : 0);
      if (!crowded) {
        if (e.count > 0) edge_faces[faces] = e.face[0];
        if (e.count > 1) edge_faces[faces + 1] = e.face[1];
      }
      e.face[0] = faces;  // from here: where its next face goes (crowded buckets)
      faces += e.count;
    }
    if (crowded)
      for (uint32_t i = 0; i < n; ++i) {
        const uint32_t ref = uint32_t(half[first + i]) >> 1;
        if (ref & kSegment) continue;
        edge_faces[local[slot[i]].face[0]++] = ref >> 2;
      }
  }
  out.edge_faces.resize(faces);
}

}  // namespace restyle::scene
