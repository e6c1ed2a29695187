#include "intercept/glsl/capture.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "intercept/glsl/camera.h"
#include "intercept/glsl/shadow.h"
#include "intercept/hooks.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/mirror.h"
#include "scene/weld.h"

namespace restyle::intercept::glsl {

namespace {

constexpr uint32_t kMaxVertices = 1u << 22;          // per captured draw
constexpr size_t kMaxKeptBytes = size_t(256) << 20;  // captured draws kept for the frames after, per context

struct Global {
  std::mutex mutex;
  // By share group (program objects are shared), then program name.
  // Held by shared_ptr: a capture on one thread keeps the shadow it draws
  // while another thread of the share group links or deletes the program.
  std::unordered_map<const ShareGroup*, std::unordered_map<GLuint, std::shared_ptr<Shadow>>> shadows;
  std::unordered_map<const Context*, ContextState> contexts;
  // The sources of programs whose binary the program took (glGetProgramBinary),
  // by the binary's hash: a program loaded from it gets its shadow from them.
  std::unordered_map<uint64_t, Recipe> recipes;
};

uint64_t binaryKey(uint32_t format, const void* binary, int32_t length) {
  return scene::hashBulk(binary, size_t(length), scene::mix64(format));
}

Global& global() {
  static Global* g = new Global;  // never destroyed: hooks may run during exit
  return *g;
}

}  // namespace

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

namespace {

// The version of the current context, once per context.
ContextState& contextState(Context* c) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  ContextState& s = g.contexts[c];  // nodes are stable
  if (!s.known) {
    s.known = true;
    auto get = REAL(glGetString);
    const char* v = get ? reinterpret_cast<const char*>(get(GL_VERSION)) : nullptr;
    if (v && !std::strncmp(v, "OpenGL ES ", 10)) {
      s.es = true;
      v += 10;
    }
    s.major = v ? std::atoi(v) : 0;
    const char* dot = v ? std::strchr(v, '.') : nullptr;
    s.minor = dot ? std::atoi(dot + 1) : 0;
    // Transform feedback objects: GL 4.0 (ARB_transform_feedback2), OpenGL ES 3.0.
    s.ok = s.es ? s.major >= 3 : s.major >= 4;
    s.indirect = s.es ? s.at_least(3, 1) : s.major >= 4;
    s.base_instance = !s.es && s.at_least(4, 2);
  }
  return s;
}

std::shared_ptr<Shadow> shadowOf(Context* c, GLuint program) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  auto sg = g.shadows.find(c->share().get());
  if (sg == g.shadows.end()) return nullptr;
  auto it = sg->second.find(program);
  return it == sg->second.end() ? nullptr : it->second;
}

// The field of view assumed where the projection is not found (RESTYLE_FOV, degrees).
float assumedFov() {
  static const float fov = [] {
    const char* v = std::getenv("RESTYLE_FOV");
    const float f = v ? std::strtof(v, nullptr) : 0.0f;
    return f > 1.0f && f < 179.0f ? f : 60.0f;
  }();
  return fov;
}

// The shadow to draw now, if the draw may be captured; logs once per
// program why not.
std::shared_ptr<Shadow> usableShadow(Context* c, ContextState& cs) {
  scene::NotCaptured why;
  if (!cs.ok || c->inBegin() || c->compiling() || !c->stageReason(why) || why != scene::NotCaptured::ShaderProgram)
    return nullptr;
  const GLuint program = c->vertexStage().program;
  std::shared_ptr<Shadow> sh = shadowOf(c, program);
  if (!sh) return nullptr;  // linked before the layer recorded
  if (!sh->program) {
    if (!sh->logged.exchange(true)) log("program %u is drawn but not captured: %s", program, sh->why.c_str());
    return nullptr;
  }
  GLint deleted = 0;
  CALL(glGetProgramiv, (program, GL_DELETE_STATUS, &deleted));
  if (deleted) return nullptr;  // binding the shadow would delete it
  GLint query = 0;
  if (!cs.es) {
    CALL(glGetQueryiv, (GL_PRIMITIVES_GENERATED, GL_CURRENT_QUERY, &query));
    if (query) return nullptr;
  }
  CALL(glGetQueryiv, (GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, GL_CURRENT_QUERY, &query));
  return query ? nullptr : sh;
}

// The transform-feedback state the capture changes, saved to be put back.
struct Saved {
  GLint bound = 0, generic = 0;
  bool discard = false, pause = false;
};

