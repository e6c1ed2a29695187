// Inplace for OpenGL ES 2.0/3.x and core-profile contexts, which have no
// glDrawPixels and no attribute stacks: the styled image is uploaded into a
// texture of the layer's own and drawn over the default framebuffer as one
// triangle covering the window, with a program, a vertex buffer and (core,
// ES 3) a vertex array object of the layer's own. Those objects are made
// once per context (keyed by the mirror's context number, never reused) and
// kept; the texture is specified again only when the image's size changes
// (glTexSubImage2D otherwise). Shaders: GLSL ES 1.00 on ES 2 and ES 3,
// GLSL 1.50 on core profiles (3.2+).
//
// There is no attribute stack: every piece of state the drawing changes is
// read first and put back by hand (ShaderSaved below lists it): the current
// program, the vertex array binding (or, on ES 2, the state of vertex
// attribute 0: enable, size, type, stride, normalized, pointer, buffer,
// divisor), the ARRAY_BUFFER and PIXEL_UNPACK_BUFFER bindings, the unpack
// pixel store, the active texture unit and unit 0's TEXTURE_2D and sampler
// bindings, the draw framebuffer binding and the default framebuffer's draw
// buffer, viewport 0, colour mask 0, the polygon mode (core), and every
// capability turned off (blend, depth, stencil, scissor, cull face,
// rasterizer discard, polygon offset, dither, the sample coverage ones,
// multisample, sRGB writes, primitive restart, polygon smoothing, clip
// distances, logic op). Depth and stencil masks are left alone: with both
// tests off, GL writes neither buffer. A bound program pipeline is left
// bound: the current program takes precedence while it is set.
//
// The frame is left as the program drew it when transform feedback is
// active and not paused, a query the draw would count is active, the
// current program is flagged for deletion (unbinding it deletes it), or a
// double-buffered frame ended before its swap (a read-back: the program
// reads its own image). GL errors: the program's were read by showInplace;
// ours are read and cleared after drawing; the program's are raised again
// with calls that change no state (GL_INVALID_ENUM: glGetIntegerv(GL_NONE);
// GL_INVALID_VALUE: glLineWidth(-1); GL_INVALID_OPERATION: glGetProgramiv
// of a shader object's name; GL_INVALID_FRAMEBUFFER_OPERATION: glClear(0)
// while its draw framebuffer is incomplete), with GL_DEBUG_OUTPUT off. The
// others (GL_OUT_OF_MEMORY, the debug group stack's) are logged once and lost.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdio>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "intercept/inplace.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "vk/target.h"

