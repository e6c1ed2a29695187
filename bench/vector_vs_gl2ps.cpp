// Vector art against gl2ps (issue 7): the same captured frame written as
// SVG and PDF by `restyle export` (export/vector.h) and by gl2ps, which
// captures through GL feedback. For gl2ps the frame's triangles are replayed
// into an OSMesa context between gl2psBeginPage and gl2psEndPage, each
// filled flat (its colour or material diffuse times a diffuse term of the
// key light) and drawn again in GL_LINE polygon mode, black, as a gl2ps
// user draws a shaded model with its wireframe; the program's culling as
// it had it, and the program's own lines as GL lines. Printed: a markdown
// table of file size, time (median of --reps, the whole export: frame
// build, projection, sort, writing) and
// the straight line segments stroked in each SVG (counted in the file:
// cairo's stroked <path>s without fill, gl2ps's <line>s and stroked
// <polyline>/<polygon>s).
//
//   restyle_bench_vector [--reps N] [--out DIR] [FILE.rsf ...]
//     default: the demo frame and the glxgears frame of tests/golden/scenes
#include <GL/gl.h>
#include <GL/osmesa.h>
#include <gl2ps.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "export/vector.h"
#include "scene/rsf.h"

namespace fs = std::filesystem;
namespace ex = restyle::exporter;
using restyle::scene::Frame;
using restyle::scene::Stream;

namespace {

double now() { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Straight stroked segments in an SVG file, as cairo and gl2ps write them.
uint64_t strokedSegments(const std::string& svg) {
  uint64_t n = 0;
  static const std::regex element(R"(<(path|line|polyline|polygon)\b([^>]*)>)");
  static const std::regex dattr(R"(\bd=\"([^\"]*)\")"), pattr(R"(\bpoints=\"([^\"]*)\")");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), element); it != std::sregex_iterator(); ++it) {
    const std::string kind = (*it)[1], attrs = (*it)[2];
    const bool stroked = attrs.find("stroke=\"none\"") == std::string::npos &&
                         (attrs.find("stroke=") != std::string::npos || attrs.find("stroke:") != std::string::npos);
    const bool filled = !(attrs.find("fill=\"none\"") != std::string::npos || attrs.find("fill:none") != std::string::npos);
    if (kind == "line") {
      ++n;
      continue;
    }
    // A filled polygon stroked in its own colour (cairo's crack filler)
    // draws no line of the picture.
    if (!stroked || filled) continue;
    std::smatch m;
    if (kind == "path" && std::regex_search(attrs, m, dattr)) {
      const std::string d = m[1];
      n += uint64_t(std::count(d.begin(), d.end(), 'L')) + uint64_t(std::count(d.begin(), d.end(), 'Z'));
    } else if (std::regex_search(attrs, m, pattr)) {
      std::istringstream s(m[1].str());
      std::string tok;
      uint64_t pts = 0;
      while (s >> tok) ++pts;
      if (pts > 1) n += pts - 1 + (kind == "polygon" ? 1 : 0);
    }
  }
  return n;
}

std::array<uint32_t, 2> windowOf(const Stream& s) {
  int32_t w = 0, h = 0;
  for (const auto& t : s.transforms) {
    w = std::max(w, t.viewport[0] + t.viewport[2]);
    h = std::max(h, t.viewport[1] + t.viewport[3]);
  }
  if (w <= 0 || h <= 0) return {640, 480};
  return {uint32_t(w), uint32_t(h)};
}