// Saves that state and binds the layer's own transform feedback object and
// buffer (of at least `bytes`), the shadow with the program's uniforms
// (words, as readState read them) and block bindings; rasterizer discard on.
Saved bindShadow(Context* c, ContextState& cs, const Shadow& sh, size_t bytes, const std::vector<uint32_t>& words) {
  Saved saved;
  if (!cs.feedback) CALL(glGenTransformFeedbacks, (1, &cs.feedback));
  if (!cs.buffer) CALL(glGenBuffers, (1, &cs.buffer));
  GLboolean active = GL_FALSE, paused = GL_FALSE;
  CALL(glGetIntegerv, (GL_TRANSFORM_FEEDBACK_BINDING, &saved.bound));
  CALL(glGetIntegerv, (GL_TRANSFORM_FEEDBACK_BUFFER_BINDING, &saved.generic));
  CALL(glGetBooleanv, (GL_TRANSFORM_FEEDBACK_ACTIVE, &active));
  CALL(glGetBooleanv, (GL_TRANSFORM_FEEDBACK_PAUSED, &paused));
  auto is_enabled = REAL(glIsEnabled);
  saved.discard = is_enabled && is_enabled(GL_RASTERIZER_DISCARD);
  saved.pause = active && !paused;
  if (saved.pause) CALL(glPauseTransformFeedback, ());
  CALL(glBindTransformFeedback, (GL_TRANSFORM_FEEDBACK, cs.feedback));
  CALL(glBindBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER, cs.buffer));
  if (cs.capacity < bytes) {
    cs.capacity = std::max(bytes, cs.capacity * 2);
    CALL(glBufferData, (GL_TRANSFORM_FEEDBACK_BUFFER, GLsizeiptr(cs.capacity), nullptr, GL_STREAM_READ));
  }
  CALL(glBindBufferBase, (GL_TRANSFORM_FEEDBACK_BUFFER, 0, cs.buffer));
  CALL(glUseProgram, (sh.program));
  applyUniforms(sh, words);
  for (const auto& [from, to] : sh.blocks) {
    GLint binding = 0;
    CALL(glGetActiveUniformBlockiv, (c->vertexStage().program, from, GL_UNIFORM_BLOCK_BINDING, &binding));
    CALL(glUniformBlockBinding, (sh.program, to, GLuint(binding)));
  }
  if (!saved.discard) CALL(glEnable, (GL_RASTERIZER_DISCARD));
  return saved;
}

void restore(Context* c, const Saved& saved) {
  if (!saved.discard) CALL(glDisable, (GL_RASTERIZER_DISCARD));
  CALL(glUseProgram, (c->vertexStage().program));
  CALL(glBindTransformFeedback, (GL_TRANSFORM_FEEDBACK, GLuint(saved.bound)));
  if (saved.pause) CALL(glResumeTransformFeedback, ());
  CALL(glBindBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER, GLuint(saved.generic)));
}

// Hands the first `bytes` of the layer's buffer to `use`, mapped (read
// where GL keeps them, not copied out first).
bool readFeedback(size_t bytes, const std::function<bool(const float* clip)>& use) {
  auto map = REAL(glMapBufferRange);
  if (!map) return false;
  const void* p = map(GL_TRANSFORM_FEEDBACK_BUFFER, 0, GLsizeiptr(bytes), GL_MAP_READ_BIT);
  const bool ok = p && use(static_cast<const float*>(p));
  if (p) CALL(glUnmapBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER));
  return ok;
}

// The colours captured after the positions (components 3 or 4 of them,
// 4 + components floats apart) into the recorded vertices (8 floats apart,
// RGBA from the fifth).
void copyColours(const float* clip, uint32_t n, uint32_t components, float* out) {
  const size_t stride = 4 + components;
  for (uint32_t i = 0; i < n; ++i) {
    const float* c = clip + i * stride + 4;
    float* v = out + size_t(i) * 8 + 4;
    v[0] = c[0];
    v[1] = c[1];
    v[2] = c[2];
    v[3] = components == 4 ? c[3] : 1.0f;
  }
}

