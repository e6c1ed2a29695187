// The state mirror: per GL context, what shapes geometry, and the Stream of
// the frame being drawn.
//
// Hooks forward each call to the real GL first, then tell the mirror. The
// mirror never calls GL (so glGetError and every result stay the program's
// own) except for two queries right after a context is first made current.
// It checks every argument as GL would and records nothing GL rejects; it
// reads client memory only where GL reads it, and buffer objects only from
// its own bounds-checked shadow copies.
//
// Commands that GL compiles into display lists go through Context::call(),
// which records them into the list being compiled and/or executes them; a
// list is replayed through the same execute() at each glCallList, with the
// matrices and state current then (HijackGL §3.2).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "intercept/matrix.h"
#include "scene/stream.h"

namespace restyle::intercept {

// Display-list bytecode operations. Arguments are 32-bit words (floats
// bit-cast; doubles as two words).
enum class Op : uint16_t {
  Begin, End, Vertex, Normal, Color, SecondaryColor, TexCoord, EdgeFlag,
  MatrixMode, LoadIdentity, LoadMatrix, MultMatrix, PushMatrix, PopMatrix,
  Enable, Disable, Light, LightModel, Material, ColorMaterial, ShadeModel, FrontFace,
  CullFace, PolygonMode, DepthFunc, DepthMask, BlendFunc, LineWidth, PointSize,
  Viewport, DepthRange, BindTexture, ActiveTexture, PushAttrib, PopAttrib,
  ClearColor, Clear, TexEnvMode, TexEnvColor, AlphaFunc,
  ListBase, CallList, CallLists,
  kCount
};

struct DisplayList {
  uint32_t version = 0;
  std::vector<uint32_t> ops;
};

// The mirror's copy of a buffer object's contents.
struct BufferShadow {
  std::vector<uint8_t> data;
  uint32_t version = 0;
  bool defined = false;  // glBufferData has been called
  uint8_t* map_pointer = nullptr;
  uint64_t map_offset = 0, map_length = 0;
  bool map_writes = false, map_explicit_flush = false;
};

// Objects shared between contexts created as sharing (display lists, buffers).
struct ShareGroup {
  std::recursive_mutex mutex;
  std::unordered_map<uint32_t, DisplayList> lists;
  std::unordered_map<uint32_t, BufferShadow> buffers;
  uint32_t next_version = 0;
};

struct ArrayState {
  bool enabled = false;
  int32_t size = 4;
  uint32_t type = 0x1406;  // GL_FLOAT
  int32_t stride = 0;      // as given; 0 means tightly packed
  const void* pointer = nullptr;
  uint32_t buffer = 0;     // GL_ARRAY_BUFFER binding when the pointer was set
  bool bgra = false;
};

struct ClientState {
  ArrayState vertex, normal, color, secondary_color, edge_flag;
  std::array<ArrayState, scene::kMaxTexUnits> texcoord;
  uint32_t client_active_texture = 0;
  uint32_t array_buffer = 0, element_array_buffer = 0;
};

// Current vertex attribute values and which ones the program has given.
struct CurrentAttribs {
  std::array<float, 3> normal{0, 0, 1};
  std::array<float, 4> color{1, 1, 1, 1};
  std::array<float, 3> secondary_color{0, 0, 0};
  float edge_flag = 1;
  std::array<std::array<float, 4>, scene::kMaxTexUnits> texcoord{};
  uint32_t given = 0;  // scene::Attrib bits
  CurrentAttribs() {
    for (auto& t : texcoord) t = {0, 0, 0, 1};
  }
};


class Context {
 public:
  enum class Api : uint8_t { Unknown, Glx, Egl, OSMesa };

  Context(uint32_t number, std::shared_ptr<ShareGroup> share, Api api);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  uint32_t number() const { return number_; }
  Api api() const { return api_; }
  const std::shared_ptr<ShareGroup>& share() const { return share_; }
  // Set once, after the context is first made current (from real queries).
  void initDrawable(int32_t x, int32_t y, int32_t w, int32_t h, bool single_buffered);
  bool drawableInitialized() const { return drawable_initialized_; }
  bool singleBuffered() const { return single_buffered_; }

