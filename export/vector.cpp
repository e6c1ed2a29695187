// Vector art of a styled frame (vector.h): what the style asks for, the
// projection of every triangle and edge, the surfaces' flat shades and the
// cairo SVG / PDF writer.
#include "export/vector.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

namespace restyle::exporter {

namespace {

using D4 = std::array<double, 4>;
using P3 = std::array<float, 3>;

// GL enum values as scene::RenderState keeps them.
constexpr uint32_t kGlCw = 0x0900, kGlFront = 0x0404, kGlBack = 0x0405, kGlFrontAndBack = 0x0408;
constexpr uint32_t kGlAmbient = 0x1200, kGlDiffuse = 0x1201, kGlSpecular = 0x1202, kGlEmission = 0x1600,
                   kGlAmbientAndDiffuse = 0x1602;

std::string baseName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

const styles::Param* findParam(const styles::Style& s, const std::string& name) {
  for (const auto& p : s.params)
    if (p.name == name) return &p;
  return nullptr;
}
float paramFloat(const styles::Style& s, const std::string& name, float fallback) {
  const styles::Param* p = findParam(s, name);
  return p ? p->value[0] : fallback;
}
Color paramColor(const styles::Style& s, const std::string& name, const Color& fallback) {
  const styles::Param* p = findParam(s, name);
  return p ? p->value : fallback;
}

// Ports of shaders/restyle.glsl rsHash / rsHash01 (lowbias32), bit for bit.
uint32_t rsHash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
float rsHash01(uint32_t x) { return float(rsHash(x) >> 8) * (1.0f / 16777216.0f); }

enum class Fill { None, Flat, Toon, Lit, Sheet };
enum class LineKind { Ink, Blueprint, Dimensions, Other };

struct EdgePass {
  LineKind kind = LineKind::Ink;
  bool segments = false;  // source = "lines": the program's own lines
  uint32_t filter = 0;
  bool all = false;
  float bias = 0;  // window depth toward the eye
  float pull = 0;  // ink_edge.vert's depth_pull
};

// What the exporter draws for a style: read from its passes and params.
struct Recipe {
  Fill fill = Fill::None;
  bool hide = false;          // a triangle pass writes depth
  bool program_culling = true;
  float fill_slope_px = 0;    // target pixels of slope-scaled depth offset the fill writes
  Color fill_color{1, 1, 1, 1};
  styles::TextureImage ramp;  // toon
  float shade_offset = 0;
  std::vector<EdgePass> edges;
  bool grid = false;
};

Recipe recipeOf(const styles::Style& s) {
  Recipe r;
  for (const styles::Pass& p : s.passes) {
    const std::string frag = baseName(p.fragment), vert = baseName(p.vertex), geom = baseName(p.geometry);
    if (p.source == styles::Source::Triangles && r.fill == Fill::None && !r.hide) {
      r.hide = p.depth_test && p.depth_write;
      // The pass's depth_slope at the params' defaults, as the renderer offsets it.
      std::vector<std::array<float, 4>> defaults;
      for (const styles::Param& q : s.params) defaults.push_back(q.value);
      const float slope_px = p.depth_slope.pixels(defaults);
      if (frag == "toon.frag") {
        r.fill = Fill::Toon;
        r.program_culling = paramFloat(s, "program_culling", 1.0f) != 0;
        r.fill_slope_px = slope_px;
        r.shade_offset = paramFloat(s, "shade_offset", 0.0f);
        for (const auto& t : s.textures)
          if (t.name == "ramp") r.ramp = styles::generateTexture(t);
      } else if (frag == "ink_fill.frag") {
        if (paramFloat(s, "show_hidden", 0.0f) != 0) {
          r.hide = false;
          continue;
        }
        r.fill = Fill::Flat;
        r.fill_color = paramColor(s, "fill", {1, 1, 1, 1});
        r.fill_slope_px = slope_px;
      } else if (frag == "blueprint_fill.frag") {
        r.fill = Fill::Sheet;
      } else {
        // Any other fill: the program's fixed-function look, flat, with a
        // small offset so lines on the surfaces pass.
        r.fill = Fill::Lit;
        r.fill_slope_px = 1.0f;
      }
    } else if (p.source == styles::Source::Fullscreen && frag == "blueprint_paper.frag") {
      r.grid = true;
    } else if (p.source == styles::Source::Edges || p.source == styles::Source::Lines) {
      EdgePass e;
      e.segments = p.source == styles::Source::Lines;
      e.filter = p.edge_filter;
      e.all = p.all_edges;
      e.bias = p.depth_bias;
      if (vert == "ink_edge.vert") e.pull = paramFloat(s, "depth_pull", 0.002f);
      if (geom == "blueprint_dimension.geom") e.kind = LineKind::Dimensions;
      else if (frag == "blueprint_line.frag") e.kind = LineKind::Blueprint;
      else if (frag == "ink_line.frag") e.kind = LineKind::Ink;
      else e.kind = LineKind::Other;
      r.edges.push_back(e);
    }
  }
  return r;
}

// The line classes (colour, width, extension) in target pixels.
struct LineClass {
  Color color;
  float width;
  float extend;
  bool operator<(const LineClass& o) const {
    return std::tie(color, width, extend) < std::tie(o.color, o.width, o.extend);
  }
};

class Projector {
 public:
  Projector(const scene::Stream& s, const scene::Frame& f, uint32_t width, uint32_t height) : s_(s), f_(f) {
    int32_t ww = 0, wh = 0;
    for (const auto& t : s.transforms) {
      ww = std::max(ww, t.viewport[0] + t.viewport[2]);
      wh = std::max(wh, t.viewport[1] + t.viewport[3]);
    }
    if (ww <= 0 || wh <= 0) ww = 640, wh = 480;
    window_ = {uint32_t(std::min(ww, 16384)), uint32_t(std::min(wh, 16384))};
    w_ = width ? width : window_[0];
    h_ = height ? height : window_[1];
    sx_ = double(w_) / window_[0];
    sy_ = double(h_) / window_[1];
  }
  uint32_t width() const { return w_; }
  uint32_t height() const { return h_; }
  // Pixels of the target per pixel of the program's window (rsPixelScale).
  float pixelScale() const { return float(sy_); }
  const scene::Transform& transformOf(uint32_t vertex) const {
    return s_.transforms[s_.batches[f_.vertices[vertex].batch].transform];
  }
  static D4 clip(const scene::Transform& xf, const std::array<double, 3>& eye) {
    const auto& m = xf.projection;
    D4 c{};
    for (int r = 0; r < 4; ++r) c[size_t(r)] = m[size_t(r)] * eye[0] + m[size_t(4 + r)] * eye[1] + m[size_t(8 + r)] * eye[2] + m[size_t(12 + r)];
    return c;
  }
  // Clip coordinates -> target pixels (x right, y up) and window depth.
  P3 target(const scene::Transform& xf, const D4& c) const {
    const auto& vp = xf.viewport;
    const auto& dr = xf.depth_range;
    const double x = (vp[0] + (c[0] / c[3] + 1) * 0.5 * vp[2]) * sx_;
    const double y = (vp[1] + (c[1] / c[3] + 1) * 0.5 * vp[3]) * sy_;
    const double z = dr[0] + (c[2] / c[3] + 1) * 0.5 * (dr[1] - dr[0]);
    auto finite = [](double d) { return float(std::isfinite(d) ? std::clamp(d, -1e7, 1e7) : 0.0); };
    return {finite(x), finite(y), finite(z)};
  }