// A draw captured during the frame, read back at its end: its clip
// positions converted to eye space into its batch.
void finishPending(Context* c, ContextState& cs, const Pending& p, const float* clip) {
  const uint32_t stride = 4 + p.colour;
  const uint32_t out_stride = p.colour ? 8 : 4;
  Camera cam = findCamera(p.mat4s, clip, p.vertices, stride, p.aspect, assumedFov());
  if (!invertible(cam.projection)) cam = Camera{};
  float* out = c->batchVertices(p.batch);
  if (!out) return;
  toEye(cam.projection, clip, p.vertices, stride, out, out_stride);
  if (p.colour) copyColours(clip, p.vertices, p.colour, out);
  c->setBatchEyeSpace(p.batch, cam.projection, cam.way);
  auto it = cs.kept.find(p.identity);
  if (it == cs.kept.end()) return;
  Kept& k = it->second;
  k.camera = cam;
  if (p.keep) {
    k.vertices.assign(out, out + size_t(p.vertices) * out_stride);
    cs.kept_bytes += k.vertices.size() * sizeof(float);
  }
}

}  // namespace

// Reads back what the frame's captured draws put in the layer's buffer, at
// once, and fills in their batches. Where the context is not current on
// this thread (a frame ended at exit), the frame is dropped instead.
void flushPending(Context* c, ContextState& cs) {
  if (cs.pending.empty()) {
    cs.used = 0;
    return;
  }
  const void* p = nullptr;
  GLint before = 0;
  const bool current = recordingContext() == c;
  if (current) {
    CALL(glGetIntegerv, (GL_COPY_READ_BUFFER_BINDING, &before));
    CALL(glBindBuffer, (GL_COPY_READ_BUFFER, cs.buffer));
    const size_t length = std::min(cs.used, cs.capacity);  // the last draw's end is rounded up
    if (auto map = REAL(glMapBufferRange)) p = map(GL_COPY_READ_BUFFER, 0, GLsizeiptr(length), GL_MAP_READ_BIT);
  }
  if (p) {
    for (const Pending& pend : cs.pending)
      finishPending(c, cs, pend, reinterpret_cast<const float*>(static_cast<const uint8_t*>(p) + pend.offset));
    CALL(glUnmapBuffer, (GL_COPY_READ_BUFFER));
  } else {
    for (const Pending& pend : cs.pending)
      if (auto it = cs.kept.find(pend.identity); it != cs.kept.end()) it->second.state = 0;
    c->dropFrame();  // its captured batches have no vertices
  }
  if (current) CALL(glBindBuffer, (GL_COPY_READ_BUFFER, GLuint(before)));
  cs.pending.clear();
  cs.used = 0;
}

