// The Stream: one frame of a GL program's geometry, as intercept/ hands it on.
//
// Plain data, no GL or Vulkan types (DESIGN.md, "The Stream"). A Stream is a
// list of batches; each batch is already decomposed to points, line segments
// or triangles, its vertex attributes are floats, interleaved in one pool, and
// it refers to the transform (matrices, viewport, depth range) and the render
// state that were in force when it was drawn. A test can build a Stream by
// hand; scene/rsf.h saves and loads them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace restyle::scene {

enum class Primitive : uint8_t { Points = 0, Lines = 1, Triangles = 2 };
constexpr uint32_t kPrimitiveCount = 3;

// Vertex attributes a batch may carry, as bits of Batch::attribs. Position is
// always present. Each attribute is present only if the program gave it.
enum Attrib : uint32_t {
  kAttribNormal = 1u << 0,          // 3 floats
  kAttribColor = 1u << 1,           // 4 floats, RGBA
  kAttribSecondaryColor = 1u << 2,  // 3 floats
  kAttribEdgeFlag = 1u << 3,        // 1 float, 0 or 1
  kAttribTexCoord0 = 1u << 4,       // 4 floats (s t r q) per unit, units 0..7
};
constexpr uint32_t kMaxTexUnits = 8;
constexpr uint32_t kAttribTexCoordMask = 0xffu << 4;
constexpr uint32_t kAttribAllMask = 0xfffu;
constexpr uint32_t attribTexCoord(uint32_t unit) { return kAttribTexCoord0 << unit; }

// Where each attribute sits inside one interleaved vertex (in floats).
// Order: position(4), normal(3), color(4), secondary(3), edge flag(1),
// texcoords(4 each, ascending unit). Absent attributes take no room.
struct VertexLayout {
  uint32_t stride = 4;
  int32_t normal = -1, color = -1, secondary_color = -1, edge_flag = -1;
  std::array<int32_t, kMaxTexUnits> texcoord{-1, -1, -1, -1, -1, -1, -1, -1};
};
// Computes the layout for a set of attribute bits (any subset of kAttribAllMask).
VertexLayout layoutOf(uint32_t attribs);

enum class SourceKind : uint8_t { Immediate = 0, ClientArray = 1, BufferObject = 2, DisplayList = 3 };
constexpr uint32_t kSourceKindCount = 4;

// Where a batch came from, for caching across frames: a display list's id and
// version, or a buffer object's id and version (the vertex buffer; 0 when the
// vertices came from client memory). Immediate mode and client arrays have id 0.
// A batch captured after a vertex stage (eye_space other than FixedFunction)
// has its draw's identity as id (program, vertex arrays, call arguments) and
// the hash of the draw's input vertex data when first seen as version, kind
// BufferObject (ClientArray where some of its data came from client memory).
struct Source {
  SourceKind kind = SourceKind::Immediate;
  uint32_t id = 0;
  uint32_t version = 0;
  bool operator==(const Source&) const = default;
};

// Matrices (column-major, as GL stores them), viewport and depth range.
struct Transform {
  std::array<float, 16> modelview{};
  std::array<float, 16> projection{};
  std::array<int32_t, 4> viewport{};  // x, y, width, height
  std::array<float, 2> depth_range{0.0f, 1.0f};
  bool operator==(const Transform&) const = default;
};

struct LightState {
  std::array<float, 4> ambient{0, 0, 0, 1};
  std::array<float, 4> diffuse{0, 0, 0, 1};
  std::array<float, 4> specular{0, 0, 0, 1};
  std::array<float, 4> position{0, 0, 1, 0};        // eye space (modelview at glLight time)
  std::array<float, 4> spot_direction{0, 0, -1, 0};  // eye space, w unused
  float spot_exponent = 0, spot_cutoff = 180;
  float constant_attenuation = 1, linear_attenuation = 0, quadratic_attenuation = 0;
  bool operator==(const LightState&) const = default;
};