 private:
  const scene::Stream& s_;
  const scene::Frame& f_;
  std::array<uint32_t, 2> window_{};
  uint32_t w_ = 0, h_ = 0;
  double sx_ = 1, sy_ = 1;
};

D4 lerp4(const D4& p, const D4& q, double t) {
  return {p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2]), p[3] + t * (q[3] - p[3])};
}
double nearDistance(const D4& c) { return c[2] + c[3]; }  // >= 0 in front of the near plane

// Sutherland-Hodgman against the near plane, in clip space.
std::vector<D4> clipNear(const std::vector<D4>& in) {
  std::vector<D4> out;
  for (size_t i = 0; i < in.size(); ++i) {
    const D4& p = in[i];
    const D4& q = in[(i + 1) % in.size()];
    const double dp = nearDistance(p), dq = nearDistance(q);
    if (dp >= 0) out.push_back(p);
    if ((dp >= 0) != (dq >= 0)) out.push_back(lerp4(p, q, dp / (dp - dq)));
  }
  for (const D4& c : out)
    if (!(c[3] > 0)) return {};
  return out;
}

using V3 = std::array<double, 3>;
V3 toV3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
double dot3(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 normalized(const V3& a) {
  const double l = std::sqrt(dot3(a, a));
  return l > 0 ? V3{a[0] / l, a[1] / l, a[2] / l} : V3{0, 0, 0};
}
bool isOrtho(const scene::Transform& xf) { return xf.projection[15] == 1.0f && xf.projection[11] == 0.0f; }

// The key light, as vk/renderer.cpp picks it for rs.light.
V3 keyLight(const scene::Stream& s) {
  V3 l = {0.40, 0.55, 0.73};
  for (const auto& st : s.states) {
    if (!(st.enables & scene::kEnableLighting) || !st.light_enables) continue;
    const auto& p = st.lights[size_t(__builtin_ctz(st.light_enables))].position;
    const V3 d = {p[0], p[1], p[2]};
    if (dot3(d, d) > 0) l = normalized(d);
    break;
  }
  return normalized(l);
}

// GL fixed-function lighting of one point (shaders/restyle.glsl rsLighting).
Color lighting(const scene::RenderState& st, const V3& eye, V3 n, const Color& color, bool back) {
  if (!(st.enables & scene::kEnableLighting)) return color;
  const auto& mat = st.material[back ? 1 : 0];
  Color amb = mat.ambient, dif = mat.diffuse, spe = mat.specular, emi = mat.emission;
  if (st.enables & scene::kEnableColorMaterial) {
    const uint32_t face = st.color_material_face;
    const bool applies = face == kGlFrontAndBack || (back ? face == kGlBack : face == kGlFront);
    if (applies) {
      const uint32_t m = st.color_material_mode;
      if (m == kGlAmbient || m == kGlAmbientAndDiffuse) amb = color;
      if (m == kGlDiffuse || m == kGlAmbientAndDiffuse) dif = color;
      if (m == kGlSpecular) spe = color;
      if (m == kGlEmission) emi = color;
    }
  }
  if (back) n = {-n[0], -n[1], -n[2]};
  V3 c = {emi[0] + amb[0] * st.light_model_ambient[0], emi[1] + amb[1] * st.light_model_ambient[1],
          emi[2] + amb[2] * st.light_model_ambient[2]};
  const V3 v = st.light_model_local_viewer ? normalized({-eye[0], -eye[1], -eye[2]}) : V3{0, 0, 1};
  for (uint32_t i = 0; i < 8; ++i) {
    if (!(st.light_enables & (1u << i))) continue;
    const auto& lt = st.lights[i];
    V3 L;
    double att = 1;
    if (lt.position[3] != 0) {
      const V3 d = {lt.position[0] / lt.position[3] - eye[0], lt.position[1] / lt.position[3] - eye[1],
                    lt.position[2] / lt.position[3] - eye[2]};
      const double dist = std::sqrt(dot3(d, d));
      L = normalized(d);
      att = 1 / std::max(lt.constant_attenuation + lt.linear_attenuation * dist + lt.quadratic_attenuation * dist * dist, 1e-20);
      if (lt.spot_cutoff != 180.0f) {
        const double sd = dot3({-L[0], -L[1], -L[2]}, normalized({lt.spot_direction[0], lt.spot_direction[1], lt.spot_direction[2]}));
        att *= sd < std::cos(lt.spot_cutoff * M_PI / 180) ? 0.0 : std::pow(std::max(sd, 0.0), double(lt.spot_exponent));
      }
    } else {
      L = normalized({lt.position[0], lt.position[1], lt.position[2]});
    }
    const double ndl = std::max(dot3(n, L), 0.0);
    V3 term;
    for (int k = 0; k < 3; ++k) term[size_t(k)] = amb[size_t(k)] * lt.ambient[size_t(k)] + ndl * dif[size_t(k)] * lt.diffuse[size_t(k)];
    if (ndl > 0) {
      const V3 h = normalized({L[0] + v[0], L[1] + v[1], L[2] + v[2]});
      const double ndh = std::max(dot3(n, h), 0.0);
      const double sp = mat.shininess > 0 ? std::pow(ndh, double(mat.shininess)) : 1.0;
      for (int k = 0; k < 3; ++k) term[size_t(k)] += sp * spe[size_t(k)] * lt.specular[size_t(k)];
    }
    for (int k = 0; k < 3; ++k) c[size_t(k)] += att * term[size_t(k)];
  }
  return {float(std::clamp(c[0], 0.0, 1.0)), float(std::clamp(c[1], 0.0, 1.0)), float(std::clamp(c[2], 0.0, 1.0)), dif[3]};
}

}  // namespace