namespace {

// Draws vertices lo .. lo + n - 1 (instances times) through the shadow as
// GL_POINTS into the layer's buffer after what the frame's other captured
// draws put there (read back at the frame's end: a read now would make the
// program wait for GL to finish the frame so far); returns the byte offset
// of their clip positions (x y z w, then the colour output). Every piece of
// state touched is put back.
size_t drawShadow(Context* c, ContextState& cs, const Shadow& sh, uint32_t lo, uint32_t n, Instances in,
                  const std::vector<uint32_t>& words) {
  const uint32_t instances = in.count;
  const size_t bytes = size_t(n) * instances * (4 + sh.colour) * sizeof(float);
  // A buffer too small is read back first, then grown (growing drops its contents).
  if (cs.used + bytes > cs.capacity) flushPending(c, cs);
  const size_t offset = cs.used;
  const Saved saved = bindShadow(c, cs, sh, offset + bytes, words);
  CALL(glBindBufferRange, (GL_TRANSFORM_FEEDBACK_BUFFER, 0, cs.buffer, GLintptr(offset), GLsizeiptr(bytes)));
  CALL(glBeginTransformFeedback, (GL_POINTS));
  if (in.base)
    CALL(glDrawArraysInstancedBaseInstance, (GL_POINTS, GLint(lo), GLsizei(n), GLsizei(instances), in.base));
  else if (instances > 1) CALL(glDrawArraysInstanced, (GL_POINTS, GLint(lo), GLsizei(n), GLsizei(instances)));
  else CALL(glDrawArrays, (GL_POINTS, GLint(lo), GLsizei(n)));
  CALL(glEndTransformFeedback, ());
  restore(c, saved);
  cs.used = offset + ((bytes + 255) & ~size_t(255));
  return offset;
}

// After a geometry or tessellation stage: the program's own draw made again
// through the shadow (draw), its output primitives captured; the buffer
// grows once to what was generated when the first guess (`vertices`) was
// short. Hands the vertices written and their count to `use`.
bool replayShadow(Context* c, ContextState& cs, const Shadow& sh, uint64_t vertices, const std::vector<uint32_t>& words,
                  const std::function<void()>& draw, const std::function<bool(const float*, uint32_t)>& use) {
  const uint32_t per = sh.output == GL_TRIANGLES ? 3 : sh.output == GL_LINES ? 2 : 1;
  const size_t vertex_bytes = (4 + sh.colour) * sizeof(float);
  flushPending(c, cs);  // the replay writes from the buffer's start
  if (!cs.queries[0]) CALL(glGenQueries, (2, cs.queries));
  bool ok = false;
  for (int attempt = 0; attempt < 2 && !ok; ++attempt) {
    if (vertices > kMaxVertices) return false;
    const Saved saved = bindShadow(c, cs, sh, size_t(vertices) * vertex_bytes, words);
    const uint64_t room = cs.capacity / vertex_bytes / per;  // primitives the buffer holds
    CALL(glBeginQuery, (GL_PRIMITIVES_GENERATED, cs.queries[0]));
    CALL(glBeginQuery, (GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, cs.queries[1]));
    CALL(glBeginTransformFeedback, (sh.output));
    draw();
    CALL(glEndTransformFeedback, ());
    CALL(glEndQuery, (GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN));
    CALL(glEndQuery, (GL_PRIMITIVES_GENERATED));
    GLuint generated = 0, written = 0;
    CALL(glGetQueryObjectuiv, (cs.queries[0], GL_QUERY_RESULT, &generated));
    CALL(glGetQueryObjectuiv, (cs.queries[1], GL_QUERY_RESULT, &written));
    if (generated <= written && written <= room) {
      const uint32_t n = written * per;
      ok = n > 0 && readFeedback(size_t(n) * vertex_bytes, [&](const float* clip) { return use(clip, n); });
      restore(c, saved);
      return ok;
    }
    restore(c, saved);
    vertices = uint64_t(generated) * per;  // the second attempt holds them all
  }
  return false;
}

// The identity of a draw from frame to frame: its program, vertex array
// object, element buffer and call arguments (`call`), and which occurrence
// of that call in the frame it is. The first draw of a frame drops the kept
// draws not drawn for two frames.
uint64_t drawIdentity(Context* c, ContextState& cs, uint64_t call) {
  GLint vao = 0, ebo = 0;
  CALL(glGetIntegerv, (GL_VERTEX_ARRAY_BINDING, &vao));
  CALL(glGetIntegerv, (GL_ELEMENT_ARRAY_BUFFER_BINDING, &ebo));
  const uint64_t words[3] = {uint64_t(c->vertexStage().program) << 32 | uint32_t(vao), uint64_t(uint32_t(ebo)), call};
  const uint64_t id = scene::hashBulk(words, sizeof words, 0x4964656e74ull);
  if (cs.frame != c->framesEnded()) {
    cs.frame = c->framesEnded();
    cs.occurrences.clear();
    for (auto it = cs.kept.begin(); it != cs.kept.end();) {
      if (it->second.frame + 2 >= cs.frame) {
        ++it;
        continue;
      }
      cs.kept_bytes -= it->second.vertices.size() * sizeof(float);
      it = cs.kept.erase(it);
    }
  }
  return scene::mix64(id + cs.occurrences[id]++);
}

// Records the captured (or kept) draw: `write` puts its total vertices
// (layout attribs) into the Stream; instance k's vertices follow instance
// k - 1's.
bool record(Context* c, uint32_t mode, const std::vector<uint32_t>& elements, uint32_t lo, uint32_t n,
            uint32_t instances, uint32_t attribs, const Context::VertexWriter& write, const Camera& cam,
            scene::Source source, bool later = false) {
  constexpr uint32_t kRestart = UINT32_MAX;
  const std::vector<uint32_t>* all = &elements;
  if (instances > 1) {
    std::vector<uint32_t>& in = scratch().instanced;
    in.clear();
    for (uint32_t k = 0; k < instances; ++k)
      for (uint32_t e : elements) in.push_back(e == kRestart ? e : e + k * n);
    all = &in;
  }
  return c->drawCaptured(mode, all->data(), uint32_t(all->size()), lo, n * instances, attribs, write, cam.projection,
                         cam.way, true, kRestart, source, later);
}

// Captures the draw of elements (vertex numbers lo .. hi; UINT32_MAX
// splits runs) through sh and records it; a draw whose uniforms, blocks,
// attribute state, elements and vertex data are those it had the frame
// before is recorded from what was kept then.
bool capture(Context* c, ContextState& cs, const Shadow& sh, uint32_t mode, const std::vector<uint32_t>& elements,
             uint32_t lo, uint32_t hi, Instances in, uint64_t identity) {
  const uint32_t instances = in.count;
  if (elements.empty() || hi < lo || instances == 0) return false;
  const uint64_t n = uint64_t(hi) - lo + 1;
  if (n * instances > kMaxVertices) return false;
  const uint32_t total = uint32_t(n * instances);
  Scratch& s = scratch();
  GLint vp[4] = {0, 0, 1, 1};
  CALL(glGetIntegerv, (GL_VIEWPORT, vp));
  uint64_t state = readState(cs, c->vertexStage().program, sh, s.words, s.mat4s) ^ sh.serial;
  const uint64_t draw[4] = {uint64_t(mode) << 32 | instances, uint64_t(lo) << 32 | n,
                            uint64_t(uint32_t(vp[2])) << 32 | uint32_t(vp[3]), in.base};
  state = scene::hashBulk(draw, sizeof draw, state);
  auto [at, fresh] = cs.kept.try_emplace(identity);
  Kept& k = at->second;
  const uint32_t attribs = sh.colour ? uint32_t(scene::kAttribColor) : 0u;
  const uint32_t out_stride = scene::layoutOf(attribs).stride;
  // The elements and the vertex data are hashed where they can tell: when
  // nothing else changed, and once for the object's id (a moving draw
  // costs no pass over them).
  const bool still = !fresh && sh.keepable && k.state == state;
  uint64_t content = 0;
  bool client = k.client;
  if (still || fresh)
    content = scene::hashBulk(elements.data(), elements.size() * sizeof(uint32_t),
                              contentHash(cs, sh, lo, uint32_t(n), in, client));
  if (fresh) k.id_version = uint32_t(content ^ (content >> 32));
  const scene::Source source{client ? scene::SourceKind::ClientArray : scene::SourceKind::BufferObject,
                             uint32_t(identity ^ (identity >> 32)), k.id_version};
  k.frame = cs.frame;
  k.client = client;
  if (still && k.content_valid && k.content == content && k.attribs == attribs &&
      k.vertices.size() == size_t(total) * out_stride) {
    record(c, mode, elements, lo, uint32_t(n), instances, attribs,
           [&](float* out) { std::memcpy(out, k.vertices.data(), k.vertices.size() * sizeof(float)); }, k.camera,
           source);
    return true;
  }
  // Kept for the next frame only when nothing but the vertex data could
  // have changed (a still draw), within the budget.
  const size_t floats = size_t(total) * out_stride;
  const size_t others = cs.kept_bytes - k.vertices.size() * sizeof(float);
  const bool keep = still && others + floats * sizeof(float) <= kMaxKeptBytes;
  cs.kept_bytes -= k.vertices.size() * sizeof(float);
  k.vertices.clear();
  if (!keep) k.vertices.shrink_to_fit();
  // Drawn now, read back at the frame's end (flushPending): the batch is
  // recorded now, in its place in the frame, its vertices and eye space
  // filled in then.
  const size_t offset = drawShadow(c, cs, sh, lo, uint32_t(n), in, s.words);
  k.state = 0;  // until its vertices are in
  if (!record(c, mode, elements, lo, uint32_t(n), instances, attribs, [](float*) {}, Camera{}, source, true))
    return true;  // not recorded (the frame's vertex budget): nothing to read back
  if (!cs.hooked) {
    c->setBeforeFrameEnd([](Context* ctx) { flushPending(ctx, contextState(ctx)); });
    cs.hooked = true;
  }
  Pending p;
  p.batch = c->batchCount() - 1;
  p.vertices = total;
  p.offset = offset;
  p.colour = sh.colour;
  p.aspect = vp[3] > 0 ? float(vp[2]) / float(vp[3]) : 1.0f;
  p.mat4s = s.mat4s;
  p.identity = identity;
  p.keep = keep;
  cs.pending.push_back(std::move(p));
  k.state = state;
  k.content = content;
  k.content_valid = still;
  k.attribs = attribs;
  return true;
}

// Whether primitive restart is on for indices of `size` bytes, and its index.
void restartState(const ContextState& cs, size_t size, bool& restart, uint32_t& restart_index) {
  auto is_enabled = REAL(glIsEnabled);
  if (!is_enabled) return;
  const bool fixed_index = cs.es ? cs.major >= 3 : cs.at_least(4, 3);
  if (fixed_index && is_enabled(GL_PRIMITIVE_RESTART_FIXED_INDEX)) {
    restart = true;
    restart_index = size == 1 ? 0xffu : size == 2 ? 0xffffu : 0xffffffffu;
  } else if (!cs.es && is_enabled(GL_PRIMITIVE_RESTART)) {
    GLint v = 0;
    CALL(glGetIntegerv, (GL_PRIMITIVE_RESTART_INDEX, &v));
    restart = true;
    restart_index = uint32_t(v);
  }
}

// Widens n indices to 32 bits with base added (out may be in, for T =
// uint32_t); restart indices become UINT32_MAX. lo and hi: the range of the
// others. False when one falls outside 0 .. UINT32_MAX - 1.
template <typename T>
bool widen(const T* in, size_t n, int64_t base, bool restart, uint32_t restart_index, uint32_t* out, uint32_t& lo,
           uint32_t& hi) {
  uint32_t mn = UINT32_MAX, mx = 0;
  if (!restart) {
    // The common case: the range first, then base added (mod 2^32, exact
    // once the range is known to stay in bounds).
    for (size_t i = 0; i < n; ++i) {
      mn = std::min<uint32_t>(mn, in[i]);
      mx = std::max<uint32_t>(mx, in[i]);
    }
    if (int64_t(mn) + base < 0 || int64_t(mx) + base >= int64_t(UINT32_MAX)) return false;
    const uint32_t b = uint32_t(base);
    if (b != 0 || static_cast<const void*>(in) != out)
      for (size_t i = 0; i < n; ++i) out[i] = uint32_t(in[i]) + b;
    lo = mn + b;
    hi = mx + b;
    return true;
  }
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = in[i];
    if (v == restart_index) {
      out[i] = UINT32_MAX;
      continue;
    }
    const int64_t e = int64_t(v) + base;
    if (e < 0 || e >= int64_t(UINT32_MAX)) return false;
    out[i] = uint32_t(e);
    mn = std::min(mn, uint32_t(e));
    mx = std::max(mx, uint32_t(e));
  }
  lo = mn;
  hi = mx;
  return mn <= mx;
}

