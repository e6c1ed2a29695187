// A captured frame as connected meshes (HijackGL §4.5: "a geometry capture
// module ... writes the reconstructed scene with its connectivity"). The
// Frame already welds locations; here each object's primitives get their
// own indexed vertices, shared where the location and every attribute
// written agree, the way modelling packages' exporters split vertices
// (Blender's glTF exporter splits where a normal or colour differs).
#include "export/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <unordered_map>

#include "scene/frame.h"

namespace restyle::exporter {

namespace {

using M4 = std::array<double, 16>;  // column-major

constexpr uint32_t kGlCw = 0x0900;
constexpr uint32_t kGlDiffuse = 0x1201;
constexpr uint32_t kGlAmbientAndDiffuse = 0x1602;

M4 toDouble(const std::array<float, 16>& m) {
  M4 d;
  for (int i = 0; i < 16; ++i) d[i] = m[i];
  return d;
}

// General 4x4 inverse (cofactors); false when singular relative to the
// matrix's own scale.
bool invert(const M4& m, M4& inv) {
  M4 r;
  r[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] + m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
  r[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] - m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
  r[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] + m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
  r[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] - m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
  r[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] - m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
  r[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] + m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
  r[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] - m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
  r[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] + m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
  r[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
  r[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] - m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
  r[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] + m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
  r[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] - m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
  r[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] - m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
  r[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
  r[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
  r[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
  const double det = m[0] * r[0] + m[1] * r[4] + m[2] * r[8] + m[3] * r[12];
  double scale = 0;
  for (double v : m) scale = std::max(scale, std::fabs(v));
  if (!std::isfinite(det) || scale == 0 || std::fabs(det) <= 1e-12 * scale * scale * scale * scale) return false;
  for (int i = 0; i < 16; ++i) inv[i] = r[i] / det;
  return true;
}

std::array<float, 3> applyPoint(const M4& m, const std::array<float, 3>& p) {
  const double x = p[0], y = p[1], z = p[2];
  const double w = m[3] * x + m[7] * y + m[11] * z + m[15];
  const double s = w != 0 ? 1.0 / w : 1.0;
  return {float((m[0] * x + m[4] * y + m[8] * z + m[12]) * s), float((m[1] * x + m[5] * y + m[9] * z + m[13]) * s),
          float((m[2] * x + m[6] * y + m[10] * z + m[14]) * s)};
}

// An eye-space normal back to object space: n_eye = (M^-1)^T n_obj, so
// n_obj = M^T n_eye (upper 3x3 of the modelview M), renormalized.
std::array<float, 3> normalToObject(const M4& m, const std::array<float, 3>& n) {
  const double x = m[0] * n[0] + m[1] * n[1] + m[2] * n[2];
  const double y = m[4] * n[0] + m[5] * n[1] + m[6] * n[2];
  const double z = m[8] * n[0] + m[9] * n[1] + m[10] * n[2];
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0) || !std::isfinite(len)) return {0, 0, 1};
  return {float(x / len), float(y / len), float(z / len)};
}

bool isUnit(const std::array<float, 3>& n) {
  const double l = double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2];
  return std::isfinite(l) && std::fabs(l - 1.0) < 1e-3;
}

float clamp01(float v) { return std::isfinite(v) ? std::min(1.0f, std::max(0.0f, v)) : 0.0f; }

// The fixed-function state of a batch as a glTF metallic-roughness material.
//  - diffuse -> baseColorFactor (white when the vertex colours carry the
//    diffuse colour through GL_COLOR_MATERIAL, or when lighting is off and
//    the colour is the vertex colour alone: then KHR_materials_unlit);
//  - emission -> emissiveFactor;
//  - specular and shininess -> roughness: a Blinn-Phong exponent s matches a
//    Beckmann/GGX width alpha with s = 2 / alpha^2 - 2 (Walter et al. 2007,
//    the mapping Blender's and three.js's Phong converters use), and glTF's
//    roughness is sqrt(alpha); a black specular colour means no highlight at
//    all, roughness 1. Fixed-function GL has no metals: metallic 0.
// write_colors: whether the vertex colours are what GL shaded with.
MeshMaterial materialOf(const scene::RenderState& st, bool has_colors, bool& write_colors) {
  MeshMaterial m;
  const bool lit = st.enables & scene::kEnableLighting;
  const scene::MaterialState& gl = st.material[0];
  const bool color_material = lit && (st.enables & scene::kEnableColorMaterial) &&
                              (st.color_material_mode == kGlAmbientAndDiffuse || st.color_material_mode == kGlDiffuse);
  write_colors = has_colors && (!lit || color_material);
  if (!lit) {
    m.unlit = true;
  } else {
    if (!color_material)
      for (int i = 0; i < 4; ++i) m.base_color[i] = clamp01(gl.diffuse[i]);
    for (int i = 0; i < 3; ++i) m.emissive[i] = clamp01(gl.emission[i]);
    for (int i = 0; i < 3; ++i) m.specular[i] = clamp01(gl.specular[i]);
    m.shininess = std::isfinite(gl.shininess) ? std::min(128.0f, std::max(0.0f, gl.shininess)) : 0.0f;
    const float spec = std::max(m.specular[0], std::max(m.specular[1], m.specular[2]));
    if (spec > 0) {
      const double alpha = std::sqrt(2.0 / (double(m.shininess) + 2.0));
      m.roughness = float(std::sqrt(alpha));
    }
  }
  m.double_sided = !(st.enables & scene::kEnableCullFace);
  m.blend = (st.enables & scene::kEnableBlend) != 0;
  return m;
}

std::optional<MeshCamera> cameraOf(const std::array<float, 16>& p) {
  for (float v : p)
    if (!std::isfinite(v)) return std::nullopt;
  MeshCamera c;
  if (p[11] == -1 && p[15] == 0) {  // glFrustum / gluPerspective
    if (!(p[0] != 0 && p[5] > 0)) return std::nullopt;
    c.perspective = true;
    c.yfov = float(2.0 * std::atan(1.0 / p[5]));
    c.aspect = std::fabs(p[5] / p[0]);
    c.znear = p[14] / (p[10] - 1);
    c.zfar = p[10] == -1 ? 0.0f : p[14] / (p[10] + 1);  // -1: infinite far plane
    c.off_center = p[8] != 0 || p[9] != 0;
    if (!(c.znear > 0) || (c.zfar != 0 && !(c.zfar > c.znear))) return std::nullopt;
    return c;
  }
  if (p[3] == 0 && p[7] == 0 && p[11] == 0 && p[15] == 1 && p[0] != 0 && p[5] != 0 && p[10] != 0) {  // glOrtho
    c.perspective = false;
    c.xmag = float(std::fabs(1.0 / p[0]));
    c.ymag = float(std::fabs(1.0 / p[5]));
    c.znear = (p[14] + 1) / p[10];
    c.zfar = (p[14] - 1) / p[10];
    c.off_center = p[12] != 0 || p[13] != 0;
    // glTF wants 0 <= znear < zfar; GL allows a near plane behind the eye.
    c.znear = std::max(0.0f, c.znear);
    if (!(c.zfar > c.znear)) return std::nullopt;
    return c;
  }
  return std::nullopt;
}

struct PartKey {
  uint32_t mode, material, colors;
  bool operator<(const PartKey& o) const {
    return std::tie(mode, material, colors) < std::tie(o.mode, o.material, o.colors);
  }
};

struct VertexKey {
  uint32_t location, color;
  std::array<uint32_t, 3> normal;
  bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = 0x9e3779b97f4a7c15ull;
    auto mix = [&](uint64_t v) { h = (h ^ v) * 0xff51afd7ed558ccdull; h ^= h >> 32; };
    mix(k.location);
    mix(k.color);
    for (uint32_t n : k.normal) mix(n);
    return size_t(h);
  }
};

std::array<uint32_t, 3> bitsOf(const std::array<float, 3>& n) {
  std::array<uint32_t, 3> b;
  std::memcpy(b.data(), n.data(), sizeof b);
  return b;
}

}  // namespace

bool buildMeshScene(const scene::Stream& stream, const ExportOptions& options, MeshScene& out, std::string& error) {
  out = MeshScene{};
  if (std::string e = scene::validate(stream); !e.empty()) {
    error = "invalid stream: " + e;
    return false;
  }
  scene::BuildOptions bo;
  bo.needs = scene::kNeedAll;
  bo.crease_degrees = options.crease_degrees;
  scene::Frame frame;
  scene::buildFrame(stream, bo, frame);

  // Per batch: its object, material and whether its colours are written.
  const size_t nb = stream.batches.size();
  std::vector<uint32_t> batch_object(nb, scene::kNone), batch_material(nb, 0);
  std::vector<uint8_t> batch_colors(nb, 0);
  for (uint32_t o = 0; o < frame.objects.size(); ++o)
    for (uint32_t b = 0; b < frame.objects[o].batch_count; ++b) batch_object[frame.objects[o].first_batch + b] = o;
  for (size_t b = 0; b < nb; ++b) {
    const scene::Batch& bt = stream.batches[b];
    bool write_colors = false;
    const MeshMaterial m = materialOf(stream.states[bt.state], bt.attribs & scene::kAttribColor, write_colors);
    batch_colors[b] = write_colors;
    size_t i = 0;
    while (i < out.materials.size() && !(out.materials[i] == m)) ++i;
    if (i == out.materials.size()) out.materials.push_back(m);
    batch_material[b] = uint32_t(i);
  }

  // Objects: their node matrix and the matrix that takes eye space back to
  // their own. A modelview that cannot be inverted (a scale of zero) leaves
  // that object in eye space under an identity node.
  const size_t no = frame.objects.size();
  std::vector<M4> to_object(no);
  std::vector<M4> modelview(no);
  std::vector<uint8_t> in_object_space(no, 0);
  out.objects.resize(no);
  for (size_t o = 0; o < no; ++o) {
    MeshObject& mo = out.objects[o];
    mo.id = frame.objects[o].id;
    mo.frame_object = uint32_t(o);
    char name[64];
    std::snprintf(name, sizeof name, "object-%zu-%016llx", o, static_cast<unsigned long long>(mo.id));
    mo.name = name;
    const auto& mv = stream.transforms[frame.objects[o].transform].modelview;
    modelview[o] = toDouble(mv);
    mo.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    if (options.object_space && invert(modelview[o], to_object[o])) {
      in_object_space[o] = 1;
      mo.matrix = mv;
    }
  }

  std::vector<std::map<PartKey, uint32_t>> part_of(no);
  std::vector<std::vector<std::unordered_map<VertexKey, uint32_t, VertexKeyHash>>> welds(no);
  auto partFor = [&](uint32_t o, MeshMode mode, uint32_t batch) -> MeshPart& {
    const PartKey key{uint32_t(mode), batch_material[batch], batch_colors[batch]};
    auto [it, inserted] = part_of[o].try_emplace(key, uint32_t(out.objects[o].parts.size()));
    if (inserted) {
      MeshPart p;
      p.mode = mode;
      p.material = key.material;
      out.objects[o].parts.push_back(std::move(p));
      welds[o].emplace_back();
    }
    return out.objects[o].parts[it->second];
  };
  // Adds frame vertex v to part (with the eye-space normal n when the part
  // has normals) or finds the vertex it welds to.
  auto vertexFor = [&](uint32_t o, uint32_t part_index, uint32_t v, const std::array<float, 3>* n) -> uint32_t {
    MeshPart& part = out.objects[o].parts[part_index];
    const scene::Vertex& vx = frame.vertices[v];
    const bool colors = batch_colors[vx.batch] && vx.color != scene::kNone;
    VertexKey key{vx.location, colors ? vx.color : scene::kNone, n ? bitsOf(*n) : std::array<uint32_t, 3>{}};
    auto [it, inserted] = welds[o][part_index].try_emplace(key, uint32_t(part.positions.size()));
    if (!inserted) return it->second;
    const auto& eye = frame.locations[vx.location];
    part.positions.push_back(in_object_space[o] ? applyPoint(to_object[o], eye) : eye);
    if (n) part.normals.push_back(in_object_space[o] ? normalToObject(modelview[o], *n) : *n);
    if (batch_colors[vx.batch]) {
      std::array<float, 4> c{1, 1, 1, 1};
      if (vx.color != scene::kNone)
        for (int i = 0; i < 4; ++i) c[i] = clamp01(frame.colors[vx.color][i]);
      part.colors.push_back(c);
    }
    return it->second;
  };
  auto partIndex = [&](uint32_t o, const MeshPart& p) { return uint32_t(&p - out.objects[o].parts.data()); };

  // Triangles, in the program's winding made counter-clockwise (glTF's
  // front faces are counter-clockwise; GL_CW programs are flipped).
  for (uint32_t t = 0; t < frame.triangles.size(); ++t) {
    const scene::Triangle& tri = frame.triangles[t];
    if (tri.flags & scene::kTriangleDegenerate) continue;
    const uint32_t batch = frame.vertices[tri.v[0]].batch;
    const uint32_t o = batch_object[batch];
    if (o == scene::kNone) continue;
    MeshPart& part = partFor(o, MeshMode::Triangles, batch);
    const uint32_t pi = partIndex(o, part);
    std::array<uint32_t, 3> idx;
    for (int k = 0; k < 3; ++k) {
      const scene::Vertex& vx = frame.vertices[tri.v[k]];
      // The program's normal where it sent one (what GL lit with); else the
      // smooth normal split at creases, else the face normal.
      std::array<float, 3> n{0, 0, 0};
      if (vx.normal != scene::kNone) n = frame.normals[vx.normal];
      if (!isUnit(n) && !frame.corner_normals.empty()) n = frame.corner_normals[size_t(t) * 3 + k];
      if (!isUnit(n) && !frame.face_normals.empty()) n = frame.face_normals[t];
      if (!isUnit(n)) n = {0, 0, 1};
      idx[k] = vertexFor(o, pi, tri.v[k], &n);
    }
    if (stream.states[stream.batches[batch].state].front_face == kGlCw) std::swap(idx[1], idx[2]);
    MeshPart& p = out.objects[o].parts[pi];
    p.indices.insert(p.indices.end(), idx.begin(), idx.end());
    ++out.triangles;
  }
  // The program's lines and points, without normals (GL lights them with
  // the current normal, which tools do not expect on lines).
  for (const scene::Segment& s : frame.segments) {
    const uint32_t batch = frame.vertices[s.v[0]].batch;
    const uint32_t o = batch_object[batch];
    if (o == scene::kNone || frame.vertices[s.v[0]].location == frame.vertices[s.v[1]].location) continue;
    const uint32_t pi = partIndex(o, partFor(o, MeshMode::Lines, batch));
    const uint32_t a = vertexFor(o, pi, s.v[0], nullptr), b = vertexFor(o, pi, s.v[1], nullptr);
    out.objects[o].parts[pi].indices.push_back(a);
    out.objects[o].parts[pi].indices.push_back(b);
    ++out.lines;
  }
  for (uint32_t v : frame.points) {
    const uint32_t batch = frame.vertices[v].batch;
    const uint32_t o = batch_object[batch];
    if (o == scene::kNone) continue;
    const uint32_t pi = partIndex(o, partFor(o, MeshMode::Points, batch));
    out.objects[o].parts[pi].indices.push_back(vertexFor(o, pi, v, nullptr));
    ++out.points;
  }

  // Parts in a fixed order: triangles by material, then lines, then points.
  for (MeshObject& mo : out.objects) {
    std::stable_sort(mo.parts.begin(), mo.parts.end(), [](const MeshPart& a, const MeshPart& b) {
      if (a.mode != b.mode) return a.mode > b.mode;
      return a.material < b.material;
    });
    for (const MeshPart& p : mo.parts) out.vertices += p.positions.size();
  }
  // Objects with nothing left to write (only degenerate triangles) go.
  std::erase_if(out.objects, [](const MeshObject& mo) { return mo.parts.empty(); });

  // The camera: the projection most triangles were drawn with.
  std::map<std::array<float, 16>, uint64_t> use;
  for (const scene::Object& o : frame.objects) use[stream.transforms[o.transform].projection] += o.triangle_count + 1;
  const std::array<float, 16>* best = nullptr;
  uint64_t most = 0;
  for (const auto& [p, n] : use)
    if (n > most) most = n, best = &p;
  if (best) out.camera = cameraOf(*best);
  return true;
}

bool exportMesh(const scene::Stream& stream, const ExportOptions& options, const std::string& path,
                std::string& error, MeshScene* built) {
  MeshScene local;
  MeshScene& ms = built ? *built : local;
  const Format format = formatOf(path);
  // PLY and OBJ have no transforms: their vertices are in eye space, so
  // objects keep their placement.
  ExportOptions o = options;
  if (format == Format::Ply || format == Format::Obj) o.object_space = false;
  if (!buildMeshScene(stream, o, ms, error)) return false;
  switch (format) {
    case Format::Glb: return writeGltf(ms, path, true, error);
    case Format::Gltf: return writeGltf(ms, path, false, error);
    case Format::Ply: return writePly(ms, path, error);
    case Format::Obj: return writeObj(ms, path, error);
    default: break;
  }
  error = path + ": not a mesh format (.glb, .gltf, .ply, .obj)";
  return false;
}

}  // namespace restyle::exporter