// The frame's triangles into GL: flat fill, then the same triangles as lines.
void replay(const Stream& s, const Frame& f) {
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_LIGHTING);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();  // the Frame's locations are in eye space
  const float light[3] = {0.40f / 1.0097f, 0.55f / 1.0097f, 0.73f / 1.0097f};
  for (int pass = 0; pass < 2; ++pass) {
    glPolygonMode(GL_FRONT_AND_BACK, pass == 0 ? GL_FILL : GL_LINE);
    if (pass == 0) {
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1, 1);
      gl2psEnable(GL2PS_POLYGON_OFFSET_FILL);
    }
    uint32_t current = ~0u;
    bool open = false;
    for (uint32_t t = 0; t < f.triangles.size(); ++t) {
      const auto& tr = f.triangles[t];
      if (tr.flags & restyle::scene::kTriangleDegenerate) continue;
      const auto& v0 = f.vertices[tr.v[0]];
      const auto& b = s.batches[v0.batch];
      if (v0.batch != current) {
        if (open) glEnd();
        current = v0.batch;
        const auto& xf = s.transforms[b.transform];
        const auto& st = s.states[b.state];
        glViewport(xf.viewport[0], xf.viewport[1], xf.viewport[2], xf.viewport[3]);
        glDepthRange(xf.depth_range[0], xf.depth_range[1]);
        glMatrixMode(GL_PROJECTION);
        glLoadMatrixf(xf.projection.data());
        glMatrixMode(GL_MODELVIEW);
        if (st.enables & restyle::scene::kEnableCullFace) {
          glEnable(GL_CULL_FACE);
          glCullFace(st.cull_face_mode);
          glFrontFace(st.front_face);
        } else {
          glDisable(GL_CULL_FACE);
        }
        glBegin(GL_TRIANGLES);
        open = true;
      }
      if (pass == 0) {
        const auto& st = s.states[b.state];
        std::array<float, 4> c = v0.color != restyle::scene::kNone ? f.colors[v0.color] : std::array<float, 4>{1, 1, 1, 1};
        if ((st.enables & restyle::scene::kEnableLighting) && !(st.enables & restyle::scene::kEnableColorMaterial))
          c = st.material[0].diffuse;
        const auto& n = f.face_normals[t];
        const float d = 0.35f + 0.65f * std::fabs(n[0] * light[0] + n[1] * light[1] + n[2] * light[2]);
        glColor4f(c[0] * d, c[1] * d, c[2] * d, 1);
      } else {
        glColor4f(0, 0, 0, 1);
      }
      for (uint32_t v : tr.v) glVertex3fv(f.locations[f.vertices[v].location].data());
    }
    if (open) glEnd();
    if (pass == 0) {
      glDisable(GL_POLYGON_OFFSET_FILL);
      gl2psDisable(GL2PS_POLYGON_OFFSET_FILL);
    }
  }
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  // The program's own lines (the demo's floor grid), black.
  glColor4f(0, 0, 0, 1);
  uint32_t current = ~0u;
  bool open = false;
  for (const auto& sg : f.segments) {
    const auto& v0 = f.vertices[sg.v[0]];
    if (v0.batch != current) {
      if (open) glEnd();
      current = v0.batch;
      const auto& xf = s.transforms[s.batches[v0.batch].transform];
      glViewport(xf.viewport[0], xf.viewport[1], xf.viewport[2], xf.viewport[3]);
      glMatrixMode(GL_PROJECTION);
      glLoadMatrixf(xf.projection.data());
      glMatrixMode(GL_MODELVIEW);
      glBegin(GL_LINES);
      open = true;
    }
    for (uint32_t v : sg.v) glVertex3fv(f.locations[f.vertices[v].location].data());
  }
  if (open) glEnd();
}

bool gl2psWrite(const Stream& s, const Frame& f, const fs::path& path, GLint format, GLint sort) {
  const auto win = windowOf(s);
  GLint viewport[4] = {0, 0, GLint(win[0]), GLint(win[1])};
  FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp) return false;
  glClearColor(1, 1, 1, 1);  // gl2ps's background (GL2PS_DRAW_BACKGROUND) is the clear colour at BeginPage
  GLint buffer = 0, state = GL2PS_OVERFLOW;
  while (state == GL2PS_OVERFLOW) {
    buffer += 8 << 20;
    std::rewind(fp);
    gl2psBeginPage("restyle bench", "restyle_bench_vector", viewport, format, sort,
                   GL2PS_SILENT | GL2PS_SIMPLE_LINE_OFFSET | GL2PS_BEST_ROOT | GL2PS_DRAW_BACKGROUND |
                       (sort == GL2PS_BSP_SORT ? GL2PS_OCCLUSION_CULL : 0),
                   GL_RGBA, 0, nullptr, 0, 0, 0, buffer, fp, path.c_str());
    replay(s, f);
    state = gl2psEndPage();
  }
  std::fclose(fp);
  return state == GL2PS_SUCCESS;
}

struct Row {
  std::string scene, writer, format;
  uint64_t bytes = 0, segments = 0;
  double ms = 0;
  bool has_segments = false;
};

}  // namespace