  // A command GL compiles into display lists: recorded when compiling,
  // executed unless compiling with GL_COMPILE.
  void call(Op op, const uint32_t* args, uint32_t n);
  void call(Op op, std::initializer_list<uint32_t> args) { call(op, args.begin(), uint32_t(args.size())); }

  // Convenience wrappers for call().
  void vertex(float x, float y, float z, float w);
  void texCoord(uint32_t unit, float s, float t, float r, float q);
  void multMatrix(const Mat4& m);
  void rect(float x1, float y1, float x2, float y2);

  // glArrayElement: the element's attributes, then its vertex, as GL does.
  void arrayElement(int32_t i);
  // glDrawArrays / glDrawElements / glDrawRangeElements. indices is the
  // pointer argument (an offset when an element array buffer is bound).
  void drawArrays(uint32_t mode, int32_t first, int32_t count);
  void drawElements(uint32_t mode, int32_t count, uint32_t type, const void* indices);
  void drawRangeElements(uint32_t mode, uint32_t start, uint32_t end, int32_t count, uint32_t type,
                         const void* indices);

  // Client state (never compiled into lists).
  ClientState& client() { return client_; }
  void setArray(ArrayState& a, int32_t size, uint32_t type, int32_t stride, const void* pointer, bool bgra);
  void enableClientState(uint32_t array, bool on);
  void interleavedArrays(uint32_t format, int32_t stride, const void* pointer);
  void clientActiveTexture(uint32_t texture);
  void pushClientAttrib(uint32_t mask);
  void popClientAttrib();

  // Buffer objects.
  void bindBuffer(uint32_t target, uint32_t buffer);
  void bufferData(uint32_t target, int64_t size, const void* data);
  void bufferSubData(uint32_t target, int64_t offset, int64_t size, const void* data);
  void mapBuffer(uint32_t target, void* pointer, uint64_t offset, uint64_t length, uint32_t access_bits);
  void flushMappedRange(uint32_t target, int64_t offset, int64_t length);
  void unmapBuffer(uint32_t target);  // call before the real glUnmapBuffer
  void deleteBuffers(int32_t n, const uint32_t* buffers);

  // Display lists (the list commands themselves are not compiled).
  void newList(uint32_t list, uint32_t mode);
  void endList();
  void deleteLists(uint32_t list, int32_t range);
  void callLists(int32_t n, uint32_t type, const void* lists);
  bool compiling() const { return compiling_ != 0; }

  // The vertex stage the context's draws run through when it is not the
  // fixed-function one, as the program set it (intercept/glsl/): the
  // current GLSL program and the bound program pipeline, from GL's own
  // answers after the program's calls.
  struct VertexStage {
    uint32_t program = 0, pipeline = 0;
    int8_t queryable = -1;  // whether GL_CURRENT_PROGRAM may be asked (-1: not known yet)
  };
  VertexStage& vertexStage() { return vertex_stage_; }
  // Draws of a command the mirror does not follow (instanced, base vertex,
  // indirect, ...): counted in the frame's Stream::not_captured with the
  // vertices they ask for, under the vertex stage's reason when a shader
  // stage is current. Nothing is counted for draws compiled into a list
  // and not executed.
  void unrecordedDraws(uint32_t draws, uint64_t vertices);
  bool inBegin() const { return in_begin_; }
  // A draw captured after its vertex stage (glsl/capture.h): the vertices
  // lo .. lo + nvertices - 1, interleaved in scene::layoutOf(attribs), their
  // positions (x y z 1) in the eye space of `projection` (the modelview is
  // the identity), and the draw's elements (vertex numbers in that range),
  // decomposed by mode; with has_restart, elements equal to restart split
  // the runs (primitive restart). Elements out of the range are an error:
  // nothing is recorded.
  // source: the draw's identity (capture.h); each captured draw is a batch
  // and an object of its own.
  void drawCaptured(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo, const float* vertices,
                    uint32_t nvertices, uint32_t attribs, const std::array<float, 16>& projection,
                    scene::EyeSpace eye_space, bool has_restart, uint32_t restart, scene::Source source = {});
  // The same, with the vertices written by `write` straight into the Stream
  // (nvertices of them, layout of attribs); not called when nothing is
  // recorded. With later, write may leave them, and the projection and eye
  // space are set after (batchVertices, setBatchEyeSpace). Returns whether
  // the batch was recorded (it is then the last one).
  using VertexWriter = std::function<void(float* out)>;
  bool drawCaptured(uint32_t mode, const uint32_t* elements, uint32_t count, uint32_t lo, uint32_t nvertices,
                    uint32_t attribs, const VertexWriter& write, const std::array<float, 16>& projection,
                    scene::EyeSpace eye_space, bool has_restart, uint32_t restart, scene::Source source,
                    bool later = false);
  // The reason draws made now cannot be recorded (a shader stage, or
  // RESTYLE_FAULT=refuse-draws), if there is one.
  bool stageReason(scene::NotCaptured& why) const;