struct MaterialState {
  std::array<float, 4> ambient{0.2f, 0.2f, 0.2f, 1};
  std::array<float, 4> diffuse{0.8f, 0.8f, 0.8f, 1};
  std::array<float, 4> specular{0, 0, 0, 1};
  std::array<float, 4> emission{0, 0, 0, 1};
  float shininess = 0;
  bool operator==(const MaterialState&) const = default;
};

// Bits of RenderState::enables.
enum Enable : uint32_t {
  kEnableLighting = 1u << 0,
  kEnableColorMaterial = 1u << 1,
  kEnableCullFace = 1u << 2,
  kEnableDepthTest = 1u << 3,
  kEnableBlend = 1u << 4,
  kEnableNormalize = 1u << 5,
  kEnableRescaleNormal = 1u << 6,
  kEnableAlphaTest = 1u << 7,
  kEnableFog = 1u << 8,
  kEnablePolygonOffsetFill = 1u << 9,
  kEnableLineStipple = 1u << 10,
  kEnableLineSmooth = 1u << 11,
  kEnableTexGen = 1u << 12,  // any texture coordinate generation
};

// The fixed-function state that matters to styling. GL enum values are kept
// as the numbers GL uses (GL_FRONT = 0x0404, ...), so no GL header is needed.
struct RenderState {
  uint32_t enables = 0;                     // GL defaults: everything off
  uint32_t light_enables = 0;               // bit i: GL_LIGHTi
  std::array<LightState, 8> lights{};
  std::array<MaterialState, 2> material{};  // front, back
  std::array<float, 4> light_model_ambient{0.2f, 0.2f, 0.2f, 1};
  uint32_t light_model_two_side = 0, light_model_local_viewer = 0;
  uint32_t color_material_face = 0x0408;  // GL_FRONT_AND_BACK
  uint32_t color_material_mode = 0x1602;  // GL_AMBIENT_AND_DIFFUSE
  uint32_t shade_model = 0x1D01;          // GL_SMOOTH
  uint32_t front_face = 0x0901;           // GL_CCW
  uint32_t cull_face_mode = 0x0405;       // GL_BACK
  uint32_t polygon_mode_front = 0x1B02, polygon_mode_back = 0x1B02;  // GL_FILL
  uint32_t depth_func = 0x0201;           // GL_LESS
  uint32_t depth_mask = 1;
  uint32_t blend_src = 1, blend_dst = 0;  // GL_ONE, GL_ZERO
  float line_width = 1, point_size = 1;
  // Per texture unit: the enabled targets (bit 0 1D, 1 2D, 2 3D, 3 cube map)
  // and the texture bound to GL_TEXTURE_2D.
  std::array<uint32_t, kMaxTexUnits> texture_enables{};
  std::array<uint32_t, kMaxTexUnits> texture_2d{};
  // From rsf version 4 (older files load these as GL's defaults).
  std::array<uint32_t, kMaxTexUnits> texture_env_mode{0x2100, 0x2100, 0x2100, 0x2100,
                                                      0x2100, 0x2100, 0x2100, 0x2100};  // GL_MODULATE
  std::array<float, 4> texture_env_color{0, 0, 0, 0};  // GL_TEXTURE_ENV_COLOR (for GL_BLEND) of the last unit it was set on
  uint32_t alpha_func = 0x0207;                         // GL_ALWAYS
  float alpha_ref = 0;
  bool operator==(const RenderState&) const = default;
};
// The bytes of a RenderState in rsf files before version 4.
constexpr size_t kRenderStateSizeV3 = 1084;

