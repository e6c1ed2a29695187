#include "scene/gpu.h"

#include "scene/weld.h"

#include <atomic>
#include <cmath>
#include <cstring>

namespace restyle::scene {

namespace {

std::atomic<uint64_t> g_geometry_version{0};

// Inverse of a column-major 4x4 (m[c * 4 + r]) by cofactors, in double;
// false when it is singular, relative to the size of its entries (a modelview
// that flattens the scene, as planar shadows do): its vertices then stay in
// eye space.
bool invert4(const std::array<float, 16>& a, std::array<double, 16>& inv) {
  double m[16];
  for (int i = 0; i < 16; ++i) m[i] = a[i];
  inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] + m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
  inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] - m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
  inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] + m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
  inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] - m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
  inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] - m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
  inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] + m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
  inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] - m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
  inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] + m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
  inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
  inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] - m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
  inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] + m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
  inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] - m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
  inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] - m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
  inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
  inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
  inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
  const double det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
  // The upper 3x3 too: normals need its inverse.
  const double det3 = m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
                      m[8] * (m[1] * m[6] - m[5] * m[2]);
  double scale = 0, scale3 = 1;
  for (int c = 0; c < 4; ++c) {
    const double n = std::sqrt(m[4 * c] * m[4 * c] + m[4 * c + 1] * m[4 * c + 1] + m[4 * c + 2] * m[4 * c + 2] +
                               m[4 * c + 3] * m[4 * c + 3]);
    scale = c == 0 ? n : scale * n;
    if (c < 3) scale3 *= std::sqrt(m[4 * c] * m[4 * c] + m[4 * c + 1] * m[4 * c + 1] + m[4 * c + 2] * m[4 * c + 2]);
  }
  // Hadamard: |det| <= the product of the column lengths; far below it the
  // inverse amplifies rounding more than a float can hold.
  constexpr double kRelative = 1e-9;
  if (!(std::fabs(det) > kRelative * scale) || !(std::fabs(det3) > kRelative * scale3) || !std::isfinite(det)) return false;
  for (double& x : inv) x /= det;
  return true;
}

// m * (x, y, z, 1) for column-major m.
std::array<double, 4> apply4(const std::array<double, 16>& m, const std::array<float, 3>& p) {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row) r[row] = m[row] * p[0] + m[4 + row] * p[1] + m[8 + row] * p[2] + m[12 + row];
  return r;
}
// The transpose of the upper 3x3 of a column-major float 4x4, applied: takes
// an eye-space normal to object space (inverse of the inverse transpose).
std::array<float, 3> transposeApply(const std::array<float, 16>& m, const std::array<float, 3>& n) {
  std::array<float, 3> r{};
  for (int c = 0; c < 3; ++c)
    r[c] = float(double(m[4 * c]) * n[0] + double(m[4 * c + 1]) * n[1] + double(m[4 * c + 2]) * n[2]);
  return r;
}

uint64_t mixBits(uint64_t h, uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  return h;
}

// A fingerprint of what the geometry arrays are built from, leaving out what
// depends on the view (silhouette and front flags, which normal a vertex's
// normal index points at after the transform): equal for frames whose
// topology the builder welded again with the same result.
uint64_t topologyFingerprint(const Frame& f) {
  auto pack = [](uint32_t a, uint32_t b) { return uint64_t(a) | uint64_t(b) << 32; };
  uint64_t h = mix64(f.computed + 0x5eed);
  h = mix64(h ^ pack(uint32_t(f.vertices.size()), uint32_t(f.triangles.size())));
  h = mix64(h ^ pack(uint32_t(f.edges.size()), uint32_t(f.segments.size())));
  for (const Vertex& v : f.vertices) {
    h = mix64(h ^ pack(v.location, v.batch));
    h = mix64(h ^ pack(v.color, v.texcoord) ^ (v.normal == kNone ? 0 : 0x8000000000000000ull));
  }
  for (const Triangle& t : f.triangles) {
    h = mix64(h ^ pack(t.v[0], t.v[1]));
    h = mix64(h ^ pack(t.v[2], t.flags & kTriangleDegenerate));
  }
  constexpr uint32_t kStatic = kEdgeBoundary | kEdgeNonManifold | kEdgeDrawn;
  for (const Edge& e : f.edges) {
    h = mix64(h ^ pack(e.location[0], e.location[1]));
    h = mix64(h ^ pack(e.face_count | (e.flags & kStatic) << 24, e.first_face));
  }
  for (const Segment& sg : f.segments) h = mix64(h ^ pack(sg.v[0], sg.v[1]));
  h = hashBulk(f.edge_faces.data(), f.edge_faces.size() * 4, h);
  h = hashBulk(f.points.data(), f.points.size() * 4, h);
  h = hashBulk(f.colors.data(), f.colors.size() * 16, h);
  h = hashBulk(f.texcoords.data(), f.texcoords.size() * 16, h);
  return h;
}

}  // namespace