bool buildVectorArt(const scene::Stream& stream, const scene::Frame& frame, const styles::Style& style,
                    const VectorOptions& options, VectorArt& art, std::string& error) {
  const auto t_start = std::chrono::steady_clock::now();
  art = VectorArt{};
  if (options.supersample < 1 || options.supersample > 4) {
    error = "supersample must be 1..4";
    return false;
  }
  if (!(options.sample_step > 0.01f && options.sample_step <= 4.0f)) {
    error = "sample_step must be in (0.01, 4] pixels";
    return false;
  }
  if (std::string why = scene::checkFrame(frame); !why.empty()) {
    error = "unsound frame: " + why;
    return false;
  }
  const uint32_t need = scene::kNeedEdges | scene::kNeedFaceNormals | scene::kNeedSilhouettes | scene::kNeedCreases;
  if ((frame.computed & need) != need) {
    error = "the frame lacks edges, face normals, silhouettes or creases";
    return false;
  }
  const Projector proj(stream, frame, options.width, options.height);
  const uint32_t W = proj.width(), H = proj.height();
  if (W > 16384 || H > 16384) {
    error = "size above 16384";
    return false;
  }
  art.width = W;
  art.height = H;
  art.background = style.background_program ? Color{stream.clear_color[0], stream.clear_color[1], stream.clear_color[2], 1}
                                            : style.background;
  const Recipe recipe = recipeOf(style);
  const float scale = proj.pixelScale();
  const uint32_t ss = options.supersample;
  DepthBuffer depth(W * ss, H * ss);
  auto toOut = [&](const P3& p) { return Point2{p[0], float(H) - p[1]}; };
  auto toBuf = [&](const P3& p) { return P3{p[0] * float(ss), p[1] * float(ss), p[2]}; };

  // The blueprint's grid: lines every grid_spacing pixels of the program's
  // window from the bottom-left corner (blueprint_paper.frag measures y up),
  // the line colour at grid_alpha, under the surfaces as the sheet pass is.
  if (recipe.grid) {
    const float step = paramFloat(style, "grid_spacing", 24.0f) * scale;
    Color c = paramColor(style, "line_color", {1, 1, 1, 1});
    c[3] = paramFloat(style, "grid_alpha", 0.08f);
    if (step >= 1 && c[3] > 0) {
      for (float x = 0; x <= float(W); x += step) art.under.push_back({{{x, 0}, {x, float(H)}}, false, c, 1.0f});
      for (float y = 0; y <= float(H); y += step)
        art.under.push_back({{{0, float(H) - y}, {float(W), float(H) - y}}, false, c, 1.0f});
    }
  }

  // ---- Surfaces: depth buffer and polygons ----
  const V3 light = keyLight(stream);
  std::vector<uint8_t> drawn(frame.triangles.size(), 0);
  struct TriOut {
    std::vector<P3> win;  // target pixels, near-clipped
    Color color;
    float depth;
  };
  std::vector<TriOut> tris;
  if (recipe.fill != Fill::None || recipe.hide) {
    for (uint32_t t = 0; t < frame.triangles.size(); ++t) {
      const scene::Triangle& tr = frame.triangles[t];
      if (tr.flags & scene::kTriangleDegenerate) continue;
      const scene::Transform& xf = proj.transformOf(tr.v[0]);
      const scene::Vertex& v0 = frame.vertices[tr.v[0]];
      const scene::RenderState& st = stream.states[stream.batches[v0.batch].state];
      std::vector<D4> clip(3);
      for (int k = 0; k < 3; ++k) clip[size_t(k)] = Projector::clip(xf, toV3(frame.locations[frame.vertices[tr.v[size_t(k)]].location]));
      const std::vector<D4> poly = clipNear(clip);
      if (poly.size() < 3) continue;
      TriOut o;
      for (const D4& c : poly) o.win.push_back(proj.target(xf, c));
      // Facing from the window-space winding, as GL decides it (y up: CCW
      // is positive area).
      double area = 0;
      for (size_t i = 0; i < o.win.size(); ++i) {
        const P3& a = o.win[i];
        const P3& b = o.win[(i + 1) % o.win.size()];
        area += double(a[0]) * b[1] - double(b[0]) * a[1];
      }
      const bool front = (area > 0) != (st.front_face == kGlCw);
      if (recipe.program_culling && (st.enables & scene::kEnableCullFace)) {
        const uint32_t m = st.cull_face_mode;
        if (m == kGlFrontAndBack || (m == kGlBack && !front) || (m == kGlFront && front)) continue;
      }
      if (recipe.hide)
        for (size_t i = 1; i + 1 < o.win.size(); ++i)
          depth.triangle(toBuf(o.win[0]), toBuf(o.win[i]), toBuf(o.win[i + 1]), recipe.fill_slope_px * scale * float(ss));
      if (recipe.fill == Fill::None || area == 0) continue;
      // The flat shade at the centroid.
      V3 eye = {0, 0, 0}, n = {0, 0, 0};
      Color vc = {0, 0, 0, 0};
      bool program_normals = true;
      for (int k = 0; k < 3; ++k) {
        const scene::Vertex& v = frame.vertices[tr.v[size_t(k)]];
        const V3 p = toV3(frame.locations[v.location]);
        for (int i = 0; i < 3; ++i) eye[size_t(i)] += p[size_t(i)] / 3;
        const Color c = v.color != scene::kNone ? frame.colors[v.color] : Color{1, 1, 1, 1};
        for (int i = 0; i < 4; ++i) vc[size_t(i)] += c[size_t(i)] / 3;
        if (v.normal == scene::kNone || dot3(toV3(frame.normals[v.normal]), toV3(frame.normals[v.normal])) == 0) {
          program_normals = false;
        } else {
          const V3 vn = toV3(frame.normals[v.normal]);
          for (int i = 0; i < 3; ++i) n[size_t(i)] += vn[size_t(i)];
        }
      }
      // The normal mesh.vert passes on: the program's, else smooth, else the face's.
      if (!program_normals) {
        n = {0, 0, 0};
        if (!frame.corner_normals.empty())
          for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 3; ++i) n[size_t(i)] += frame.corner_normals[3 * t + size_t(k)][size_t(i)];
        if (dot3(n, n) == 0) n = toV3(frame.face_normals[t]);
      }
      n = normalized(n);
      const bool two_side = st.light_model_two_side != 0;
      switch (recipe.fill) {
        case Fill::Toon: {
          const V3 view = isOrtho(xf) ? V3{0, 0, 1} : normalized({-eye[0], -eye[1], -eye[2]});
          if (dot3(n, view) < 0) n = {-n[0], -n[1], -n[2]};
          const double ndl = std::clamp(dot3(n, light) + recipe.shade_offset, 0.0, 1.0);
          Color tone = {1, 1, 1, 1};
          if (!recipe.ramp.levels.empty() && recipe.ramp.width) {
            const double size = recipe.ramp.width;
            const double u = std::min(ndl * size, size - 0.5) / size;
            const uint32_t i = std::min(recipe.ramp.width - 1, uint32_t(u * size));
            for (int k = 0; k < 4; ++k) tone[size_t(k)] = recipe.ramp.levels[0][4 * i + size_t(k)] / 255.0f;
          }
          // toon.frag's baseColor: the diffuse material GL would use.
          Color base = vc;
          if (st.enables & scene::kEnableLighting) {
            const bool back = !front && two_side;
            const uint32_t face = st.color_material_face, m = st.color_material_mode;
            const bool cm = (st.enables & scene::kEnableColorMaterial) &&
                            (m == kGlDiffuse || m == kGlAmbientAndDiffuse) &&
                            (face == kGlFrontAndBack || face == (back ? kGlBack : kGlFront));
            if (!cm) base = st.material[back ? 1 : 0].diffuse;
          }
          o.color = {base[0] * tone[0], base[1] * tone[1], base[2] * tone[2], 1};
          break;
        }
        case Fill::Lit: o.color = lighting(st, eye, n, vc, !front && two_side); break;
        case Fill::Flat: o.color = recipe.fill_color; break;
        case Fill::Sheet: o.color = art.background; break;
        case Fill::None: break;
      }
      float z = 0;
      for (const P3& p : o.win) z += p[2];
      o.depth = z / float(o.win.size());
      drawn[t] = 1;
      tris.push_back(std::move(o));
      ++art.stats.triangles;
    }
  }
  // Painter's order, farthest first (GL's LESS: larger window depth is
  // farther); stable, so equal depths keep the program's order.
  std::vector<uint32_t> order(tris.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return tris[a].depth > tris[b].depth; });
  for (uint32_t i : order) {
    Polygon p;
    for (const P3& w : tris[i].win) p.points.push_back(toOut(w));
    p.color = tris[i].color;
    p.depth = tris[i].depth;
    art.polygons.push_back(std::move(p));
  }

  // ---- Lines ----
  std::map<LineClass, uint32_t> class_ids;
  std::vector<LineClass> classes;
  auto classId = [&](const LineClass& c) {
    auto [it, fresh] = class_ids.emplace(c, uint32_t(classes.size()));
    if (fresh) classes.push_back(c);
    return it->second;
  };
  std::vector<uint32_t> vertex_at(frame.locations.size(), scene::kNone);
  for (uint32_t v = 0; v < frame.vertices.size(); ++v)
    if (vertex_at[frame.vertices[v].location] == scene::kNone) vertex_at[frame.vertices[v].location] = v;
  std::vector<ChainPiece> pieces;
  const float min_run = 0.5f * float(ss), max_gap = 1.0f * float(ss);

  // One segment between two eye-space points of vertex v's transform: the
  // near-clipped, visible runs as pieces of class cls. loc0 / loc1: the
  // locations the ends stand on (kNone: do not chain there).
  auto addSegment = [&](uint32_t v, V3 e0, V3 e1, uint32_t loc0, uint32_t loc1, float pull, float bias,
                        uint32_t cls) {
    const scene::Transform& xf = proj.transformOf(v);
    if (pull != 0) {
      for (V3* e : {&e0, &e1}) {
        if (isOrtho(xf)) (*e)[2] += pull * std::max(std::fabs((*e)[2]), 1.0);
        else for (double& c : *e) c *= 1.0 - pull;
      }
    }
    D4 c0 = Projector::clip(xf, e0), c1 = Projector::clip(xf, e1);
    const double d0 = nearDistance(c0), d1 = nearDistance(c1);
    if (d0 < 0 && d1 < 0) return;
    if (d0 < 0) c0 = lerp4(c0, c1, d0 / (d0 - d1)), loc0 = scene::kNone;
    if (d1 < 0) c1 = lerp4(c1, c0, d1 / (d1 - d0)), loc1 = scene::kNone;
    if (!(c0[3] > 0) || !(c1[3] > 0)) return;
    const P3 a = proj.target(xf, c0), b = proj.target(xf, c1);
    const std::vector<Run> runs = visibleRuns(depth, toBuf(a), toBuf(b), options.sample_step, bias, min_run, max_gap);
    art.stats.runs += runs.size();
    for (const Run& r : runs) {
      ChainPiece p;
      const P3 pa = {a[0] + r.t0 * (b[0] - a[0]), a[1] + r.t0 * (b[1] - a[1]), 0};
      const P3 pb = {a[0] + r.t1 * (b[0] - a[0]), a[1] + r.t1 * (b[1] - a[1]), 0};
      p.p = {toOut(pa), toOut(pb)};
      p.location = {r.t0 == 0 ? loc0 : scene::kNone, r.t1 == 1 ? loc1 : scene::kNone};
      p.cls = cls;
      pieces.push_back(p);
    }
  };

  const Color ink = paramColor(style, "ink", {0, 0, 0, 1});
  const bool has_crease_ink = findParam(style, "crease_ink") != nullptr;
  const Color crease_ink = paramColor(style, "crease_ink", ink);
  const float line_width = paramFloat(style, "line_width", 1.0f);
  const float crease_width = paramFloat(style, "crease_width", line_width);
  const bool show_creases = paramFloat(style, "show_creases", 1.0f) != 0;
  const Color line_color = paramColor(style, "line_color", ink);
  const float line_extend = paramFloat(style, "line_extend", 0.0f);
  const uint32_t outline_bits = scene::kEdgeSilhouette | scene::kEdgeBoundary;
  std::vector<uint8_t> dimension_edges;
  for (const EdgePass& ep : recipe.edges) {
    // The class of an edge (by its flags) or of a program line (flags 0, program width).
    auto classOf = [&](uint32_t flags, bool program_line, float program_width, bool& skip) {
      skip = false;
      switch (ep.kind) {
        case LineKind::Ink:
        case LineKind::Other:
          if (!program_line && ep.kind == LineKind::Ink && !show_creases && !(flags & (outline_bits | scene::kEdgeDrawn)) &&
              (flags & scene::kEdgeCrease))
            skip = true;
          if (!program_line && (flags & outline_bits)) return classId({ink, line_width * scale, 0});
          return classId({has_crease_ink ? crease_ink : ink, crease_width * scale, 0});
        case LineKind::Blueprint: {
          if (program_line) {
            Color c = line_color;
            c[3] *= paramFloat(style, "program_line_alpha", 0.45f);
            return classId({c, std::min(line_width, std::max(program_width, 1.0f)) * scale, line_extend * scale});
          }
          return classId({line_color, line_width * scale, line_extend * scale});
        }
        case LineKind::Dimensions: break;
      }
      return 0u;
    };
    if (ep.kind == LineKind::Dimensions) {
      if (ep.segments) continue;
      if (dimension_edges.empty()) dimension_edges.assign(frame.edges.size(), 0);
      for (uint32_t e = 0; e < frame.edges.size(); ++e)
        if (ep.all || (frame.edges[e].flags & ep.filter)) dimension_edges[e] = 1;
      continue;
    }
    if (ep.segments) {
      for (const scene::Segment& sg : frame.segments) {
        const scene::Vertex& v0 = frame.vertices[sg.v[0]];
        const float lw = stream.states[stream.batches[v0.batch].state].line_width;
        bool skip;
        const uint32_t cls = classOf(0, true, lw, skip);
        ++art.stats.edges;
        addSegment(sg.v[0], toV3(frame.locations[v0.location]), toV3(frame.locations[frame.vertices[sg.v[1]].location]),
                   v0.location, frame.vertices[sg.v[1]].location, ep.pull, ep.bias, cls);
      }
      continue;
    }
    for (uint32_t e = 0; e < frame.edges.size(); ++e) {
      const scene::Edge& ed = frame.edges[e];
      if (!ep.all && !(ed.flags & ep.filter)) continue;
      bool skip;
      const uint32_t cls = classOf(ed.flags, false, 1, skip);
      if (skip) continue;
      ++art.stats.edges;
      addSegment(vertex_at[ed.location[0]], toV3(frame.locations[ed.location[0]]), toV3(frame.locations[ed.location[1]]),
                 ed.location[0], ed.location[1], ep.pull, ep.bias, cls);
    }
  }
  for (const Chain& c : chainPieces(pieces)) {
    const LineClass& lc = classes[c.cls];
    std::vector<std::vector<Point2>> parts = {c.points};
    bool closed = c.closed;
    if (lc.extend > 0) {
      // Blueprint lines run past their ends (line.geom extends every edge):
      // the chain is cut at its corners (turns above 30 degrees) and each
      // piece extended, so corners cross as in the raster image while
      // smooth curves stay one path.
      parts.clear();
      std::vector<Point2> pts = c.points;
      if (closed && !pts.empty()) pts.push_back(pts.front());
      closed = false;
      std::vector<Point2> cur = {pts.front()};
      for (size_t i = 1; i < pts.size(); ++i) {
        cur.push_back(pts[i]);
        if (i + 1 < pts.size()) {
          const Point2 a = pts[i - 1], b = pts[i], d = pts[i + 1];
          const float ux = b[0] - a[0], uy = b[1] - a[1], vx = d[0] - b[0], vy = d[1] - b[1];
          const float lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
          if (lu > 0 && lv > 0 && (ux * vx + uy * vy) / (lu * lv) < std::cos(float(M_PI) / 6)) {
            parts.push_back(cur);
            cur = {pts[i]};
          }
        }
      }
      parts.push_back(cur);
      for (auto& p : parts) {
        if (p.size() < 2) continue;
        auto extendEnd = [&](Point2& end, const Point2& inner) {
          const float dx = end[0] - inner[0], dy = end[1] - inner[1], l = std::hypot(dx, dy);
          if (l > 0) end = {end[0] + dx / l * lc.extend, end[1] + dy / l * lc.extend};
        };
        extendEnd(p.front(), p[1]);
        extendEnd(p.back(), p[p.size() - 2]);
      }
    }
    for (auto& p : parts) {
      if (p.size() < 2) continue;
      art.stats.segments += p.size() - 1 + (closed ? 1 : 0);
      art.lines.push_back({std::move(p), closed, lc.color, lc.width});
    }
  }

  // ---- Blueprint dimension lines (shaders/blueprint_dimension.geom) ----
  if (!dimension_edges.empty()) {
    const Color dim_color = paramColor(style, "dim_color", {0.72f, 0.9f, 1.0f, 0.9f});
    const float dim_fraction = paramFloat(style, "dim_fraction", 0.25f);
    const float dim_min_length = paramFloat(style, "dim_min_length", 0.6f);
    const float dim_snap = paramFloat(style, "dim_snap", 0.05f);
    const float dim_offset = paramFloat(style, "dim_offset", 12.0f);
    const float dim_overshoot = paramFloat(style, "dim_overshoot", 4.0f);
    const float dim_gap = paramFloat(style, "dim_gap", 3.0f);
    const float dim_tick = paramFloat(style, "dim_tick", 4.0f);
    const float dim_min_pixels = paramFloat(style, "dim_min_pixels", 28.0f);
    const float dim_width = paramFloat(style, "dim_width", 1.0f);
    float dim_bias = 0;
    for (const EdgePass& ep : recipe.edges)
      if (ep.kind == LineKind::Dimensions) dim_bias = ep.bias;
    // The object of each batch and its stable id, folded as scene/gpu.cpp does.
    std::vector<uint32_t> id_of_batch(stream.batches.size(), 0);
    for (const scene::Object& o : frame.objects)
      for (uint32_t b = o.first_batch; b < o.first_batch + o.batch_count && b < id_of_batch.size(); ++b)
        id_of_batch[b] = uint32_t(o.id ^ (o.id >> 32));
    auto snapHash = [&](const std::array<float, 3>& p) {
      const int32_t qx = int32_t(std::floor(p[0] / dim_snap + 0.2718f)), qy = int32_t(std::floor(p[1] / dim_snap + 0.2718f)),
                    qz = int32_t(std::floor(p[2] / dim_snap + 0.2718f));
      return rsHash(uint32_t(qx) * 0x8da6b343u ^ rsHash(uint32_t(qy) * 0xd8163841u ^ rsHash(uint32_t(qz) * 0xcb1ab31fu)));
    };
    const uint32_t dim_cls = classId({dim_color, dim_width, 0});
    for (uint32_t e = 0; e < frame.edges.size(); ++e) {
      if (!dimension_edges[e]) continue;
      const scene::Edge& ed = frame.edges[e];
      const uint32_t v = vertex_at[ed.location[0]];
      const uint32_t b = frame.vertices[v].batch;
      const scene::Transform& xf = proj.transformOf(v);
      // Object space: the inverse modelview of the eye-space ends.
      const auto& mv = xf.modelview;
      auto toObject = [&](const std::array<float, 3>& p) {
        // Rigid or affine modelview: solve M x = p - t with the 3x3 part.
        const double m[3][3] = {{mv[0], mv[4], mv[8]}, {mv[1], mv[5], mv[9]}, {mv[2], mv[6], mv[10]}};
        const double r[3] = {p[0] - mv[12], p[1] - mv[13], p[2] - mv[14]};
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        if (std::fabs(det) < 1e-30) return std::array<float, 3>{0, 0, 0};
        std::array<float, 3> x{};
        for (int c = 0; c < 3; ++c) {
          double mc[3][3];
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) mc[i][j] = j == c ? r[i] : m[i][j];
          const double dc = mc[0][0] * (mc[1][1] * mc[2][2] - mc[1][2] * mc[2][1]) - mc[0][1] * (mc[1][0] * mc[2][2] - mc[1][2] * mc[2][0]) +
                            mc[0][2] * (mc[1][0] * mc[2][1] - mc[1][1] * mc[2][0]);
          x[size_t(c)] = float(dc / det);
        }
        return x;
      };
      const auto& e0 = frame.locations[ed.location[0]];
      const auto& e1 = frame.locations[ed.location[1]];
      const auto p0 = toObject(e0), p1 = toObject(e1);
      const uint32_t h = rsHash((snapHash(p0) + snapHash(p1)) ^ rsHash(id_of_batch[b] + 0x68e31da4u));
      const float olen = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) + (p1[2] - p0[2]) * (p1[2] - p0[2]));
      if (!(olen >= dim_min_length && rsHash01(h) < dim_fraction)) continue;
      // Only edges with a face toward the viewer.
      const V3 mid = {0.5 * (e0[0] + e1[0]), 0.5 * (e0[1] + e1[1]), 0.5 * (e0[2] + e1[2])};
      const V3 view = isOrtho(xf) ? V3{0, 0, 1} : normalized({-mid[0], -mid[1], -mid[2]});
      if (ed.face_count == 0) continue;
      const uint32_t f0 = frame.edge_faces[ed.first_face];
      const V3 n0 = toV3(frame.face_normals[f0]);
      V3 n1 = {0, 0, 0};
      const bool two = ed.face_count == 2;
      if (two) {
        const uint32_t f1 = frame.edge_faces[ed.first_face + 1];
        auto dirOf = [&](uint32_t t) {
          for (int k = 0; k < 3; ++k) {
            const uint32_t a = frame.vertices[frame.triangles[t].v[size_t(k)]].location;
            const uint32_t c = frame.vertices[frame.triangles[t].v[size_t((k + 1) % 3)]].location;
            if (a == ed.location[0] && c == ed.location[1]) return 1;
            if (a == ed.location[1] && c == ed.location[0]) return -1;
          }
          return 0;
        };
        const double sign = dirOf(f0) == dirOf(f1) ? -1 : 1;
        const V3 m = toV3(frame.face_normals[f1]);
        n1 = {sign * m[0], sign * m[1], sign * m[2]};
      }
      if (dot3(n0, view) <= 0 && !(two && dot3(n1, view) > 0)) continue;
      const D4 A = Projector::clip(xf, toV3(e0)), B = Projector::clip(xf, toV3(e1));
      if (nearDistance(A) < 0 || nearDistance(B) < 0 || A[3] <= 0 || B[3] <= 0) continue;
      const P3 sa = proj.target(xf, A), sb = proj.target(xf, B);
      const float dx = sb[0] - sa[0], dy = sb[1] - sa[1], len = std::hypot(dx, dy);
      // The shader's pixel constants are target pixels (no rsPixelScale).
      if (len < dim_min_pixels) continue;
      const float dirx = dx / len, diry = dy / len, sidex = -diry, sidey = dirx;
      const V3 nrm = two ? V3{n0[0] + n1[0], n0[1] + n1[1], n0[2] + n1[2]} : n0;
      const double s = 0.1 * std::max(std::fabs(mid[2]), 1e-3);
      const D4 cm = Projector::clip(xf, mid), cn = Projector::clip(xf, {mid[0] + nrm[0] * s, mid[1] + nrm[1] * s, mid[2] + nrm[2] * s});
      float toward = 0;
      if (cm[3] > 0 && cn[3] > 0) {
        const P3 pm = proj.target(xf, cm), pn = proj.target(xf, cn);
        toward = (pn[0] - pm[0]) * sidex + (pn[1] - pm[1]) * sidey;
      }
      if (std::fabs(toward) < 1e-3f) toward = (h & 1u) == 0 ? 1.0f : -1.0f;
      const float ox = sidex * (toward > 0 ? 1.0f : -1.0f), oy = sidey * (toward > 0 ? 1.0f : -1.0f);
      auto at = [](const P3& p, float dxp, float dyp) { return P3{p[0] + dxp, p[1] + dyp, p[2]}; };
      const P3 da = at(sa, ox * dim_offset, oy * dim_offset), db = at(sb, ox * dim_offset, oy * dim_offset);
      float slx = dirx + ox, sly = diry + oy;
      const float sl = std::hypot(slx, sly);
      slx = slx / sl * dim_tick, sly = sly / sl * dim_tick;
      const std::array<std::array<P3, 2>, 5> strokes = {{
          {da, db},
          {at(sa, ox * dim_gap, oy * dim_gap), at(da, ox * dim_overshoot, oy * dim_overshoot)},
          {at(sb, ox * dim_gap, oy * dim_gap), at(db, ox * dim_overshoot, oy * dim_overshoot)},
          {at(da, -slx, -sly), at(da, slx, sly)},
          {at(db, -slx, -sly), at(db, slx, sly)},
      }};
      for (const auto& st : strokes) {
        for (const Run& r : visibleRuns(depth, toBuf(st[0]), toBuf(st[1]), options.sample_step, dim_bias, min_run, max_gap)) {
          const P3 pa = {st[0][0] + r.t0 * (st[1][0] - st[0][0]), st[0][1] + r.t0 * (st[1][1] - st[0][1]), 0};
          const P3 pb = {st[0][0] + r.t1 * (st[1][0] - st[0][0]), st[0][1] + r.t1 * (st[1][1] - st[0][1]), 0};
          art.lines.push_back({{toOut(pa), toOut(pb)}, false, classes[dim_cls].color, classes[dim_cls].width});
          ++art.stats.segments;
          ++art.stats.runs;
        }
      }
    }
  }
  art.stats.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return true;
}