// A texture a frame's batches sample (bound to GL_TEXTURE_2D on an enabled
// unit: stateTextureUnit), as the program's GL holds it at the frame's end: level 0 read back
// as RGBA8 (GL converts from whatever the program uploaded), its base
// internal format (texture environments depend on it) and sampling
// parameters. `version` is unique to one content of one texture within a
// process (and within a capture file): equal versions, equal texels.
struct ProgramTexture {
  uint32_t name = 0;                  // the GL texture name
  uint64_t version = 0;
  uint32_t base_format = 0x1908;      // GL_RGBA, GL_RGB, GL_ALPHA, GL_LUMINANCE, GL_LUMINANCE_ALPHA, GL_INTENSITY, GL_RED, GL_RG
  uint32_t width = 0, height = 0;
  uint32_t min_filter = 0x2702, mag_filter = 0x2601;  // GL_NEAREST_MIPMAP_LINEAR, GL_LINEAR
  uint32_t wrap_s = 0x2901, wrap_t = 0x2901;          // GL_REPEAT
  // width * height * 4 bytes, rows bottom first (GL's order), as the texture
  // environment sees them: luminance in R, G and B, intensity in all four.
  std::shared_ptr<const std::vector<uint8_t>> rgba;
  bool operator==(const ProgramTexture& o) const {
    return name == o.name && version == o.version && base_format == o.base_format && width == o.width &&
           height == o.height && min_filter == o.min_filter && mag_filter == o.mag_filter && wrap_s == o.wrap_s &&
           wrap_t == o.wrap_t && (rgba == o.rgba || (rgba && o.rgba && *rgba == *o.rgba));
  }
};
// The texture unit whose texture a styled frame samples for a state: the
// lowest with GL_TEXTURE_2D enabled and a texture bound (programs keep
// shadow or light maps on other units, often the lower ones, enabled only
// where they draw them), else 0.
uint32_t stateTextureUnit(const RenderState& r);
// The texture bound on that unit, or 0 (none enabled).
uint32_t stateTexture(const RenderState& r);
// "rgba", "rgb", "alpha", "luminance", "luminance_alpha", "intensity", "red", "rg" (else "0x....").
std::string textureFormatName(uint32_t base_format);

// How a batch's eye space was found: the fixed-function matrices, or for a
// draw captured after its vertex shader (intercept/glsl/) the projection
// among the program's uniforms, or one fitted to the clip positions with an
// assumed field of view (the positions are then exact on the screen, angles
// in eye space approximate), or none (clip space itself, the identity
// projection).
enum class EyeSpace : uint8_t { FixedFunction = 0, Uniform = 1, Fit = 2, Clip = 3 };
constexpr uint32_t kEyeSpaceCount = 4;
const char* eyeSpaceName(EyeSpace e);  // "fixed_function", "uniform", "fit", "clip"

// One run of primitives of one kind, drawn under one transform and state.
// Vertex data: vertex_count * layoutOf(attribs).stride floats in
// Stream::data from data_offset. Indices: index_count entries in
// Stream::indices from index_offset, relative to the batch's first vertex,
// 1/2/3 per point/segment/triangle, in the winding GL gives them.
struct Batch {
  Primitive primitive = Primitive::Triangles;
  uint32_t attribs = 0;
  uint32_t vertex_count = 0;
  uint32_t index_count = 0;
  uint64_t data_offset = 0;
  uint64_t index_offset = 0;
  uint32_t transform = 0;  // index into Stream::transforms
  uint32_t state = 0;      // index into Stream::states
  Source source;
  EyeSpace eye_space = EyeSpace::FixedFunction;
  // The depth layer: how many times the program cleared the depth buffer
  // during the frame before this batch (from rsf version 4; 0 before).
  uint16_t layer = 0;
};

// Why a frame ended.
enum class FrameEnd : uint8_t {
  SwapBuffers = 0, ReadPixels = 1, CopyPixels = 2, CopyTexImage = 3, Finish = 4, Exit = 5,
};
constexpr uint32_t kFrameEndCount = 6;
const char* frameEndName(FrameEnd e);

// Why a draw the program made is not in the Stream: the mirror records
// fixed-function geometry, and counts the draws it cannot record so that a
// frame with nothing of the program's scene is never shown over the program
// (emptyReason below; the presenters act on it).
enum class NotCaptured : uint8_t {
  ShaderProgram = 0,     // a GLSL program object was current
  ProgramPipeline = 1,   // a program pipeline object was bound
  ArbVertexProgram = 2,  // GL_VERTEX_PROGRAM_ARB was enabled
  DrawCommand = 3,       // a draw command the mirror does not record (instanced, base vertex, indirect, ...)
  Refused = 4,           // refused on purpose (RESTYLE_FAULT=refuse-draws, for tests)
};
constexpr uint32_t kNotCapturedCount = 5;
const char* notCapturedName(NotCaptured r);         // "shader_program", ...
const char* notCapturedDescription(NotCaptured r);  // "draws with GLSL programs", ...

