#include "scene/gpu.h"

#include <cmath>
#include <cstring>

namespace restyle::scene {

void buildGpuBuffers(const Stream& s, const Frame& f, GpuBuffers& out) {
  out.vertices.resize(f.vertices.size());
  // A vertex's fallback normal: the smooth (else face) normal of the first
  // triangle corner that uses it.
  std::vector<uint32_t>& corner = out.scratch_corner;
  corner.assign(f.vertices.size(), kNone);
  for (size_t t = 0; t < f.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (corner[f.triangles[t].v[k]] == kNone) corner[f.triangles[t].v[k]] = uint32_t(3 * t + k);
  std::vector<uint32_t>& object_of_batch = out.scratch_object_of_batch;
  object_of_batch.assign(s.batches.size(), 0);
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
  constexpr uint32_t kGlFlat = 0x1D00;
  for (const Triangle& t : f.triangles) {
    if (t.flags & kTriangleDegenerate) continue;
    const Batch& b = s.batches[f.vertices[t.v[0]].batch];
    if (s.states[b.state].shade_model == kGlFlat)
      out.triangles.insert(out.triangles.end(), {t.v[2], t.v[0], t.v[1]});
    else
      out.triangles.insert(out.triangles.end(), t.v.begin(), t.v.end());
  }
  out.edges.clear();
  if (f.computed & kNeedEdges) {
    // An end vertex per location: the first vertex at it.
    std::vector<uint32_t>& vertex_at = out.scratch_vertex_at;
    vertex_at.assign(f.locations.size(), kNone);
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
    const uint64_t id = f.objects.empty() ? 0 : f.objects[object_of_batch[b]].id;
    g.info = {bt.state, object_of_batch[b], uint32_t(bt.primitive), uint32_t(id ^ (id >> 32))};
  }
  out.states.resize(s.states.size());
  for (size_t i = 0; i < s.states.size(); ++i) out.states[i] = gpuStateOf(s.states[i]);
}

gpu::RsState gpuStateOf(const RenderState& r) {
  // GL enum values, as RenderState keeps them.
  constexpr uint32_t kCw = 0x0900, kFront = 0x0404, kBack = 0x0405, kFrontAndBack = 0x0408;
  constexpr uint32_t kAmbient = 0x1200, kDiffuse = 0x1201, kSpecular = 0x1202, kEmission = 0x1600,
                     kAmbientAndDiffuse = 0x1602, kFlat = 0x1D00;
  auto v4 = [](const std::array<float, 4>& a) { return gpu::vec4{a[0], a[1], a[2], a[3]}; };
  gpu::RsState g{};
  g.flags.x = r.enables & (kEnableLighting | kEnableColorMaterial | kEnableCullFace | kEnableDepthTest | kEnableBlend);
  g.flags.y = r.light_enables & 0xffu;
  uint32_t z = 0;
  if (r.shade_model == kFlat) z |= RS_STATE_FLAT;
  if (r.light_model_two_side) z |= RS_STATE_TWO_SIDE;
  if (r.light_model_local_viewer) z |= RS_STATE_LOCAL_VIEWER;
  if (r.front_face == kCw) z |= RS_STATE_FRONT_CW;
  if (r.cull_face_mode == kFront || r.cull_face_mode == kFrontAndBack) z |= RS_STATE_CULL_FRONT;
  if (r.cull_face_mode == kBack || r.cull_face_mode == kFrontAndBack) z |= RS_STATE_CULL_BACK;
  g.flags.z = z;
  if (r.enables & kEnableColorMaterial) {
    uint32_t cm = 0;
    switch (r.color_material_mode) {
      case kAmbient: cm = RS_CM_AMBIENT; break;
      case kDiffuse: cm = RS_CM_DIFFUSE; break;
      case kSpecular: cm = RS_CM_SPECULAR; break;
      case kEmission: cm = RS_CM_EMISSION; break;
      case kAmbientAndDiffuse: cm = RS_CM_AMBIENT | RS_CM_DIFFUSE; break;
      default: break;
    }
    if (r.color_material_face == kFront || r.color_material_face == kFrontAndBack) cm |= RS_CM_FRONT;
    if (r.color_material_face == kBack || r.color_material_face == kFrontAndBack) cm |= RS_CM_BACK;
    g.color_material.x = cm;
  }
  g.light_model_ambient = v4(r.light_model_ambient);
  g.sizes = {r.line_width, r.point_size, 0, 0};
  for (int side = 0; side < 2; ++side) {
    const MaterialState& m = r.material[side];
    g.material[side] = {v4(m.ambient), v4(m.diffuse), v4(m.specular), v4(m.emission), {m.shininess, 0, 0, 0}};
  }
  for (int i = 0; i < 8; ++i) {
    const LightState& l = r.lights[i];
    gpu::RsLight& o = g.lights[i];
    o.ambient = v4(l.ambient);
    o.diffuse = v4(l.diffuse);
    o.specular = v4(l.specular);
    o.position = v4(l.position);
    const bool spot = l.spot_cutoff != 180.0f;
    o.spot = {l.spot_direction[0], l.spot_direction[1], l.spot_direction[2],
              spot ? std::cos(l.spot_cutoff * 3.14159265358979f / 180.0f) : -2.0f};
    o.attenuation = {l.constant_attenuation, l.linear_attenuation, l.quadratic_attenuation, l.spot_exponent};
  }
  return g;
}

}  // namespace restyle::scene