void buildGpuBuffers(const Stream& s, const Frame& f, GpuBuffers& out) {
  constexpr uint32_t kGlFlat = 0x1D00;
  // What the geometry depends on besides the topology: which batches are
  // flat shaded (the order of their triangles' corners) and each vertex's
  // batch transform (the object space its positions are in).
  uint64_t shading = mixBits(s.batches.size(), s.transforms.size());
  for (const Batch& b : s.batches) {
    shading = mixBits(shading, (uint64_t(b.transform) << 1) | (s.states[b.state].shade_model == kGlFlat ? 1u : 0u));
  }
  std::vector<uint32_t>& object_of_batch = out.scratch_object_of_batch;
  object_of_batch.assign(s.batches.size(), 0);
  for (uint32_t o = 0; o < f.objects.size(); ++o)
    for (uint32_t b = 0; b < f.objects[o].batch_count; ++b) object_of_batch[f.objects[o].first_batch + b] = o;

  // Per transform: object space -> eye space as the vertex buffer holds it.
  out.scratch_to_object.resize(s.transforms.size());
  out.scratch_singular.assign(s.transforms.size(), 0);
  bool any_singular = false;
  for (size_t i = 0; i < s.transforms.size(); ++i)
    if (!invert4(s.transforms[i].modelview, out.scratch_to_object[i])) {
      out.scratch_singular[i] = 1;
      any_singular = true;
    }

  // The same geometry as last time: the builder kept the topology, or it
  // welded it again from the same content into the same arrays.
  bool keep = out.keep_geometry && shading == out.built_shading && f.computed == out.built_computed &&
              !out.view_dependent && !any_singular && out.vertices.size() == f.vertices.size() &&
              out.geometry_version != 0 && f.topology_stamp != 0;
  uint64_t fingerprint = out.built_fingerprint;
  if (keep && f.topology_stamp != out.built_topology) {
    fingerprint = f.content_signature != 0 ? topologyFingerprint(f) : 0;
    keep = f.content_signature != 0 && f.content_signature == out.built_content && fingerprint == out.built_fingerprint;
  }
  out.geometry_rebuilt = !keep;
  out.built_topology = f.topology_stamp;
  if (!keep) {
    out.built_content = f.content_signature;
    out.built_fingerprint = f.content_signature != 0 ? topologyFingerprint(f) : 0;
    out.built_shading = shading;
    out.built_computed = f.computed;
    out.view_dependent = any_singular;
    out.geometry_version = ++g_geometry_version;
    auto transformOf = [&](uint32_t batch) { return s.batches[batch].transform; };
    out.vertices.resize(f.vertices.size());
    // A vertex's fallback normal: the smooth (else face) normal of the first
    // triangle corner that uses it.
    std::vector<uint32_t>& corner = out.scratch_corner;
    corner.assign(f.vertices.size(), kNone);
    for (size_t t = 0; t < f.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        if (corner[f.triangles[t].v[k]] == kNone) corner[f.triangles[t].v[k]] = uint32_t(3 * t + k);
    for (size_t v = 0; v < f.vertices.size(); ++v) {
      const Vertex& x = f.vertices[v];
      gpu::RsVertex& g = out.vertices[v];
      const uint32_t tr = transformOf(x.batch);
      const bool singular = out.scratch_singular[tr];
      const auto& p = f.locations[x.location];
      if (singular) {
        g.position = {p[0], p[1], p[2], 1};
      } else {
        const auto o = apply4(out.scratch_to_object[tr], p);
        g.position = {float(o[0]), float(o[1]), float(o[2]), float(o[3])};
      }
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
      if (!singular) n = transposeApply(s.transforms[tr].modelview, n);
      g.normal = {n[0], n[1], n[2], given};
      const auto c = x.color != kNone ? f.colors[x.color] : std::array<float, 4>{1, 1, 1, 1};
      g.color = {c[0], c[1], c[2], c[3]};
      const auto t = x.texcoord != kNone ? f.texcoords[x.texcoord] : std::array<float, 4>{0, 0, 0, 1};
      g.texcoord = {t[0], t[1], t[2], t[3]};
      g.info = {x.batch, object_of_batch[x.batch], x.location, 0};
    }
    out.triangles.clear();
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
      // A face's normal in the object space of its batch.
      auto objectNormal = [&](uint32_t t, float sign, uint32_t& batch) {
        batch = f.vertices[f.triangles[t].v[0]].batch;
        const uint32_t tr = transformOf(batch);
        std::array<float, 3> n = f.face_normals[t];
        n = {sign * n[0], sign * n[1], sign * n[2]};
        if (!out.scratch_singular[tr]) n = transposeApply(s.transforms[tr].modelview, n);
        return gpu::vec4{n[0], n[1], n[2], 0};
      };
      for (size_t e = 0; e < f.edges.size(); ++e) {
        const Edge& ed = f.edges[e];
        gpu::RsEdge& g = out.edges[e];
        g = {};
        uint32_t flags = ed.flags;
        const uint32_t f0 = ed.face_count ? f.edge_faces[ed.first_face] : kNone;
        if (!f.face_normals.empty() && f0 != kNone) {
          g.n0 = objectNormal(f0, 1, g.faces.x);
          g.faces.y = g.faces.x;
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
            g.n1 = objectNormal(f1, sign, g.faces.y);
            flags |= RS_EDGE_TWO_FACES;
          }
        }
        g.info = {vertex_at[ed.location[0]], vertex_at[ed.location[1]], f0, flags};
      }
    }
    out.lines.clear();
    for (const Segment& sg : f.segments) out.lines.insert(out.lines.end(), sg.v.begin(), sg.v.end());
    out.points.assign(f.points.begin(), f.points.end());
  }

  // The view: this frame's edge flags, matrices and states.
  static_assert(RS_EDGE_TWO_FACES < 256, "edge flags fit a byte");
  out.edge_flags.resize(out.edges.size());
  for (size_t e = 0; e < out.edges.size(); ++e)
    out.edge_flags[e] = uint8_t(f.edges[e].flags | (out.edges[e].info.w & RS_EDGE_TWO_FACES));
  out.batches.resize(s.batches.size());
  for (size_t b = 0; b < s.batches.size(); ++b) {
    const Batch& bt = s.batches[b];
    const Transform& t = s.transforms[bt.transform];
    gpu::RsBatch& g = out.batches[b];
    std::memcpy(g.modelview.m, t.modelview.data(), sizeof g.modelview.m);
    std::memcpy(g.projection.m, t.projection.data(), sizeof g.projection.m);
    for (int i = 0; i < 16; ++i) g.to_eye.m[i] = g.normal_to_eye.m[i] = i % 5 == 0 ? 1.0f : 0.0f;
    if (!out.scratch_singular[bt.transform]) {
      g.to_eye = g.modelview;
      // The inverse transpose of the upper 3x3 (as GL's normal matrix):
      // its cofactor matrix over the determinant (invert4 checked that).
      const auto& a = t.modelview;
      auto at = [&](int r, int c) { return double(a[4 * c + r]); };
      double cof[3][3];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
          cof[r][c] = at(r1, c1) * at(r2, c2) - at(r1, c2) * at(r2, c1);
        }
      const double det = at(0, 0) * cof[0][0] + at(0, 1) * cof[0][1] + at(0, 2) * cof[0][2];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) g.normal_to_eye.m[4 * c + r] = float(cof[r][c] / det);
    }
    g.viewport = {float(t.viewport[0]), float(t.viewport[1]), float(t.viewport[2]), float(t.viewport[3])};
    g.depth_range = {t.depth_range[0], t.depth_range[1], 0, 0};
    const uint64_t id = f.objects.empty() ? 0 : f.objects[object_of_batch[b]].id;
    g.info = {bt.state, object_of_batch[b], uint32_t(bt.primitive), uint32_t(id ^ (id >> 32))};
  }
  out.states.resize(s.states.size());
  for (size_t i = 0; i < s.states.size(); ++i) {
    out.states[i] = gpuStateOf(s.states[i]);
    const uint32_t slot = textureSlot(s, s.states[i]);
    out.states[i].texture.x = slot;
    out.states[i].texture.z = slot ? textureBaseCode(s.textures[slot - 1].base_format) : RS_BASE_RGBA;
  }
}