// Captures a draw after its geometry or tessellation stage (draw makes it
// again, as the program made it) and records its output primitives, as a
// soup: the scene welds their corners.
bool captureReplay(Context* c, ContextState& cs, const Shadow& sh, uint64_t vertices, uint64_t identity,
                   const std::function<void()>& draw) {
  Scratch& s = scratch();
  readState(cs, c->vertexStage().program, sh, s.words, s.mat4s);
  GLint vp[4] = {0, 0, 1, 1};
  CALL(glGetIntegerv, (GL_VIEWPORT, vp));
  const float aspect = vp[3] > 0 ? float(vp[2]) / float(vp[3]) : 1.0f;
  const uint32_t stride = 4 + sh.colour;
  const uint32_t attribs = sh.colour ? uint32_t(scene::kAttribColor) : 0u;
  const uint32_t out_stride = scene::layoutOf(attribs).stride;
  const scene::Source source{scene::SourceKind::BufferObject, uint32_t(identity ^ (identity >> 32)), 0};
  return replayShadow(c, cs, sh, vertices * sh.expansion, s.words, draw, [&](const float* clip, uint32_t n) {
    const Camera cam = findCamera(s.mat4s, clip, n, stride, aspect, assumedFov());
    if (!invertible(cam.projection)) return false;
    std::vector<uint32_t>& e = s.elements;
    e.resize(n);
    for (uint32_t i = 0; i < n; ++i) e[i] = i;
    record(c, sh.output, e, 0, n, 1, attribs,
           [&](float* out) {
             toEye(cam.projection, clip, n, stride, out, out_stride);
             if (sh.colour) copyColours(clip, n, sh.colour, out);
           },
           cam, source);
    return true;
  });
}