  // Ends the frame: hands the Stream to the sink (layer.cpp) and starts a
  // new one. Unless always, an empty frame is not handed on.
  void endFrame(scene::FrameEnd reason, bool always);
  // How many frames this context has handed on (the number of the one being recorded).
  uint64_t framesEnded() const { return frames_ended_; }
  // Called first thing when the frame ends (glsl/capture.cpp reads back
  // the draws it captured during the frame there).
  void setBeforeFrameEnd(std::function<void(Context*)> fn) { before_frame_end_ = std::move(fn); }
  // Called by every context at each frame's end, after before_frame_end_,
  // with the frame's Stream (the layer sets it: the textures the frame
  // samples, intercept/textures.h).
  using FrameEndHook = void (*)(Context*, scene::Stream&);
  static void setFrameEndHook(FrameEndHook fn);
  // The frame being recorded is not handed on (what it holds is incomplete).
  void dropFrame() { frame_dropped_ = true; }
  // A batch recorded by drawCaptured before its vertices were known: where
  // its vertices go (nullptr for no such batch), and its projection and eye
  // space once they are.
  float* batchVertices(uint32_t batch);
  void setBatchEyeSpace(uint32_t batch, const std::array<float, 16>& projection, scene::EyeSpace eye_space);
  // How many batches the frame has (the last one recorded is batchCount() - 1).
  uint32_t batchCount() const { return uint32_t(stream_.batches.size()); }

  // The current Stream (for tests).
  const scene::Stream& stream() const { return stream_; }

 private:
  void execute(Op op, const uint32_t* a, uint32_t n);
  void appendOp(Op op, const uint32_t* a, uint32_t n);
  void executeList(uint32_t id);

  void begin(uint32_t mode);
  void end();
  void execVertex(const float* v);
  void setAttrib(uint32_t bit, const float* v, uint32_t n, float* dst);
  void relayoutStage(uint32_t attribs);

  std::vector<Mat4>* currentStack();
  Mat4& top();
  void matrixChanged();

  void enable(uint32_t cap, bool on);
  void light(uint32_t light, uint32_t pname, const float* v);
  void material(uint32_t face, uint32_t pname, const float* v);
  void pushAttrib(uint32_t mask);
  void popAttrib();

  // Emits one batch into the Stream; verts is interleaved in
  // scene::layoutOf(attribs); indices relative to verts.
  // Whether the vertices of a draw made now run through a stage the mirror
  // cannot record (a shader stage, or RESTYLE_FAULT=refuse-draws); if so the
  // draw is counted as not captured.
  bool uncapturable(uint64_t vertices);
  void recordTransform();
  void notCaptured(scene::NotCaptured why, uint32_t draws, uint64_t vertices);

  void emit(scene::Primitive prim, uint32_t attribs, const float* verts, uint32_t nverts, const uint32_t* idx,
            uint32_t nidx, scene::Source source);
  // emit() without the vertices: returns where in the Stream its nverts
  // vertices (interleaved, layout of attribs) go, for the caller to write;
  // nullptr when nothing is recorded. idx nullptr: its nidx indices are
  // already the last of the Stream's (the caller appended them).
  float* emitSpace(scene::Primitive prim, uint32_t attribs, uint32_t nverts, const uint32_t* idx, uint32_t nidx,
                   scene::Source source);
  // The texture coordinates of nverts vertices at out (layout of attribs)
  // through the current texture matrices.
  void applyTextureMatrices(float* out, uint32_t attribs, uint32_t nverts) const;
  scene::Source sourceOr(scene::Source s) const;
  bool reserveFrameVertices(uint64_t n);

