// Vector art of a styled frame (issue 7): the style's feature lines with
// their hidden parts removed, chained into long polylines, over the filled
// surfaces as flat-shaded polygons sorted back to front, on the style's
// background; written as SVG or PDF with cairo.
//
// How (vector.cpp, hidden_lines.cpp):
//  - every triangle is projected with its batch's projection, viewport and
//    depth range (as shaders/restyle.glsl rsPosition does), clipped at the
//    near plane, culled as the program culls, and rasterized into a CPU
//    depth buffer at the output size times `supersample`, its depth pushed
//    back by a slope-scaled offset as the style's fill shader does;
//  - each edge the style's edge passes select is sampled every
//    `sample_step` buffer pixels against that buffer and cut into visible
//    runs; runs ending on a shared welded location are chained greedily,
//    taking the straightest continuation at every junction;
//  - the surfaces become one polygon per triangle (coplanar neighbours
//    are not merged yet), painter-sorted by centroid depth as gl2ps's
//    SIMPLE_SORT does, with the style's flat shade computed on the CPU.
// Styles are programs (GLSL); the exporter reads what their passes declare
// (edge filters, depth bias) and their params (widths, colours), and knows
// the fill of the built-in fragment shaders by name (toon.frag: the ramp on
// n.l; ink_fill.frag: `fill`; blueprint_fill.frag: the sheet; any other:
// the program's fixed-function lit colour).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "export/export.h"
#include "scene/frame.h"
#include "scene/stream.h"
#include "styles/style.h"

namespace restyle::exporter {

using Color = std::array<float, 4>;  // RGBA in [0, 1]
using Point2 = std::array<float, 2>;

struct VectorOptions {
  uint32_t width = 0, height = 0;  // the output in pixels (= points); 0: the program's window
  uint32_t supersample = 2;        // depth buffer pixels per output pixel, each way (1..4)
  float sample_step = 0.25f;       // buffer pixels between the samples along an edge

};

// A stroked path, in output pixels (x right, y down).
struct Polyline {
  std::vector<Point2> points;
  bool closed = false;
  Color color{0, 0, 0, 1};
  float width = 1;
};

// A filled polygon, in output pixels; depth: window depth of its centroid.
struct Polygon {
  std::vector<Point2> points;
  Color color{1, 1, 1, 1};
  float depth = 0;
};

struct VectorStats {
  uint64_t edges = 0;        // edges (and program lines) the style's passes select
  uint64_t runs = 0;         // visible runs found on them
  uint64_t segments = 0;     // straight pieces of the polylines written
  uint64_t triangles = 0;    // surfaces drawn (not culled, in front)
  double ms = 0;             // buildVectorArt's time
};

struct VectorArt {
  uint32_t width = 0, height = 0;
  Color background{1, 1, 1, 1};
  std::vector<Polyline> under;     // drawn before the surfaces (blueprint's grid)
  std::vector<Polygon> polygons;   // back to front
  std::vector<Polyline> lines;     // feature lines, dimension lines
  VectorStats stats;
};

// ---- The pieces, exposed for tests ----

// Depth buffer in buffer pixels (x right, y up, pixel (i, j) covers
// [i, i+1) x [j, j+1)); cleared to 1 (the far plane).
class DepthBuffer {
 public:
  DepthBuffer(uint32_t width, uint32_t height);
  uint32_t width() const { return w_; }
  uint32_t height() const { return h_; }
  // Writes a triangle (x, y in buffer pixels, z window depth) at the pixel
  // centres it covers (top-left rule), depth-tested LESS; its depth is
  // pushed back by offset_pixels times its depth slope (|dz/dx| + |dz/dy|,
  // as fwidth), as glPolygonOffset(factor, 0) would.
  void triangle(const std::array<float, 3>& a, const std::array<float, 3>& b, const std::array<float, 3>& c,
                float offset_pixels);
  // The depth at a point (1 outside the buffer).
  float at(float x, float y) const;

 private:
  uint32_t w_, h_;
  std::vector<float> z_;
};

// A visible piece of a segment: parameters 0 <= t0 < t1 <= 1 along it.
struct Run {
  float t0 = 0, t1 = 1;
};
// The parts of segment a-b (buffer pixels and window depth) in front of the
// buffer: sampled every `step` pixels, a sample visible when its depth minus
// bias is at most the buffer's there. Runs shorter than min_run pixels are
// dropped and gaps shorter than max_gap pixels closed (buffer noise, not
// occlusion). Run ends lie half way between the last visible and the first
// hidden sample.
std::vector<Run> visibleRuns(const DepthBuffer& depth, const std::array<float, 3>& a, const std::array<float, 3>& b,
                             float step, float bias, float min_run = 0.5f, float max_gap = 1.0f);

// A run ready for chaining: its two ends in output pixels, each with the
// welded location it ends on (scene::kNone when the run ends at an
// occlusion or the near plane), and its line class (colour and width).
struct ChainPiece {
  std::array<Point2, 2> p;
  std::array<uint32_t, 2> location{scene::kNone, scene::kNone};
  uint32_t cls = 0;
};
struct Chain {
  std::vector<Point2> points;
  bool closed = false;
  uint32_t cls = 0;
};
// Chains pieces of one class meeting at a location into polylines: chains
// start at free ends and junctions (locations not met by exactly two
// pieces), then what is left (loops) anywhere; at each location the walk
// takes the unused piece that turns least. Each piece is used once.
std::vector<Chain> chainPieces(const std::vector<ChainPiece>& pieces);

// ---- The whole export ----

// Builds the vector art of a frame (built with at least locations, edges,
// face normals, silhouettes, creases and objects) in a style.
bool buildVectorArt(const scene::Stream& stream, const scene::Frame& frame, const styles::Style& style,
                    const VectorOptions& options, VectorArt& art, std::string& error);

// Writes art as SVG or PDF (format), or PNG through cairo's image surface
// (Format::Unknown with a .png path: for tests without rsvg-convert).
bool writeVectorArt(const VectorArt& art, const std::string& path, Format format, std::string& error);

// The export as `restyle export ... -o X.svg|.pdf` runs it: the stream
// built as a Frame (every step), drawn in the style and written. Fills stats.
bool exportVector(const scene::Stream& stream, const styles::Style& style, const VectorOptions& options,
                  double crease_degrees, const std::string& path, Format format, VectorStats& stats,
                  std::string& error);

}  // namespace restyle::exporter
