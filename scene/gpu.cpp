#include "scene/gpu.h"

#include <cstring>

namespace restyle::scene {

void buildGpuBuffers(const Stream& s, const Frame& f, GpuBuffers& out) {
  out.vertices.resize(f.vertices.size());
  // A vertex's fallback normal: the smooth (else face) normal of the first
  // triangle corner that uses it.
  std::vector<uint32_t> corner(f.vertices.size(), kNone);
  for (size_t t = 0; t < f.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (corner[f.triangles[t].v[k]] == kNone) corner[f.triangles[t].v[k]] = uint32_t(3 * t + k);
  std::vector<uint32_t> object_of_batch(s.batches.size(), 0);
  for (uint32_t o = 0; o < f.objects.size(); ++o)
    for (uint32_t b = 0; b < f.objects[o].batch_count; ++b) object_of_batch[f.objects[o].first_batch + b] = o;
  for (size_t v = 0; v < f.vertices.size(); ++v) {
    const Vertex& x = f.vertices[v];
    gpu::RsVertex& g = out.vertices[v];
    const auto& p = f.locations[x.location];
    g.position = {p[0], p[1], p[2], 1};
    std::array<float, 3> n{0, 0, 0};
    float given = 0;
    if (x.normal != kNone) {
      n = f.normals[x.normal];
      given = 1;
    } else if (corner[v] != kNone && !f.corner_normals.empty()) {
      n = f.corner_normals[corner[v]];
    } else if (corner[v] != kNone && !f.face_normals.empty()) {
      n = f.face_normals[corner[v] / 3];
    }
    g.normal = {n[0], n[1], n[2], given};
    const auto c = x.color != kNone ? f.colors[x.color] : std::array<float, 4>{1, 1, 1, 1};
    g.color = {c[0], c[1], c[2], c[3]};
    const auto t = x.texcoord != kNone ? f.texcoords[x.texcoord] : std::array<float, 4>{0, 0, 0, 1};
    g.texcoord = {t[0], t[1], t[2], t[3]};
    g.info = {x.batch, object_of_batch[x.batch], x.location, 0};
  }
  out.triangles.clear();
  for (const Triangle& t : f.triangles)
    if (!(t.flags & kTriangleDegenerate)) out.triangles.insert(out.triangles.end(), t.v.begin(), t.v.end());
  out.edges.clear();
  if (f.computed & kNeedEdges) {
    // An end vertex per location: the first vertex at it.
    std::vector<uint32_t> vertex_at(f.locations.size(), kNone);
    for (size_t v = 0; v < f.vertices.size(); ++v)
      if (vertex_at[f.vertices[v].location] == kNone) vertex_at[f.vertices[v].location] = uint32_t(v);
    out.edges.resize(f.edges.size());
    for (size_t e = 0; e < f.edges.size(); ++e) {
      const Edge& ed = f.edges[e];
      gpu::RsEdge& g = out.edges[e];
      g = {};
      uint32_t flags = ed.flags;
      const uint32_t f0 = ed.face_count ? f.edge_faces[ed.first_face] : kNone;
      if (!f.face_normals.empty() && f0 != kNone) {
        const auto& n0 = f.face_normals[f0];
        g.n0 = {n0[0], n0[1], n0[2], 0};
        if (ed.face_count == 2) {
          const uint32_t f1 = f.edge_faces[ed.first_face + 1];
          // Orient the second normal as a consistent winding would.
          auto direction = [&](uint32_t t) {
            for (int k = 0; k < 3; ++k) {
              const uint32_t a = f.vertices[f.triangles[t].v[k]].location;
              const uint32_t b = f.vertices[f.triangles[t].v[(k + 1) % 3]].location;
              if (a == ed.location[0] && b == ed.location[1]) return 1;
              if (a == ed.location[1] && b == ed.location[0]) return -1;
            }
            return 0;
          };
          const float sign = direction(f0) == direction(f1) ? -1.0f : 1.0f;
          const auto& n1 = f.face_normals[f1];
          g.n1 = {sign * n1[0], sign * n1[1], sign * n1[2], 0};
          flags |= RS_EDGE_TWO_FACES;
        }
      }
      g.info = {vertex_at[ed.location[0]], vertex_at[ed.location[1]], f0, flags};
    }
  }
  out.lines.clear();
  for (const Segment& sg : f.segments) out.lines.insert(out.lines.end(), sg.v.begin(), sg.v.end());
  out.points.assign(f.points.begin(), f.points.end());
  out.batches.resize(s.batches.size());
  for (size_t b = 0; b < s.batches.size(); ++b) {
    const Batch& bt = s.batches[b];
    const Transform& t = s.transforms[bt.transform];
    gpu::RsBatch& g = out.batches[b];
    std::memcpy(g.modelview.m, t.modelview.data(), sizeof g.modelview.m);
    std::memcpy(g.projection.m, t.projection.data(), sizeof g.projection.m);
    g.viewport = {float(t.viewport[0]), float(t.viewport[1]), float(t.viewport[2]), float(t.viewport[3])};
    g.depth_range = {t.depth_range[0], t.depth_range[1], 0, 0};
    g.info = {bt.state, object_of_batch[b], uint32_t(bt.primitive), 0};
  }
}

}  // namespace restyle::scene