struct Uncaptured {
  std::array<uint32_t, kNotCapturedCount> draws{};  // by NotCaptured
  uint64_t vertices = 0;  // the vertices (or indices) those draws asked for, instances not counted
  uint32_t total() const;
  bool operator==(const Uncaptured&) const = default;
};

// An allocator whose value-initialisation leaves trivial elements
// uninitialised: resize() on a vector with it grows without writing,
// for arrays that are filled right after (megabytes a frame).
template <typename T>
struct UninitAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = UninitAllocator<U>;
  };
  UninitAllocator() = default;
  template <typename U>
  UninitAllocator(const UninitAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <typename T>
using UninitVector = std::vector<T, UninitAllocator<T>>;

struct Stream {
  uint64_t frame = 0;    // the frame's number in its process, from 0
  uint32_t context = 0;  // which GL context drew it, numbered from 1 in creation order
  FrameEnd end = FrameEnd::SwapBuffers;
  // The colour the program cleared the frame to: cleared is true when it
  // called glClear with GL_COLOR_BUFFER_BIT during the frame, and
  // clear_color is then the glClearColor value (RGBA, clamped to [0, 1] as
  // GL does for fixed-point framebuffers) in force at the FIRST such clear
  // of the frame. Programs clear once per frame, before drawing; a later
  // clear of the same frame (a second colour, a sub-rectangle) is not
  // followed, nor are glScissor, glColorMask or the draw buffer, which may
  // limit what a clear touches. When cleared is false the frame's
  // background is whatever the framebuffer held, and clear_color is zero.
  // validate() holds both to this: components in [0, 1], zero unless cleared.
  std::array<float, 4> clear_color{0, 0, 0, 0};
  bool cleared = false;
  Uncaptured not_captured;  // the frame's draws that are not in its batches
  std::vector<Batch> batches;
  std::vector<Transform> transforms;
  std::vector<RenderState> states;
  // Grown without zero-filling: whoever grows them writes what they hold.
  UninitVector<float> data;
  UninitVector<uint32_t> indices;
  // The textures the states sample (stateTexture), one per name.
  std::vector<ProgramTexture> textures;

  // Empties the stream, keeping the capacity of its arrays for the next frame.
  void clear();
  size_t vertexCount() const;
  const float* vertices(const Batch& b) const { return data.data() + b.data_offset; }
  const uint32_t* batchIndices(const Batch& b) const { return indices.data() + b.index_offset; }
};

// Primitive counts per kind, vertex counts and sources of a stream.
struct StreamStats {
  uint64_t batches = 0, vertices = 0;
  std::array<uint64_t, kPrimitiveCount> primitives{};         // by Primitive
  std::array<uint64_t, kSourceKindCount> batches_by_source{};  // by SourceKind
  uint64_t distinct_transforms = 0, distinct_modelviews = 0, distinct_states = 0;
};
StreamStats statsOf(const Stream& s);

const char* primitiveName(Primitive p);
const char* sourceKindName(SourceKind k);

// Why the frame holds nothing of the program's scene to draw in its place,
// or "" when it does: no geometry at all, only draws that were not captured,
// or more vertices in draws not captured than in the batches (a styled image
// of the small part recorded would hide the rest of the program's). The
// text names what was not captured: "412 draws with GLSL programs were not
// captured".
std::string emptyReason(const Stream& s);
// "412 draws with GLSL programs, 3 draws with ..." ("" when none).
std::string describeNotCaptured(const Uncaptured& u);

// Checks that every offset, count, index and reference of the stream is in
// range; returns an empty string when it is, else the first problem found.
std::string validate(const Stream& s);

}  // namespace restyle::scene
