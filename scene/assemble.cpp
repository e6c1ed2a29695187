// Assembling a Frame from the ranges' meshes (build.cpp's helpers): the
// frame's arrays kept in place between builds, and its edges put together
// from the one-to-one ranges' meshes and the welded ranges' own.
#include <algorithm>

#include "scene/build_internal.h"

namespace restyle::scene {

// Empties the frame but its step times, keeping the sizes of the arrays
// the steps rewrite in full where they can (the locations, vertices,
// triangles, edges, edge_faces, face normals and screen positions), so that
// a frame built again into the same Frame writes over them without first
// filling them with defaults. Those a step will not compute are emptied.
void resetFrame(Frame& f, uint32_t needs) {
  std::vector<Vertex> vertices;
  std::vector<std::array<float, 3>> locations, face_normals;
  std::vector<Triangle> triangles;
  std::vector<Edge> edges;
  std::vector<uint32_t> edge_faces;
  std::vector<std::array<float, 4>> screen;
  std::vector<StepTime> times;
  vertices.swap(f.vertices);
  locations.swap(f.locations);
  triangles.swap(f.triangles);
  times.swap(f.times);
  if (needs & kNeedEdges) edges.swap(f.edges), edge_faces.swap(f.edge_faces);
  if (needs & kNeedFaceNormals) face_normals.swap(f.face_normals);
  if (needs & kNeedScreen) screen.swap(f.screen);
  f.clear();
  f.vertices.swap(vertices);
  f.locations.swap(locations);
  f.triangles.swap(triangles);
  f.times.swap(times);
  f.edges.swap(edges);
  f.edge_faces.swap(edge_faces);
  f.face_normals.swap(face_normals);
  f.screen.swap(screen);
}

// The frame's edges: the one-to-one ranges' from their meshes, renumbered,
// the welded ranges' built here. Edges are numbered by their smaller
// location, so a one-to-one range's edges are one run, between the welded
// edges below its locations and those above.
void assembleEdges(Frame& f, FrameWork& w, Scratch& sc, const std::vector<ObjectRange>& ranges,
                   const std::vector<FrameCache::Mesh*>& mesh, const std::vector<RangeEye>& re,
                   const std::vector<uint32_t>& loc_base, const std::vector<uint32_t>& tri_base,
                   const std::vector<uint32_t>& seg_base, size_t nloc, bool all_one_to_one, bool may_take) {
  const size_t nr = ranges.size();
  std::vector<uint8_t>& same = w.same_direction;
  if (all_one_to_one && nr == 1 && may_take) {
    // One range, its mesh built for this frame only: take its arrays (the
    // mesh gets the frame's old ones, to be rebuilt next time).
    EdgeSet& te = mesh[0]->topology;
    f.edges.swap(te.edges);
    f.edge_faces.swap(te.edge_faces);
    same.swap(te.same_direction);
    for (size_t t = 0; t < te.triangle_edges.size(); ++t) f.triangles[t].edge = te.triangle_edges[t];
    for (size_t k = 0; k < te.segment_edges.size(); ++k) f.segments[k].edge = te.segment_edges[k];
    f.boundary = te.boundary;
    f.nonmanifold = te.nonmanifold;
    mesh[0]->has_edges = false;
    return;
  }
  EdgeSet& welded = sc.edges;
  welded.clear();
  std::vector<uint32_t>& welded_tri = sc.u32a;  // frame triangle of each welded triangle
  welded_tri.clear();
  std::vector<uint32_t> welded_seg;  // frame segment of each welded segment
  if (!all_one_to_one) {
    std::vector<U3>& wt = sc.u3;
    wt.clear();
    std::vector<U2>& ws = sc.u2;
    ws.clear();
    for (size_t i = 0; i < nr; ++i) {
      if (re[i].one_to_one) continue;
      for (uint32_t t = tri_base[i]; t < tri_base[i + 1]; ++t) {
        welded_tri.push_back(t);
        wt.push_back(w.triangle_locations[t]);
      }
      for (uint32_t k = seg_base[i]; k < seg_base[i + 1]; ++k) {
        welded_seg.push_back(k);
        ws.push_back({f.vertices[f.segments[k].v[0]].location, f.vertices[f.segments[k].v[1]].location});
      }
    }
    buildEdges(wt.data(), wt.size(), ws.data(), ws.size(), nloc, welded, sc.edge_work[0]);
  }
  size_t total_edges = welded.edges.size(), total_faces = welded.edge_faces.size();
  for (size_t i = 0; i < nr; ++i)
    if (re[i].one_to_one) {
      total_edges += mesh[i]->topology.edges.size();
      total_faces += mesh[i]->topology.edge_faces.size();
    }
  f.edges.resize(total_edges);
  f.edge_faces.resize(total_faces);
  same.resize(total_edges);
  std::vector<uint32_t>& welded_edge = w.welded_edge;
  welded_edge.assign(welded.edges.size(), kNone);  // frame edge of each welded edge
  size_t ne = 0, nf = 0, next = 0;
  auto emitWelded = [&](uint64_t below) {
    for (; next < welded.edges.size() && welded.edges[next].location[0] < below; ++next) {
      Edge e = welded.edges[next];
      for (uint32_t k = 0; k < e.face_count; ++k) f.edge_faces[nf + k] = welded_tri[welded.edge_faces[e.first_face + k]];
      e.first_face = uint32_t(nf);
      nf += e.face_count;
      welded_edge[next] = uint32_t(ne);
      same[ne] = welded.same_direction[next];
      f.edges[ne++] = e;
    }
  };
  for (size_t i = 0; i < nr; ++i) {
    if (!re[i].one_to_one) continue;
    emitWelded(loc_base[i]);
    const EdgeSet& te = mesh[i]->topology;
    const uint32_t eb = uint32_t(ne), fb = uint32_t(nf), lb = loc_base[i], tb = tri_base[i];
    Edge* eout = f.edges.data() + eb;
    for (size_t e = 0; e < te.edges.size(); ++e) {
      Edge x = te.edges[e];
      x.location = {x.location[0] + lb, x.location[1] + lb};
      x.first_face += fb;
      eout[e] = x;
    }
    ne += te.edges.size();
    uint32_t* fout = f.edge_faces.data() + fb;
    for (size_t k = 0; k < te.edge_faces.size(); ++k) fout[k] = te.edge_faces[k] + tb;
    nf += te.edge_faces.size();
    std::copy(te.same_direction.begin(), te.same_direction.end(), same.begin() + eb);
    auto shifted = [eb](uint32_t x) { return x == kNone ? kNone : x + eb; };
    for (size_t t = 0; t < te.triangle_edges.size(); ++t) {
      const U3& x = te.triangle_edges[t];
      f.triangles[tb + t].edge = {shifted(x[0]), shifted(x[1]), shifted(x[2])};
    }
    for (size_t k = 0; k < te.segment_edges.size(); ++k) f.segments[seg_base[i] + k].edge = shifted(te.segment_edges[k]);
    f.boundary += te.boundary;
    f.nonmanifold += te.nonmanifold;
  }
  emitWelded(~uint64_t(0));
  auto mapped = [&](uint32_t x) { return x == kNone ? kNone : welded_edge[x]; };
  for (size_t k = 0; k < welded_tri.size(); ++k) {
    const U3& x = welded.triangle_edges[k];
    f.triangles[welded_tri[k]].edge = {mapped(x[0]), mapped(x[1]), mapped(x[2])};
  }
  for (size_t k = 0; k < welded_seg.size(); ++k) f.segments[welded_seg[k]].edge = mapped(welded.segment_edges[k]);
  f.boundary += welded.boundary;
  f.nonmanifold += welded.nonmanifold;
}



}  // namespace restyle::scene