  // Arrays: fills `out` (interleaved, layout of `attribs`) with elements
  // `elements` of the enabled arrays plus current values. Returns false (and
  // logs) when an array cannot be read safely.
  bool gatherElements(const uint32_t* elements, uint32_t count, uint32_t& attribs, std::vector<float>& out,
                      scene::Source& source);
  const uint8_t* arrayBase(const ArrayState& a, uint32_t max_element, uint32_t components);
  void recordElementsAsOps(uint32_t mode, const uint32_t* elements, uint32_t count);
  bool readIndices(int32_t count, uint32_t type, const void* indices, std::vector<uint32_t>& out);
  void drawIndexed(uint32_t mode, const std::vector<uint32_t>& elements);
  BufferShadow* boundShadow(uint32_t target);

  uint32_t number_;
  std::shared_ptr<ShareGroup> share_;
  Api api_;
  bool drawable_initialized_ = false, single_buffered_ = false;

  // Matrices.
  uint32_t matrix_mode_ = 0x1700;  // GL_MODELVIEW
  std::vector<Mat4> modelview_, projection_;
  std::array<std::vector<Mat4>, scene::kMaxTexUnits> texture_matrix_;

  CurrentAttribs cur_;
  scene::RenderState state_;
  std::array<int32_t, 4> viewport_{0, 0, 0, 0};
  std::array<float, 2> depth_range_{0, 1};
  uint32_t active_texture_ = 0;
  uint16_t layer_ = 0;  // the frame's depth clears since its first batch (Batch::layer)
  std::array<float, 4> clear_color_{0, 0, 0, 0};  // glClearColor, clamped; GL's default
  ClientState client_;
  VertexStage vertex_stage_;
  bool arb_vertex_program_ = false;  // glEnable(GL_VERTEX_PROGRAM_ARB)
  bool refuse_draws_ = false;        // RESTYLE_FAULT=refuse-draws
  const scene::Transform* captured_transform_ = nullptr;  // drawCaptured's, while it emits
  bool captured_later_ = false;                           // its projection comes later (setBatchEyeSpace)
  scene::EyeSpace captured_eye_space_ = scene::EyeSpace::FixedFunction;

  struct AttribSnapshot {
    uint32_t mask;
    CurrentAttribs cur;
    scene::RenderState state;
    std::array<int32_t, 4> viewport;
    std::array<float, 2> depth_range;
    uint32_t matrix_mode, active_texture;
    std::array<float, 4> clear_color;
    bool arb_vertex_program;
  };
  std::vector<AttribSnapshot> attrib_stack_;
  struct ClientSnapshot {
    uint32_t mask;
    ClientState client;
  };
  std::vector<ClientSnapshot> client_attrib_stack_;

  // Immediate mode.
  bool in_begin_ = false;
  uint32_t begin_mode_ = 0, begin_attribs_ = 0;
  std::vector<float> stage_;
  uint32_t stage_count_ = 0;

  // Display lists.
  uint32_t compiling_ = 0;  // list id being compiled
  bool compile_execute_ = false;
  uint32_t compile_version_ = 0;
  std::vector<uint32_t> compile_ops_;
  uint32_t list_base_ = 0;
  int list_depth_ = 0;
  scene::Source list_source_;

  uint64_t frames_ended_ = 0;
  std::function<void(Context*)> before_frame_end_;
  // The frame being recorded.
  scene::Stream stream_;
  bool transform_dirty_ = true, state_dirty_ = true, frame_dropped_ = false, ended_by_read_ = false;
  uint32_t transform_index_ = 0, state_index_ = 0;
  uint64_t frame_vertices_ = 0;

  // Reused scratch arrays (no allocation per frame in the steady state).
  std::vector<uint32_t> scratch_indices_, scratch_elements_, scratch_remap_, scratch_draw_, scratch_slots_;
  std::vector<float> scratch_vertices_;
};

}  // namespace restyle::intercept