namespace {

void drawArt(cairo_t* cr, const VectorArt& art) {
  cairo_set_source_rgba(cr, art.background[0], art.background[1], art.background[2], art.background[3]);
  cairo_paint(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  auto stroke = [&](const Polyline& l) {
    if (l.points.size() < 2) return;
    cairo_move_to(cr, l.points[0][0], l.points[0][1]);
    for (size_t i = 1; i < l.points.size(); ++i) cairo_line_to(cr, l.points[i][0], l.points[i][1]);
    if (l.closed) cairo_close_path(cr);
    cairo_set_source_rgba(cr, l.color[0], l.color[1], l.color[2], l.color[3]);
    cairo_set_line_width(cr, l.width);
    cairo_stroke(cr);
  };
  for (const Polyline& l : art.under) stroke(l);
  // Antialiased fills of abutting polygons leave hairline cracks where the
  // background shows through both half-covered edge pixels. Each polygon is
  // also stroked with a line of its own colour one pixel wide (0.7 still
  // lets the far surface show along the seams of thin fan triangles), which
  // closes the cracks and keeps the edges smooth (antialias NONE closes them too, but
  // staircases every silhouette of the rasterized file).
  cairo_set_line_width(cr, 1.0);
  for (const Polygon& p : art.polygons) {
    if (p.points.size() < 3) continue;
    cairo_move_to(cr, p.points[0][0], p.points[0][1]);
    for (size_t i = 1; i < p.points.size(); ++i) cairo_line_to(cr, p.points[i][0], p.points[i][1]);
    cairo_close_path(cr);
    cairo_set_source_rgba(cr, p.color[0], p.color[1], p.color[2], p.color[3]);
    cairo_fill_preserve(cr);
    cairo_stroke(cr);
  }
  for (const Polyline& l : art.lines) stroke(l);
}

}  // namespace

bool writeVectorArt(const VectorArt& art, const std::string& path, Format format, std::string& error) {
  if (art.width == 0 || art.height == 0) {
    error = "empty picture";
    return false;
  }
  cairo_surface_t* surface = nullptr;
  switch (format) {
    case Format::Svg:
      surface = cairo_svg_surface_create(path.c_str(), art.width, art.height);
      // Pixels, not cairo's default points: viewers then show it at the
      // raster image's size (rsvg-convert reads pt at 96 dpi, 4/3 larger).
      cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PX);
      break;
    case Format::Pdf: surface = cairo_pdf_surface_create(path.c_str(), art.width, art.height); break;
    case Format::Unknown: surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, int(art.width), int(art.height)); break;
    default: error = "not a vector format"; return false;
  }
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    error = path + ": " + cairo_status_to_string(cairo_surface_status(surface));
    cairo_surface_destroy(surface);
    return false;
  }
  cairo_t* cr = cairo_create(surface);
  drawArt(cr, art);
  cairo_status_t st = cairo_status(cr);
  cairo_destroy(cr);
  if (st == CAIRO_STATUS_SUCCESS && format == Format::Unknown) st = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_finish(surface);
  if (st == CAIRO_STATUS_SUCCESS) st = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    error = path + ": " + cairo_status_to_string(st);
    return false;
  }
  return true;
}

bool exportVector(const scene::Stream& stream, const styles::Style& style, const VectorOptions& options,
                  double crease_degrees, const std::string& path, Format format, VectorStats& stats,
                  std::string& error) {
  scene::BuildOptions bo;
  bo.needs = scene::kNeedAll;
  bo.crease_degrees = crease_degrees;
  scene::Frame frame;
  scene::buildFrame(stream, bo, frame);
  VectorArt art;
  if (!buildVectorArt(stream, frame, style, options, art, error)) return false;
  if (!writeVectorArt(art, path, format, error)) return false;
  stats = art.stats;
  return true;
}

}  // namespace restyle::exporter
