// A Style: what a style file (TOML) declares, validated and resolved, ready
// for vk/ to build pipelines from. Plain data; no Vulkan or GL types.
//
// The file format (styles/README.md documents it for style authors):
//
//   name = "toon"                          # required; [a-z0-9-]+
//   description = "One line."              # required
//   background = [1.0, 1.0, 1.0, 1.0]      # clear colour, RGBA; default opaque white;
//                                          # "program": the program's own glClearColor
//   needs = ["smooth_normals"]             # extra scene steps (scene::needName names)
//
//   [params]                               # values the shaders read by name
//   width = { type = "float", default = 2.0, min = 0.5, max = 20.0, description = "..." }
//   ink   = { type = "color", default = [0.0, 0.0, 0.0, 1.0] }
//   tones = { type = "int", default = 3, min = 2, max = 8 }
//   types: float, int, bool, vec2, vec3, vec4, color (= vec4 in [0, 1])
//
//   [textures]                             # generated at load; no binary assets
//   ramp  = { kind = "ramp", colors = [[0.2,0.2,0.2,1], [1,1,1,1]], size = 256, filter = "nearest" }
//   tam   = { kind = "tam", tones = 6, size = 256, seed = 7 }     # sampler2DArray, mipmapped
//   paper = { kind = "paper", size = 512, seed = 3, strength = 0.5 }
//
//   [[pass]]                               # drawn in order
//   name = "fill"
//   source = "triangles"                   # triangles | edges | lines | points | fullscreen
//   vertex = "toon.vert"                   # relative to the style file, then to the shader dirs
//   geometry = "outline.geom"              # optional
//   fragment = "toon.frag"
//   edges = ["silhouette", "crease"]       # source = "edges" only (required there), or "all"
//   classify = "cpu"                       # edges: silhouettes decided on the CPU (only flagged
//                                          # edges drawn) or "gpu" (every edge drawn, the
//                                          # geometry shader decides from the face normals)
//   depth_test = true  depth_write = true  depth_bias = 0.0   # bias: window-depth units toward the eye
//   blend = "none"                         # none | alpha | add | multiply
//   cull = "none"                          # none | back | front
//   repeat = 1                             # instances (gl_InstanceIndex), 1..16
//   silhouettes = "smooth"                 # triangles only: draw each triangle's piece of the smooth
//                                          # silhouette n.v = 0 (Hertzmann & Zorin 2000) as a line;
//                                          # vertex and geometry default to smooth_silhouette.*
//   target = "gbuffer"                     # triangles only: draw into the G-buffer (eye-space normal,
//                                          # linear depth) that later fullscreen passes read as rsGBuffer
//
// Unknown keys, wrong types, values out of range, missing files and
// duplicate names are errors reported as "file:line: message".
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace restyle::styles {

enum class ParamType : uint8_t { Float, Int, Bool, Vec2, Vec3, Vec4, Color };

struct Param {
  std::string name;  // a GLSL identifier, not starting with "rs" or "gl_"
  ParamType type = ParamType::Float;
  std::array<float, 4> value{};  // the default; ints and bools as floats
  std::array<float, 4> min{}, max{};
  bool has_min = false, has_max = false;
  std::string description;
  int line = 0;
};

enum class TextureKind : uint8_t { Ramp, ToneArtMap, Paper };

struct TextureSpec {
  std::string name;  // the GLSL sampler's name
  TextureKind kind = TextureKind::Ramp;
  std::vector<std::array<float, 4>> colors;  // ramp: two or more, spread evenly
  uint32_t size = 256;                       // ramp: width; tam, paper: width = height (power of two)
  uint32_t tones = 6;                        // tam: layers, lightest first
  uint32_t seed = 1;
  float strength = 0.5f;                     // paper: grain contrast
  bool nearest = false;                      // filter = "nearest" (ramp default) or "linear"
  int line = 0;
};

// An image generated from a TextureSpec: RGBA8 texels, level 0 first, each
// level holding `layers` images of (width >> level) x (height >> level).
struct TextureImage {
  uint32_t width = 0, height = 0, layers = 1;
  std::vector<std::vector<uint8_t>> levels;
  bool array = false;  // sampler2DArray (tam) rather than sampler2D
};

enum class Source : uint8_t { Triangles, Edges, Lines, Points, Fullscreen };
enum class Blend : uint8_t { None, Alpha, Add, Multiply };
enum class Cull : uint8_t { None, Back, Front };

// A slope-scaled depth offset (as glPolygonOffset(factor, 0)), in pixels of
// the program's window: constant + the sum of coef * the float param in
// slot `param` (Style::params order), evaluated at every frame with the
// params' current values.
struct DepthSlope {
  bool set = false;
  float constant = 0;
  struct Term {
    uint32_t param = 0;
    float coef = 1;
  };
  std::vector<Term> terms;
  float pixels(const std::vector<std::array<float, 4>>& values) const {
    float px = constant;
    for (const Term& t : terms) px += t.coef * (t.param < values.size() ? values[t.param][0] : 0.0f);
    return px;
  }
};

struct Pass {
  std::string name;
  Source source = Source::Triangles;
  std::string vertex, geometry, fragment;  // absolute paths; geometry may be empty
  uint32_t edge_filter = 0;                // RS_EDGE_* bits (shaders/frame_layout.h); an edge is drawn
                                           // when flags & edge_filter != 0; all_edges overrides
  bool all_edges = false;
  bool classify_gpu = false;
  bool depth_test = true, depth_write = true;
  float depth_bias = 0;
  DepthSlope depth_slope;                  // depth_slope
  Blend blend = Blend::None;
  Cull cull = Cull::None;
  uint32_t repeat = 1;
  bool smooth_silhouettes = false;         // silhouettes = "smooth"
  bool target_gbuffer = false;             // target = "gbuffer"
  // program_textures = true (triangle and point passes): the pass samples
  // the program's textures (rsProgramTexel, rsTextureEnv): its triangles
  // are drawn in the program's order, in runs of one texture and state
  // each (scene::ProgramRun).
  bool program_textures = false;
  int line = 0;
};

struct Style {
  std::string name, description;
  std::string file;                    // absolute path of the style file
  std::array<float, 4> background{1, 1, 1, 1};
  bool background_program = false;     // clear to the Stream's clear_color when it has one
  std::vector<Param> params;           // sorted by name
  std::vector<TextureSpec> textures;   // sorted by name
  std::vector<Pass> passes;            // in file order
  uint32_t needs = 0;                  // scene::Need bits, closed (scene::closeNeeds)
  // Whether a pass draws into the G-buffer (then the renderer keeps one and
  // the other passes can sample it).
  bool usesGBuffer() const {
    for (const Pass& p : passes)
      if (p.target_gbuffer) return true;
    return false;
  }
};

struct LoadError {
  std::string file;
  int line = 0;  // 0 when the error is about the file as a whole
  std::string message;
  std::string str() const;  // "file:line: message" (or "file: message")
};

// Loads and validates the style file at path. Relative shader paths are
// looked up beside the file, then in each of shader_dirs. Returns false and
// fills error with the first problem found; style is untouched then.
bool loadStyle(const std::string& path, const std::vector<std::string>& shader_dirs, Style& style,
               LoadError& error);

// The needs a style's passes imply (triangles: locations, vertex and face
// normals; edges: edges plus silhouettes / creases per the filter and the
// classify mode; the file's `needs`), closed.
uint32_t deriveNeeds(const Style& style, uint32_t extra_needs);

// Generates the texels of a texture: a ramp (colors spread evenly, one row),
// a tonal art map after Praun et al. 2001 (tones layers, each level of the
// mip chain drawn with strokes of the same pixel width so density holds
// across scales, and each tone's strokes a superset of the lighter tone's),
// or paper grain (tileable value noise). Deterministic for a given seed.
TextureImage generateTexture(const TextureSpec& spec);

// The GLSL type and the expression a shader reads a param through, with the
// param at slot i of the param block (vec4 rs_params[]).
std::string paramGlslExpression(const Param& p, uint32_t slot);

// Built-in styles: the directory their files are in (the source tree's
// styles/ when run from a build tree, else the installed share dir) and
// the names, in the order `restyle styles` lists them.
std::string builtinStyleDir();
std::vector<std::string> builtinStyleNames();
// A built-in name or a path; "" when neither exists.
std::string resolveStylePath(const std::string& name_or_path);

}  // namespace restyle::styles