void programRuns(const std::vector<uint32_t>& indices, uint32_t per, const Stream& s, const GpuBuffers& g,
                 std::vector<ProgramRun>& runs) {
  runs.clear();
  for (size_t i = 0; i + per <= indices.size(); i += per) {
    const uint32_t batch = g.vertices[indices[i]].info.x;
    const uint32_t state = batch < g.batches.size() ? g.batches[batch].info.x : 0;
    const gpu::RsState* st = state < g.states.size() ? &g.states[state] : nullptr;
    const uint32_t slot = st ? st->texture.x : 0;
    const uint32_t bits = st ? (st->flags.w & 7u) | ((st->flags.x & RS_ENABLE_DEPTH_TEST) ? 8u : 0u) : 9u;
    const uint32_t layer = batch < s.batches.size() ? s.batches[batch].layer : 0;
    if (!runs.empty() && runs.back().slot == slot && runs.back().state == bits && runs.back().layer == layer)
      runs.back().count += per;
    else runs.push_back({uint32_t(i), per, slot, bits, layer});
  }
}

uint32_t textureSlot(const Stream& s, const RenderState& r) {
  const uint32_t name = stateTexture(r);
  if (!name) return 0;
  for (size_t i = 0; i < s.textures.size(); ++i)
    if (s.textures[i].name == name) return uint32_t(i + 1);
  return 0;
}