int main(int argc, char** argv) {
  int reps = 3;
  fs::path out = "bench-vector-out";
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--help" || a == "-h") {
      std::printf("usage: restyle_bench_vector [--reps N] [--out DIR] [FILE.rsf ...]\n");
      return 0;
    } else files.push_back(a);
  }
  if (files.empty())
    files = {std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/demo.rsf",
             std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/gears.rsf"};
  fs::create_directories(out);
  std::vector<Row> rows;
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> pixels;
  for (const std::string& file : files) {
    std::vector<Stream> frames;
    std::string error;
    if (!restyle::scene::loadCapture(file, frames, error) || frames.empty()) {
      std::fprintf(stderr, "restyle_bench_vector: %s: %s\n", file.c_str(), error.empty() ? "no frames" : error.c_str());
      return 1;
    }
    const Stream& s = frames[0];
    const std::string name = fs::path(file).stem().string();
    for (const char* style_name : {"wireframe-features", "toon"}) {
      restyle::styles::Style style;
      restyle::styles::LoadError le;
      if (!restyle::styles::loadStyle(std::string(RESTYLE_SOURCE_DIR) + "/styles/" + style_name + ".toml",
                                      {std::string(RESTYLE_SOURCE_DIR) + "/shaders"}, style, le)) {
        std::fprintf(stderr, "restyle_bench_vector: %s\n", le.str().c_str());
        return 1;
      }
      for (ex::Format fmt : {ex::Format::Svg, ex::Format::Pdf}) {
        const fs::path p = out / (name + "-restyle-" + style_name + "." + ex::formatName(fmt));
        std::vector<double> ms;
        ex::VectorStats stats;
        for (int r = 0; r < reps; ++r) {
          const double t0 = now();
          if (!ex::exportVector(s, style, {}, 60.0, p, fmt, stats, error)) {
            std::fprintf(stderr, "restyle_bench_vector: %s\n", error.c_str());
            return 1;
          }
          ms.push_back(now() - t0);
        }
        Row row{name, std::string("restyle ") + style_name, ex::formatName(fmt), fs::file_size(p), 0, median(ms)};
        if (fmt == ex::Format::Svg) row.segments = strokedSegments(readFile(p)), row.has_segments = true;
        rows.push_back(row);
      }
    }
    const auto win = windowOf(s);
    if (!ctx) ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    pixels.assign(size_t(win[0]) * win[1] * 4, 0);
    if (!ctx || !OSMesaMakeCurrent(ctx, pixels.data(), GL_UNSIGNED_BYTE, GLsizei(win[0]), GLsizei(win[1]))) {
      std::fprintf(stderr, "restyle_bench_vector: OSMesa context failed\n");
      return 1;
    }
    for (GLint sort : {GL2PS_SIMPLE_SORT, GL2PS_BSP_SORT}) {
      for (GLint fmt : {GL2PS_SVG, GL2PS_PDF}) {
        const std::string sort_name = sort == GL2PS_SIMPLE_SORT ? "simple" : "bsp";
        const fs::path p = out / (name + "-gl2ps-" + sort_name + (fmt == GL2PS_SVG ? ".svg" : ".pdf"));
        std::vector<double> ms;
        for (int r = 0; r < reps; ++r) {
          const double t0 = now();
          // The frame build is part of the export, as in restyle's time.
          Frame f;
          restyle::scene::BuildOptions bo;
          bo.needs = restyle::scene::kNeedFaceNormals;
          restyle::scene::buildFrame(s, bo, f);
          if (!gl2psWrite(s, f, p, fmt, sort)) {
            std::fprintf(stderr, "restyle_bench_vector: gl2ps failed on %s\n", p.c_str());
            return 1;
          }
          ms.push_back(now() - t0);
        }
        Row row{name, "gl2ps " + sort_name + (sort == GL2PS_BSP_SORT ? " + occlusion cull" : ""),
                fmt == GL2PS_SVG ? "svg" : "pdf", fs::file_size(p), 0, median(ms)};
        if (fmt == GL2PS_SVG) row.segments = strokedSegments(readFile(p)), row.has_segments = true;
        rows.push_back(row);
      }
    }
  }
  if (ctx) OSMesaDestroyContext(ctx);
  std::printf("| scene | writer | format | size (KiB) | time (ms) | line segments |\n");
  std::printf("|---|---|---|---:|---:|---:|\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %s | %.1f | %.1f | %s |\n", r.scene.c_str(), r.writer.c_str(), r.format.c_str(),
                double(r.bytes) / 1024.0, r.ms, r.has_segments ? std::to_string(r.segments).c_str() : "");
  return 0;
}