size_t indexSize(GLenum type) {
  return type == GL_UNSIGNED_BYTE ? 1 : type == GL_UNSIGNED_SHORT ? 2 : type == GL_UNSIGNED_INT ? 4 : 0;
}

// The draw's indices, from the element buffer bound (the vertex array
// object's) or client memory; restart indices become UINT32_MAX, the others
// get base added. lo and hi: their range.
bool readElements(ContextState& cs, GLsizei count, GLenum type, const void* indices, GLint base,
                  std::vector<uint32_t>& out, uint32_t& lo, uint32_t& hi) {
  const size_t size = indexSize(type);
  if (!size || count <= 0) return false;
  const size_t len = size * size_t(count);
  // 32-bit indices are read straight into out and widened in place.
  std::vector<uint8_t>& bytes = scratch().bytes;
  out.resize(size_t(count));
  if (size != 4) bytes.resize(len);
  void* raw = size == 4 ? static_cast<void*>(out.data()) : static_cast<void*>(bytes.data());
  GLint ebo = 0;
  CALL(glGetIntegerv, (GL_ELEMENT_ARRAY_BUFFER_BINDING, &ebo));
  if (ebo) {
    const uintptr_t offset = reinterpret_cast<uintptr_t>(indices);
    if (offset % size || !readBuffer(cs, GLuint(ebo), GLint64(offset), len, raw)) return false;
  } else {
    if (!indices) return false;
    std::memcpy(raw, indices, len);
  }
  bool restart = false;
  uint32_t restart_index = 0;
  restartState(cs, size, restart, restart_index);
  if (size == 1) return widen(bytes.data(), out.size(), base, restart, restart_index, out.data(), lo, hi);
  if (size == 2)
    return widen(reinterpret_cast<const uint16_t*>(bytes.data()), out.size(), base, restart, restart_index, out.data(),
                 lo, hi);
  return widen(out.data(), out.size(), base, restart, restart_index, out.data(), lo, hi);
}