namespace {

// GL_MODULATE, GL_REPLACE, GL_DECAL, GL_BLEND, GL_ADD; GL_COMBINE and the
// others as GL_MODULATE, their most common result.
uint32_t textureEnvCode(uint32_t mode) {
  switch (mode) {
    case 0x1E01: return RS_ENV_REPLACE;
    case 0x2101: return RS_ENV_DECAL;
    case 0x0BE2: return RS_ENV_BLEND;
    case 0x0104: return RS_ENV_ADD;
    default: return RS_ENV_MODULATE;
  }
}

// The blending a style can reproduce for glBlendFunc(src, dst): 1 alpha
// (SRC_ALPHA or ONE over ONE_MINUS_SRC_ALPHA), 2 add (dst ONE), 3 multiply
// (DST_COLOR or ZERO over ZERO or SRC_COLOR), else alpha, the most common;
// 0 for (ONE, ZERO), no blending.
uint32_t blendKind(uint32_t src, uint32_t dst) {
  constexpr uint32_t kZero = 0, kOne = 1, kSrcColor = 0x0300, kDstColor = 0x0306;
  if (src == kOne && dst == kZero) return 0;
  if (dst == kOne) return 2;
  if ((src == kDstColor && (dst == kZero || dst == kSrcColor)) || (src == kZero && dst == kSrcColor)) return 3;
  return 1;
}

}  // namespace

uint32_t textureBaseCode(uint32_t base_format) {
  switch (base_format) {
    case 0x1907: return RS_BASE_RGB;
    case 0x1906: return RS_BASE_ALPHA;
    case 0x1909: return RS_BASE_LUMINANCE;
    case 0x190A: return RS_BASE_LUMINANCE_ALPHA;
    case 0x8049: return RS_BASE_INTENSITY;
    case 0x1903: case 0x8227: return RS_BASE_RGB;  // GL_RED, GL_RG: missing components 0, alpha 1
    default: return RS_BASE_RGBA;
  }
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
  g.flags.w = (r.depth_mask ? 1u : 0u) | (r.enables & kEnableBlend ? blendKind(r.blend_src, r.blend_dst) << 1 : 0u);
  g.texture = {0, textureEnvCode(r.texture_env_mode[stateTextureUnit(r)]), 0,
               (r.enables & kEnableAlphaTest) && r.alpha_func >= 0x0200 && r.alpha_func <= 0x0207 ? r.alpha_func - 0x0200
                                                                                                    : 7u};
  g.texture_env_color = v4(r.texture_env_color);
  g.alpha_ref = {r.alpha_ref, 0, 0, 0};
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