namespace restyle::intercept::inplace {

namespace {

// ---------------------------------------------------------------- the layer's objects

// One context's objects (0: not made yet).
struct Objects {
  GLuint program = 0, texture = 0, buffer = 0, vao = 0;
  GLuint probe = 0;               // a shader object, never attached: glGetProgramiv of it raises GL_INVALID_OPERATION
  GLsizei width = 0, height = 0;  // the texture's size
  bool failed = false;
};

std::mutex g_mutex;
std::unordered_map<uint32_t, Objects>& objectsByContext() {
  static auto* m = new std::unordered_map<uint32_t, Objects>;  // never destroyed: frames may end during exit
  return *m;
}

// The current context's objects; null without a context the layer knows.
Objects* currentObjects() {
  Context* c = recordingContext();
  if (!c) return nullptr;
  std::lock_guard lock(g_mutex);
  return &objectsByContext()[c->number()];  // node-based: the pointer stays valid
}

constexpr const char* kVertexEs =
    "#version 100\n"
    "attribute vec2 corner;\n"
    "varying vec2 uv;\n"
    "void main() { uv = vec2(0.5 + 0.5 * corner.x, 0.5 - 0.5 * corner.y); gl_Position = vec4(corner, 0.0, 1.0); }\n";
constexpr const char* kFragmentEs =
    "#version 100\n"
    "#ifdef GL_FRAGMENT_PRECISION_HIGH\n"
    "precision highp float;\n"
    "#else\n"
    "precision mediump float;\n"
    "#endif\n"
    "uniform sampler2D image;\n"
    "varying vec2 uv;\n"
    "void main() { gl_FragColor = texture2D(image, uv); }\n";
constexpr const char* kVertexCore =
    "#version 150\n"
    "in vec2 corner;\n"
    "out vec2 uv;\n"
    "void main() { uv = vec2(0.5 + 0.5 * corner.x, 0.5 - 0.5 * corner.y); gl_Position = vec4(corner, 0.0, 1.0); }\n";
constexpr const char* kFragmentCore =
    "#version 150\n"
    "uniform sampler2D image;\n"
    "in vec2 uv;\n"
    "out vec4 colour;\n"
    "void main() { colour = texture(image, uv); }\n";

// One triangle over the whole window: (-1,-1), (3,-1), (-1,3). The image's
// top row is its first (vk::Pixels), so uv.y runs down from the top.
constexpr GLfloat kCorners[6] = {-1, -1, 3, -1, -1, 3};

GLuint compileShader(GLenum kind, const char* source, std::string& error) {
  const GLuint s = REAL(glCreateShader)(kind);
  REAL(glShaderSource)(s, 1, &source, nullptr);
  REAL(glCompileShader)(s);
  GLint ok = GL_FALSE;
  REAL(glGetShaderiv)(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char info[256] = {};
    REAL(glGetShaderInfoLog)(s, sizeof info, nullptr, info);
    error = std::string("the layer's shader does not compile: ") + info;
    REAL(glDeleteShader)(s);
    return 0;
  }
  return s;
}

// The program, linked with its sampler on unit 0. Called with the
// program's current program saved (it is changed here).
bool makeProgram(const Caps& caps, Objects& o, std::string& error) {
  const bool core = !caps.es;
  const GLuint vs = compileShader(GL_VERTEX_SHADER, core ? kVertexCore : kVertexEs, error);
  const GLuint fs = vs ? compileShader(GL_FRAGMENT_SHADER, core ? kFragmentCore : kFragmentEs, error) : 0;
  if (!fs) {
    if (vs) REAL(glDeleteShader)(vs);
    return false;
  }
  const GLuint p = REAL(glCreateProgram)();
  REAL(glAttachShader)(p, vs);
  REAL(glAttachShader)(p, fs);
  REAL(glBindAttribLocation)(p, 0, "corner");
  REAL(glLinkProgram)(p);
  REAL(glDeleteShader)(vs);  // flagged: they go with the program
  REAL(glDeleteShader)(fs);
  GLint ok = GL_FALSE;
  REAL(glGetProgramiv)(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char info[256] = {};
    REAL(glGetProgramInfoLog)(p, sizeof info, nullptr, info);
    error = std::string("the layer's program does not link: ") + info;
    REAL(glDeleteProgram)(p);
    return false;
  }
  REAL(glUseProgram)(p);
  REAL(glUniform1i)(REAL(glGetUniformLocation)(p, "image"), 0);
  o.program = p;
  return true;
}

// The texture (nearest, clamped: an image of the window's size maps 1:1),
// the corners' buffer and, where there are vertex array objects, one
// holding attribute 0. Called with every binding it changes saved, the
// active unit 0 and no vertex array bound... or the program's (restored).
bool makeObjects(const Caps& caps, Objects& o, bool vaos, std::string& error) {
  if (!makeProgram(caps, o, error)) return false;
  REAL(glGenTextures)(1, &o.texture);
  REAL(glBindTexture)(GL_TEXTURE_2D, o.texture);
  auto parameter = REAL(glTexParameteri);
  parameter(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  parameter(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  parameter(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  parameter(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  REAL(glGenBuffers)(1, &o.buffer);
  REAL(glBindBuffer)(GL_ARRAY_BUFFER, o.buffer);
  REAL(glBufferData)(GL_ARRAY_BUFFER, sizeof kCorners, kCorners, GL_STATIC_DRAW);
  if (vaos) {
    REAL(glGenVertexArrays)(1, &o.vao);
    REAL(glBindVertexArray)(o.vao);
    REAL(glVertexAttribPointer)(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    REAL(glEnableVertexAttribArray)(0);
  }
  return true;
}

// ---------------------------------------------------------------- what the program had

// Vertex attribute 0 on ES 2, where the layer has no vertex array object of its own.
struct Attrib {
  GLint enabled = 0, size = 4, type = GL_FLOAT, stride = 0, normalized = 0, buffer = 0, divisor = 0;
  void* pointer = nullptr;
};

struct ShaderSaved {
  GLint program = 0, vao = 0, array_buffer = 0, unpack_buffer = 0, draw_fbo = 0;
  GLint active_texture = GL_TEXTURE0, texture = 0, sampler = 0;
  GLint unpack[6] = {4, 0, 0, 0, 0, 0};  // alignment, row length, skip rows, skip pixels, swap bytes, lsb first
  GLint draw_buffer = GL_BACK;
  GLfloat viewport[4] = {};
  GLboolean colour_mask[4] = {GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE};
  GLint polygon_mode[2] = {GL_FILL, GL_FILL};
  bool debug_output = false;
  Attrib attrib;
  std::vector<GLenum> turned_off;               // capabilities turned off (index 0 for the indexed ones)
  bool blend_off = false, scissor_off = false;  // index 0 of the indexed blend and scissor enables
};

// What this context has of the state the drawing changes.
struct Features {
  bool vaos = false;          // core, ES 3
  bool samplers = false;      // GL 3.3, ES 3
  bool unpack_rows = false;   // UNPACK_ROW_LENGTH and SKIP_*: ES 3, core
  bool pbo = false;           // PIXEL_UNPACK_BUFFER: ES 3, core
  bool fbo_draw = false;      // a separate draw framebuffer binding: ES 3, core
  bool draw_buffers = false;  // glDrawBuffers of the default framebuffer: ES 3 (core: glDrawBuffer)
  bool indexed = false;       // glColorMaski, glEnablei(GL_BLEND): core 3.0+, ES 3.2
  bool viewports = false;     // viewport arrays (glViewportIndexedf, glEnablei(GL_SCISSOR_TEST)): GL 4.1
  bool divisor = false;       // ES 2: EXT/ANGLE/NV instanced arrays
  bool debug = false;         // GL_DEBUG_OUTPUT: GL 4.3, ES 3.2, KHR_debug
  bool swap_bytes = false;    // UNPACK_SWAP_BYTES and UNPACK_LSB_FIRST: core
};

Features featuresOf(const Caps& caps) {
  Features f;
  const bool es3 = caps.es && caps.major >= 3, core = !caps.es;
  f.vaos = core || es3;
  f.samplers = es3 || caps.at_least(3, 3) || (core && hasExtension(caps, "GL_ARB_sampler_objects"));
  f.unpack_rows = f.pbo = f.fbo_draw = core || es3;
  f.draw_buffers = es3;
  f.indexed = core || (es3 && (caps.at_least(3, 2) || hasExtension(caps, "GL_OES_draw_buffers_indexed") ||
                               hasExtension(caps, "GL_EXT_draw_buffers_indexed")));
  f.viewports = core && (caps.at_least(4, 1) || hasExtension(caps, "GL_ARB_viewport_array"));
  f.divisor = caps.es && caps.major == 2 &&
              (hasExtension(caps, "GL_EXT_instanced_arrays") || hasExtension(caps, "GL_ANGLE_instanced_arrays") ||
               hasExtension(caps, "GL_NV_instanced_arrays"));
  f.swap_bytes = core;
  f.debug = caps.at_least(4, 3) || (caps.es && caps.at_least(3, 2)) || hasExtension(caps, "GL_KHR_debug");
  return f;
}

void saveAttrib(const Features& f, Attrib& a) {
  auto get = REAL(glGetVertexAttribiv);
  get(0, GL_VERTEX_ATTRIB_ARRAY_ENABLED, &a.enabled);
  get(0, GL_VERTEX_ATTRIB_ARRAY_SIZE, &a.size);
  get(0, GL_VERTEX_ATTRIB_ARRAY_TYPE, &a.type);
  get(0, GL_VERTEX_ATTRIB_ARRAY_STRIDE, &a.stride);
  get(0, GL_VERTEX_ATTRIB_ARRAY_NORMALIZED, &a.normalized);
  get(0, GL_VERTEX_ATTRIB_ARRAY_BUFFER_BINDING, &a.buffer);
  if (f.divisor) get(0, GL_VERTEX_ATTRIB_ARRAY_DIVISOR, &a.divisor);
  REAL(glGetVertexAttribPointerv)(0, GL_VERTEX_ATTRIB_ARRAY_POINTER, &a.pointer);
}

void restoreAttrib(const Features& f, const Attrib& a) {
  REAL(glBindBuffer)(GL_ARRAY_BUFFER, GLuint(a.buffer));
  REAL(glVertexAttribPointer)(0, a.size, GLenum(a.type), GLboolean(a.normalized), a.stride, a.pointer);
  if (a.enabled)
    REAL(glEnableVertexAttribArray)(0);
  else
    REAL(glDisableVertexAttribArray)(0);
  if (f.divisor) CALL(glVertexAttribDivisor, (0, GLuint(a.divisor)));
}

void saveBindings(const Features& f, ShaderSaved& s) {
  auto get = REAL(glGetIntegerv);
  get(GL_CURRENT_PROGRAM, &s.program);
  if (f.vaos) get(GL_VERTEX_ARRAY_BINDING, &s.vao);
  get(GL_ARRAY_BUFFER_BINDING, &s.array_buffer);
  if (f.pbo) get(GL_PIXEL_UNPACK_BUFFER_BINDING, &s.unpack_buffer);
  get(f.fbo_draw ? GL_DRAW_FRAMEBUFFER_BINDING : GL_FRAMEBUFFER_BINDING, &s.draw_fbo);
  get(GL_ACTIVE_TEXTURE, &s.active_texture);
  get(GL_UNPACK_ALIGNMENT, &s.unpack[0]);
  if (f.unpack_rows) {
    get(GL_UNPACK_ROW_LENGTH, &s.unpack[1]);
    get(GL_UNPACK_SKIP_ROWS, &s.unpack[2]);
    get(GL_UNPACK_SKIP_PIXELS, &s.unpack[3]);
  }
  if (f.swap_bytes) {
    get(GL_UNPACK_SWAP_BYTES, &s.unpack[4]);
    get(GL_UNPACK_LSB_FIRST, &s.unpack[5]);
  }
  if (!f.vaos) saveAttrib(f, s.attrib);
}

// The capabilities that would change what the triangle writes, turned off
// (and listed in s to be turned on again); those this context lacks are
// not asked about (asking would raise GL_INVALID_ENUM).
void turnOff(const Caps& caps, const Features& f, ShaderSaved& s) {
  auto isEnabled = REAL(glIsEnabled);
  auto disable = REAL(glDisable);
  auto off = [&](GLenum cap) {
    if (!isEnabled(cap)) return;
    s.turned_off.push_back(cap);
    disable(cap);
  };
  const bool core = !caps.es, es3 = caps.es && caps.major >= 3;
  for (GLenum cap : {GLenum(GL_CULL_FACE), GLenum(GL_DEPTH_TEST), GLenum(GL_DITHER), GLenum(GL_POLYGON_OFFSET_FILL),
                     GLenum(GL_SAMPLE_ALPHA_TO_COVERAGE), GLenum(GL_SAMPLE_COVERAGE), GLenum(GL_STENCIL_TEST)})
    off(cap);
  // glDisable(GL_BLEND) would turn blending off for every draw buffer, and
  // glEnable back on for all of them: only draw buffer 0 is drawn.
  if (f.indexed) {
    if ((s.blend_off = REAL(glIsEnabledi)(GL_BLEND, 0))) REAL(glDisablei)(GL_BLEND, 0);
  } else {
    off(GL_BLEND);
  }
  if (f.viewports) {
    if ((s.scissor_off = REAL(glIsEnabledi)(GL_SCISSOR_TEST, 0))) REAL(glDisablei)(GL_SCISSOR_TEST, 0);
  } else {
    off(GL_SCISSOR_TEST);
  }
  if (core || es3) off(GL_RASTERIZER_DISCARD);
  if (es3 || (core && caps.at_least(4, 3))) off(GL_PRIMITIVE_RESTART_FIXED_INDEX);
  if (core) off(GL_PRIMITIVE_RESTART);
  if (core ? caps.at_least(3, 2) : caps.at_least(3, 1)) off(GL_SAMPLE_MASK);
  if (core ? caps.at_least(4, 0) : caps.at_least(3, 2)) off(GL_SAMPLE_SHADING);
  if (core) {
    for (GLenum cap :
         {GLenum(GL_MULTISAMPLE), GLenum(GL_FRAMEBUFFER_SRGB), GLenum(GL_POLYGON_SMOOTH), GLenum(GL_COLOR_LOGIC_OP)})
      off(cap);
  } else {
    if (hasExtension(caps, "GL_EXT_multisample_compatibility")) off(GL_MULTISAMPLE);
    if (hasExtension(caps, "GL_EXT_sRGB_write_control")) off(GL_FRAMEBUFFER_SRGB);
  }
  // Our vertex shader writes no gl_ClipDistance: enabled ones are undefined.
  if (core || hasExtension(caps, "GL_EXT_clip_cull_distance")) {
    GLint n = 0;
    REAL(glGetIntegerv)(GL_MAX_CLIP_DISTANCES, &n);
    for (GLint i = 0; i < n && i < 32; ++i) off(GLenum(GL_CLIP_DISTANCE0 + i));
  }
}

void turnOnAgain(const ShaderSaved& s) {
  for (GLenum cap : s.turned_off) REAL(glEnable)(cap);
  if (s.blend_off) REAL(glEnablei)(GL_BLEND, 0);
  if (s.scissor_off) REAL(glEnablei)(GL_SCISSOR_TEST, 0);
}

// Viewport 0 over the drawable, colour mask 0 open, polygons filled, the
// default framebuffer's colour buffer drawn (the framebuffer already bound).
void setFixedState(const Caps& caps, const Features& f, bool doublebuffer, GLint w, GLint h, ShaderSaved& s) {
  if (f.viewports) {
    REAL(glGetFloati_v)(GL_VIEWPORT, 0, s.viewport);
    REAL(glViewportIndexedf)(0, 0, 0, GLfloat(w), GLfloat(h));
  } else {
    GLint vp[4] = {};
    REAL(glGetIntegerv)(GL_VIEWPORT, vp);
    for (int i = 0; i < 4; ++i) s.viewport[i] = GLfloat(vp[i]);
    REAL(glViewport)(0, 0, w, h);
  }
  if (f.indexed) {
    REAL(glGetBooleani_v)(GL_COLOR_WRITEMASK, 0, s.colour_mask);
    REAL(glColorMaski)(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  } else {
    REAL(glGetBooleanv)(GL_COLOR_WRITEMASK, s.colour_mask);
    REAL(glColorMask)(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  }
  if (!caps.es) {
    REAL(glGetIntegerv)(GL_POLYGON_MODE, s.polygon_mode);
    if (s.polygon_mode[0] != GL_FILL) REAL(glPolygonMode)(GL_FRONT_AND_BACK, GL_FILL);
    REAL(glGetIntegerv)(GL_DRAW_BUFFER, &s.draw_buffer);
    const bool ok = doublebuffer ? s.draw_buffer == GL_BACK || s.draw_buffer == GL_BACK_LEFT
                                 : s.draw_buffer == GL_FRONT || s.draw_buffer == GL_FRONT_LEFT;
    if (!ok) REAL(glDrawBuffer)(doublebuffer ? GL_BACK : GL_FRONT);
  } else if (f.draw_buffers) {
    REAL(glGetIntegerv)(GL_DRAW_BUFFER0, &s.draw_buffer);
    const GLenum back = GL_BACK;
    if (s.draw_buffer != GL_BACK) REAL(glDrawBuffers)(1, &back);
  }
}

void restoreFixedState(const Caps& caps, const Features& f, bool doublebuffer, const ShaderSaved& s) {
  if (!caps.es) {
    const bool ok = doublebuffer ? s.draw_buffer == GL_BACK || s.draw_buffer == GL_BACK_LEFT
                                 : s.draw_buffer == GL_FRONT || s.draw_buffer == GL_FRONT_LEFT;
    if (!ok) REAL(glDrawBuffer)(GLenum(s.draw_buffer));
    if (s.polygon_mode[0] != GL_FILL) REAL(glPolygonMode)(GL_FRONT_AND_BACK, GLenum(s.polygon_mode[0]));
  } else if (f.draw_buffers && s.draw_buffer != GL_BACK) {
    const GLenum buffer = GLenum(s.draw_buffer);
    REAL(glDrawBuffers)(1, &buffer);
  }
  const GLboolean* m = s.colour_mask;
  if (f.indexed)
    REAL(glColorMaski)(0, m[0], m[1], m[2], m[3]);
  else
    REAL(glColorMask)(m[0], m[1], m[2], m[3]);
  if (f.viewports)
    REAL(glViewportIndexedfv)(0, s.viewport);
  else
    REAL(glViewport)(GLint(s.viewport[0]), GLint(s.viewport[1]), GLsizei(s.viewport[2]), GLsizei(s.viewport[3]));
}

// The unpack state glTexSubImage2D reads, set to tightly packed rows from
// client memory; restored by restoreUnpack.
void setUnpack(const Features& f, const ShaderSaved& s) {
  auto store = REAL(glPixelStorei);
  if (s.unpack_buffer) REAL(glBindBuffer)(GL_PIXEL_UNPACK_BUFFER, 0);
  if (s.unpack[0] != 4) store(GL_UNPACK_ALIGNMENT, 4);
  const GLenum names[6] = {GL_UNPACK_ALIGNMENT,   GL_UNPACK_ROW_LENGTH, GL_UNPACK_SKIP_ROWS,
                           GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST};
  for (int i = 1; i < 6; ++i)
    if (s.unpack[i] != 0 && (i < 4 ? f.unpack_rows : f.swap_bytes)) store(names[i], 0);
}

void restoreUnpack(const Features& f, const ShaderSaved& s) {
  auto store = REAL(glPixelStorei);
  const GLenum names[6] = {GL_UNPACK_ALIGNMENT,   GL_UNPACK_ROW_LENGTH, GL_UNPACK_SKIP_ROWS,
                           GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST};
  if (s.unpack[0] != 4) store(GL_UNPACK_ALIGNMENT, s.unpack[0]);
  for (int i = 1; i < 6; ++i)
    if (s.unpack[i] != 0 && (i < 4 ? f.unpack_rows : f.swap_bytes)) store(names[i], s.unpack[i]);
  if (s.unpack_buffer) REAL(glBindBuffer)(GL_PIXEL_UNPACK_BUFFER, GLuint(s.unpack_buffer));
}

// The image into the texture (bound to unit 0, the active unit), specified
// again when its size changed.
void upload(const Caps& caps, const vk::Pixels& px, Objects& o) {
  const GLsizei w = GLsizei(px.width), h = GLsizei(px.height);
  if (w != o.width || h != o.height) {
    // ES 2 takes unsized formats only.
    const GLint internal = caps.es && caps.major < 3 ? GL_RGBA : GL_RGBA8;
    REAL(glTexImage2D)(GL_TEXTURE_2D, 0, internal, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, px.rgba.data());
    o.width = w;
    o.height = h;
  } else {
    REAL(glTexSubImage2D)(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.rgba.data());
  }
}

// The triangle, with the layer's program and vertices (state saved before).
void drawTriangle(const Features& f, const Objects& o) {
  REAL(glUseProgram)(o.program);
  if (f.vaos) {
    REAL(glBindVertexArray)(o.vao);
  } else {
    REAL(glBindBuffer)(GL_ARRAY_BUFFER, o.buffer);
    REAL(glVertexAttribPointer)(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    REAL(glEnableVertexAttribArray)(0);
    if (f.divisor) CALL(glVertexAttribDivisor, (0, 0));
  }
  REAL(glDrawArrays)(GL_TRIANGLES, 0, 3);
}

// ---------------------------------------------------------------- frames left alone, errors

// Why the frame must be left as the program drew it.
enum class Leave { No, FeedbackActive, QueryActive, ProgramDeleted };

// Our draw would be captured by the program's transform feedback (or fail),
// be counted by its query, or delete its program when unbound.
Leave leaveAlone(const Caps& caps, GLint program) {
  auto get = REAL(glGetIntegerv);
  const bool core = !caps.es, es3 = caps.es && caps.major >= 3;
  if (es3 || (core && (caps.at_least(4, 0) || hasExtension(caps, "GL_ARB_transform_feedback2")))) {
    GLint active = 0, paused = 0;
    get(GL_TRANSFORM_FEEDBACK_ACTIVE, &active);
    get(GL_TRANSFORM_FEEDBACK_PAUSED, &paused);
    if (active && !paused) return Leave::FeedbackActive;
  }
  std::vector<GLenum> targets;
  if (core) {
    targets = {GL_SAMPLES_PASSED, GL_PRIMITIVES_GENERATED, GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN};
    if (caps.at_least(3, 3)) targets.insert(targets.end(), {GL_ANY_SAMPLES_PASSED, GL_TIME_ELAPSED});
    if (caps.at_least(4, 3)) targets.push_back(GL_ANY_SAMPLES_PASSED_CONSERVATIVE);
  } else if (es3) {
    targets = {GL_ANY_SAMPLES_PASSED, GL_ANY_SAMPLES_PASSED_CONSERVATIVE, GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN};
    if (caps.at_least(3, 2)) targets.push_back(GL_PRIMITIVES_GENERATED);
  }
  for (GLenum t : targets) {
    GLint q = 0;
    REAL(glGetQueryiv)(t, GL_CURRENT_QUERY, &q);
    if (q) return Leave::QueryActive;
  }
  if (program) {
    GLint deleted = GL_FALSE;
    REAL(glGetProgramiv)(GLuint(program), GL_DELETE_STATUS, &deleted);
    if (deleted) return Leave::ProgramDeleted;
  }
  return Leave::No;
}

// Logs once why frames are left alone (not for transform feedback, which
// the compatibility path also skips without a word).
void logLeave(Leave why) {
  static std::atomic<bool> query{false}, deleted{false};
  if (why == Leave::QueryActive)
    logOnce(query,
            "a query of the program is active at the end of its frame; such frames are left as the program drew them");
  if (why == Leave::ProgramDeleted)
    logOnce(deleted, "the current GL program is flagged for deletion; such frames are left as the program drew them");
}

// Raises e again without changing any state; false for the codes no call
// can raise harmlessly on ES and core contexts.
bool raiseAgain(GLenum e, const Caps& caps, Objects* o) {
  switch (e) {
    case GL_INVALID_ENUM: {
      GLint dummy[16];
      REAL(glGetIntegerv)(GL_NONE, dummy);
      return true;
    }
    case GL_INVALID_VALUE:
      REAL(glLineWidth)(-1.0f);  // "width less than or equal to zero", ES and core alike
      return true;
    case GL_INVALID_OPERATION: {
      // A shader object's name where a program's is wanted.
      if (!o) return false;
      if (!o->probe) o->probe = REAL(glCreateShader)(GL_VERTEX_SHADER);
      if (!o->probe) return false;
      GLint dummy = 0;
      REAL(glGetProgramiv)(o->probe, GL_DELETE_STATUS, &dummy);
      return true;
    }
    case GL_INVALID_FRAMEBUFFER_OPERATION: {
      const GLenum target = caps.es && caps.major < 3 ? GL_FRAMEBUFFER : GL_DRAW_FRAMEBUFFER;
      if (REAL(glCheckFramebufferStatus)(target) == GL_FRAMEBUFFER_COMPLETE) return false;
      REAL(glClear)(0);
      return true;
    }
    default:
      return false;
  }
}

void restoreErrors(const Pending& pending, const Caps& caps, const Features& f, Objects* o) {
  if (pending.n == 0) return;
  const bool debug = f.debug && REAL(glIsEnabled)(GL_DEBUG_OUTPUT);
  if (debug) REAL(glDisable)(GL_DEBUG_OUTPUT);
  static std::atomic<bool> once{false};
  for (int i = 0; i < pending.n; ++i)
    if (!raiseAgain(GLenum(pending.codes[i]), caps, o)) {
      char what[96];
      std::snprintf(what, sizeof what, "the program's pending GL error 0x%04x could not be kept", pending.codes[i]);
      logOnce(once, what);
    }
  if (debug) REAL(glEnable)(GL_DEBUG_OUTPUT);
}

// Our own errors, read and cleared; the first one, or GL_NO_ERROR.
GLenum ownErrors() {
  GLenum first = GL_NO_ERROR;
  for (int i = 0; i < 8; ++i) {
    const GLenum e = REAL(glGetError)();
    if (e == GL_NO_ERROR) break;
    if (first == GL_NO_ERROR) first = e;
  }
  return first;
}

// Every command this file calls (the optional ones are checked where used).
bool haveCommands(const Features& f) {
  const void* all[] = {realProc(Cmd::glGetIntegerv),
                       realProc(Cmd::glGetBooleanv),
                       realProc(Cmd::glIsEnabled),
                       realProc(Cmd::glEnable),
                       realProc(Cmd::glDisable),
                       realProc(Cmd::glGetError),
                       realProc(Cmd::glCreateShader),
                       realProc(Cmd::glShaderSource),
                       realProc(Cmd::glCompileShader),
                       realProc(Cmd::glGetShaderiv),
                       realProc(Cmd::glGetShaderInfoLog),
                       realProc(Cmd::glDeleteShader),
                       realProc(Cmd::glCreateProgram),
                       realProc(Cmd::glAttachShader),
                       realProc(Cmd::glBindAttribLocation),
                       realProc(Cmd::glLinkProgram),
                       realProc(Cmd::glGetProgramiv),
                       realProc(Cmd::glGetProgramInfoLog),
                       realProc(Cmd::glDeleteProgram),
                       realProc(Cmd::glUseProgram),
                       realProc(Cmd::glUniform1i),
                       realProc(Cmd::glGetUniformLocation),
                       realProc(Cmd::glGenTextures),
                       realProc(Cmd::glBindTexture),
                       realProc(Cmd::glTexParameteri),
                       realProc(Cmd::glTexImage2D),
                       realProc(Cmd::glTexSubImage2D),
                       realProc(Cmd::glGenBuffers),
                       realProc(Cmd::glBindBuffer),
                       realProc(Cmd::glBufferData),
                       realProc(Cmd::glVertexAttribPointer),
                       realProc(Cmd::glEnableVertexAttribArray),
                       realProc(Cmd::glDisableVertexAttribArray),
                       realProc(Cmd::glGetVertexAttribiv),
                       realProc(Cmd::glGetVertexAttribPointerv),
                       realProc(Cmd::glDrawArrays),
                       realProc(Cmd::glViewport),
                       realProc(Cmd::glColorMask),
                       realProc(Cmd::glPixelStorei),
                       realProc(Cmd::glActiveTexture),
                       realProc(Cmd::glBindFramebuffer),
                       realProc(Cmd::glCheckFramebufferStatus),
                       realProc(Cmd::glClear),
                       realProc(Cmd::glLineWidth)};
  for (const void* p : all)
    if (!p) return false;
  if (f.vaos && (!REAL(glGenVertexArrays) || !REAL(glBindVertexArray))) return false;
  if (f.samplers && !REAL(glBindSampler)) return false;
  if (f.indexed &&
      (!REAL(glIsEnabledi) || !REAL(glEnablei) || !REAL(glDisablei) || !REAL(glColorMaski) || !REAL(glGetBooleani_v)))
    return false;
  if (f.viewports && (!REAL(glGetFloati_v) || !REAL(glViewportIndexedf) || !REAL(glViewportIndexedfv))) return false;
  if (f.draw_buffers && !REAL(glDrawBuffers)) return false;
  if (f.pbo && !REAL(glGetQueryiv)) return false;  // core and ES 3: their queries are asked about
  return true;
}

// Whether the default framebuffer has a back buffer (it is bound).
bool doubleBuffered(const Caps& caps, const FrameTarget& target) {
  if (!caps.es) {
    GLboolean d = GL_FALSE;
    REAL(glGetBooleanv)(GL_DOUBLEBUFFER, &d);
    return d == GL_TRUE;
  }
  // ES has no GL_DOUBLEBUFFER: EGL knows; an ES context through GLX draws
  // into a double-buffered window.
  if (target.api == uint8_t(Context::Api::Egl)) return eglBackBuffered();
  return target.api != uint8_t(Context::Api::OSMesa);
}

// The program's bindings of unit 0 and its sampler put back, then the rest
// of what showWithShader changed, in the reverse order.
void restoreAll(const Caps& caps, const Features& f, bool doublebuffer, const ShaderSaved& s) {
  REAL(glBindTexture)(GL_TEXTURE_2D, GLuint(s.texture));
  if (s.sampler) REAL(glBindSampler)(0, GLuint(s.sampler));
  REAL(glActiveTexture)(GLenum(s.active_texture));
  restoreUnpack(f, s);
  if (f.vaos)
    REAL(glBindVertexArray)(GLuint(s.vao));
  else
    restoreAttrib(f, s.attrib);
  REAL(glBindBuffer)(GL_ARRAY_BUFFER, GLuint(s.array_buffer));
  REAL(glUseProgram)(GLuint(s.program));
  restoreFixedState(caps, f, doublebuffer, s);
  turnOnAgain(s);
}

}  // namespace

bool showWithShader(const vk::Pixels& px, const FrameTarget& target, const Caps& caps, const Pending& pending,
                    std::string& error) {
  const Features f = featuresOf(caps);
  Objects* o = currentObjects();
  if (!haveCommands(f) || !o || o->failed) {
    if (o && haveCommands(f)) restoreErrors(pending, caps, f, o);
    error = !o          ? "no GL context the layer knows is current at the end of the frame"
            : o->failed ? "the layer's GL objects could not be made in this context"
                        : "the GL library lacks commands inplace needs (glCreateShader, glTexSubImage2D, ...)";
    return false;
  }
  ShaderSaved s;
  REAL(glGetIntegerv)(GL_CURRENT_PROGRAM, &s.program);
  if (const Leave why = leaveAlone(caps, s.program); why != Leave::No) {
    logLeave(why);
    restoreErrors(pending, caps, f, o);
    return true;
  }
  saveBindings(f, s);
  // Into the default framebuffer (on ES 2 this binds the read one too).
  const GLenum fb_target = f.fbo_draw ? GL_DRAW_FRAMEBUFFER : GL_FRAMEBUFFER;
  if (s.draw_fbo) REAL(glBindFramebuffer)(fb_target, 0);
  const bool doublebuffer = doubleBuffered(caps, target);
  if (doublebuffer && !target.at_swap) {
    // The frame ended before its swap (a read-back or a copy): the program
    // reads its own image, and the swap that follows shows it.
    if (s.draw_fbo) REAL(glBindFramebuffer)(fb_target, GLuint(s.draw_fbo));
    restoreErrors(pending, caps, f, o);
    return true;
  }
  GLint dw = GLint(px.width), dh = GLint(px.height);
  if (int w = 0, h = 0; !config().present.size.empty() && drawableSize(target, w, h)) {
    dw = w;
    dh = h;
  }
  if (f.debug && (s.debug_output = REAL(glIsEnabled)(GL_DEBUG_OUTPUT))) REAL(glDisable)(GL_DEBUG_OUTPUT);
  turnOff(caps, f, s);
  setFixedState(caps, f, doublebuffer, dw, dh, s);
  setUnpack(f, s);
  REAL(glActiveTexture)(GL_TEXTURE0);
  REAL(glGetIntegerv)(GL_TEXTURE_BINDING_2D, &s.texture);
  if (f.samplers) {
    REAL(glGetIntegerv)(GL_SAMPLER_BINDING, &s.sampler);
    if (s.sampler) REAL(glBindSampler)(0, 0);
  }
  const bool made = o->program || makeObjects(caps, *o, f.vaos, error);
  if (made) {
    REAL(glBindTexture)(GL_TEXTURE_2D, o->texture);
    upload(caps, px, *o);
    drawTriangle(f, *o);
  }
  restoreAll(caps, f, doublebuffer, s);
  if (s.draw_fbo) REAL(glBindFramebuffer)(fb_target, GLuint(s.draw_fbo));

  const GLenum ours = ownErrors();
  restoreErrors(pending, caps, f, o);
  if (s.debug_output) REAL(glEnable)(GL_DEBUG_OUTPUT);
  if (!made) {
    o->failed = true;
    return false;
  }
  if (ours != GL_NO_ERROR) {
    char what[96];
    std::snprintf(what, sizeof what, "GL error 0x%04x while drawing the styled image", ours);
    error = what;
    return false;
  }
  return true;
}

}  // namespace restyle::intercept::inplace