// The program's shadow from now on; the one before goes (its GL program
// is deleted: GL keeps it while a capture on another thread has it bound).
void replaceShadow(Context* c, GLuint program, std::shared_ptr<Shadow> fresh) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  std::shared_ptr<Shadow>& sh = g.shadows[c->share().get()][program];
  if (sh && sh->program) CALL(glDeleteProgram, (sh->program));
  sh = std::move(fresh);
}

}  // namespace

bool capturable(Context* c) {
  ContextState& cs = contextState(c);
  return usableShadow(c, cs) != nullptr;
}

bool captureArrays(Context* c, uint32_t mode, int32_t first, int32_t count, uint32_t instances, uint32_t base_instance) {
  ContextState& cs = contextState(c);
  const std::shared_ptr<Shadow> sh = first >= 0 && count > 0 ? usableShadow(c, cs) : nullptr;
  if (!sh || (base_instance && !cs.base_instance)) return false;
  const uint64_t call[3] = {uint64_t(mode) << 32 | instances, uint64_t(uint32_t(first)) << 32 | uint32_t(count),
                            base_instance};
  const uint64_t id = drawIdentity(c, cs, scene::hashBulk(call, sizeof call, 0x417272617973ull));
  if (sh->last != GL_VERTEX_SHADER)
    return captureReplay(c, cs, *sh, uint64_t(count) * instances, id, [&] {
      if (base_instance) CALL(glDrawArraysInstancedBaseInstance, (mode, first, count, GLsizei(instances), base_instance));
      else if (instances > 1) CALL(glDrawArraysInstanced, (mode, first, count, GLsizei(instances)));
      else CALL(glDrawArrays, (mode, first, count));
    });
  std::vector<uint32_t>& e = scratch().elements;
  e.resize(size_t(count));
  for (int32_t i = 0; i < count; ++i) e[size_t(i)] = uint32_t(first) + uint32_t(i);
  return capture(c, cs, *sh, mode, e, uint32_t(first), uint32_t(first) + uint32_t(count) - 1, {instances, base_instance},
                 id);
}

bool captureElements(Context* c, uint32_t mode, int32_t count, uint32_t type, const void* indices, int32_t base,
                     uint32_t instances, uint32_t base_instance) {
  ContextState& cs = contextState(c);
  const std::shared_ptr<Shadow> sh = usableShadow(c, cs);
  if (!sh || count <= 0 || (base_instance && !cs.base_instance)) return false;
  const uint64_t call[4] = {uint64_t(mode) << 32 | instances, uint64_t(type) << 32 | uint32_t(count),
                            uint64_t(reinterpret_cast<uintptr_t>(indices)) ^ uint64_t(uint32_t(base)) << 40,
                            base_instance};
  const uint64_t id = drawIdentity(c, cs, scene::hashBulk(call, sizeof call, 0x456c656dull));
  if (sh->last != GL_VERTEX_SHADER)
    return captureReplay(c, cs, *sh, uint64_t(count) * instances, id, [&] {
      if (base_instance)
        CALL(glDrawElementsInstancedBaseVertexBaseInstance,
             (mode, count, type, indices, GLsizei(instances), base, base_instance));
      else CALL(glDrawElementsInstancedBaseVertex, (mode, count, type, indices, GLsizei(instances), base));
    });
  uint32_t lo = 0, hi = 0;
  if (!readElements(cs, count, type, indices, base, scratch().elements, lo, hi)) return false;
  return capture(c, cs, *sh, mode, scratch().elements, lo, hi, {instances, base_instance}, id);
}

