// The Frame's plain parts: needs, clearing, and the structure check.
#include <algorithm>
#include <cmath>
#include <string>

#include "scene/frame.h"

namespace restyle::scene {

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
  build_stamp = 0;
  topology_stamp = 0;
  content_signature = 0;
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