uint32_t captureIndirect(Context* c, uint32_t mode, uint32_t type, bool elements, const void* indirect, int32_t n,
                         int32_t stride) {
  ContextState& cs = contextState(c);
  const size_t size = elements ? 5 * sizeof(uint32_t) : 4 * sizeof(uint32_t);
  if (n <= 0) return 0;
  if (stride < 0 || !cs.indirect) return uint32_t(n);
  const size_t step = stride ? size_t(stride) : size;
  // The commands, from the indirect buffer bound (or client memory).
  std::vector<uint32_t> commands(size_t(n) * 5);
  GLint buffer = 0;
  CALL(glGetIntegerv, (GL_DRAW_INDIRECT_BUFFER_BINDING, &buffer));
  const uintptr_t at = reinterpret_cast<uintptr_t>(indirect);
  for (int32_t i = 0; i < n; ++i) {
    uint32_t* cmd = &commands[size_t(i) * 5];
    if (buffer) {
      if (!readBuffer(cs, GLuint(buffer), GLint64(at + size_t(i) * step), size, cmd)) return uint32_t(n);
    } else {
      if (!indirect) return uint32_t(n);
      std::memcpy(cmd, reinterpret_cast<const uint8_t*>(indirect) + size_t(i) * step, size);
    }
  }
  uint32_t missed = 0;
  const size_t index_size = indexSize(type);
  for (int32_t i = 0; i < n; ++i) {
    const uint32_t* cmd = &commands[size_t(i) * 5];
    if (cmd[1] == 0) continue;  // no instances: nothing drawn
    const bool ok = elements ? captureElements(c, mode, int32_t(cmd[0]), type,
                                               reinterpret_cast<const void*>(uintptr_t(cmd[2]) * index_size),
                                               int32_t(cmd[3]), cmd[1], cmd[4])
                             : captureArrays(c, mode, int32_t(cmd[2]), int32_t(cmd[0]), cmd[1], cmd[3]);
    missed += ok ? 0 : 1;
  }
  return missed;
}

void programLinked(Context* c, uint32_t program) {
  if (c->inBegin() || !contextState(c).ok) return;
  GLint linked = 0;
  CALL(glGetProgramiv, (program, GL_LINK_STATUS, &linked));
  auto fresh = std::make_shared<Shadow>();
  if (linked) buildShadow(program, contextState(c), *fresh);
  else fresh->why = "it did not link";
  replaceShadow(c, program, std::move(fresh));
}

void programDeleted(Context* c, uint32_t program) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  auto sg = g.shadows.find(c->share().get());
  if (sg == g.shadows.end()) return;
  auto it = sg->second.find(program);
  if (it == sg->second.end()) return;
  if (it->second->program) CALL(glDeleteProgram, (it->second->program));
  sg->second.erase(it);
}

void binaryTaken(Context* c, uint32_t program, uint32_t format, const void* binary, int32_t length) {
  if (length < 0) CALL(glGetProgramiv, (program, GL_PROGRAM_BINARY_LENGTH, &length));
  const std::shared_ptr<Shadow> sh = shadowOf(c, program);
  if (!sh || sh->recipe.empty() || !binary || length <= 0) return;
  Global& g = global();
  std::lock_guard lock(g.mutex);
  g.recipes[binaryKey(format, binary, length)] = sh->recipe;
}

void programFromBinary(Context* c, uint32_t program, uint32_t format, const void* binary, int32_t length) {
  auto fresh = std::make_shared<Shadow>();
  GLint linked = 0;
  CALL(glGetProgramiv, (program, GL_LINK_STATUS, &linked));
  Recipe recipe;
  if (binary && length > 0) {
    Global& g = global();
    std::lock_guard lock(g.mutex);
    auto it = g.recipes.find(binaryKey(format, binary, length));
    if (it != g.recipes.end()) recipe = it->second;
  }
  if (!linked) fresh->why = "its binary did not load";
  else if (recipe.empty())
    fresh->why = "it came from glProgramBinary, with a binary not taken from a program linked in this process (its "
                 "shader sources are not known)";
  else if (contextState(c).ok) buildShadowFromRecipe(program, contextState(c), recipe, *fresh);
  replaceShadow(c, program, std::move(fresh));
}

}  // namespace restyle::intercept::glsl
