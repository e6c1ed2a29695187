// The inplace present mode: the styled image is written into the program's
// own framebuffer (the back buffer before the real glXSwapBuffers or
// eglSwapBuffers, the single buffer or OSMesa buffer before the real
// glFinish), on the frame's thread, with the program's context current. On
// compatibility contexts (this file) with the real glDrawPixels.
//
// Everything the drawing touches is put back before returning:
//   - glPushAttrib(GL_ALL_ATTRIB_BITS) / glPushClientAttrib(GL_CLIENT_PIXEL_STORE_BIT)
//     cover the enables, viewport, scissor, colour and depth masks, draw
//     buffer, raster position, pixel zoom and transfer modes, the active
//     texture unit and the pixel store unpack state. They are pushed after
//     the draw framebuffer is switched to the default one, so the draw buffer
//     saved and restored is the default framebuffer's own.
//   - saved and restored by hand (the attribute stacks do not hold them, or
//     Mesa's glPopAttrib does not put them back): every capability turned
//     off (GL_RASTERIZER_DISCARD and GL_COLOR_SUM among them), the current program and program pipeline, the draw framebuffer binding
//     (read too with EXT_framebuffer_object), the PIXEL_UNPACK buffer binding,
//     GL_DEBUG_OUTPUT, the active texture unit, and, on contexts before GL
//     1.4 (no glWindowPos), the modelview and projection matrices.
//   - GL errors: the program's pending errors are read first (glGetError),
//     the layer's own are read and cleared after drawing, and the program's
//     are raised again with calls that change no state (GL_INVALID_ENUM,
//     GL_INVALID_VALUE, GL_INVALID_OPERATION, GL_STACK_OVERFLOW,
//     GL_STACK_UNDERFLOW, GL_INVALID_FRAMEBUFFER_OPERATION when its draw
//     framebuffer is incomplete), with GL_DEBUG_OUTPUT off so that its debug
//     callback does not hear of them twice. GL_OUT_OF_MEMORY and the other
//     rare codes cannot be raised again: they are logged once and lost.
//     Mesa keeps one error flag, so this restores exactly what glGetError
//     would have told the program.
// The frame is left as the program drew it (return true, nothing drawn)
// when: a double-buffered GLX frame ended before its swap (at a glReadPixels
// or copy: what the program reads back stays its own image), a display list
// is being compiled, an attribute stack is full, the current program is
// flagged for deletion (unbinding it would delete it), transform feedback is
// active, or the context was lost.
// Core-profile and OpenGL ES contexts have no glDrawPixels and no attribute
// stacks: showInplace reads their pending errors and hands them to
// inplace_shader.cpp, which draws the image as a textured triangle with a
// program of the layer's own and puts back by hand what it changes.
// The layer's calls go through realProc, so the mirror never records them.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <vector>

#include "intercept/dispatch.h"
#include "intercept/inplace.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/present.h"
#include "vk/target.h"

#ifndef GL_CONTEXT_LOST
#define GL_CONTEXT_LOST 0x0507
#endif
#ifndef GL_DEBUG_OUTPUT
#define GL_DEBUG_OUTPUT 0x92E0
#endif

namespace restyle::intercept {

namespace inplace {

void logOnce(std::atomic<bool>& flag, const char* what) {
  if (!flag.exchange(true)) log("inplace: %s", what);
}

bool hasExtension(const Caps& caps, const char* name) {
  if (caps.major >= 3) {
    auto getStringi = REAL(glGetStringi);
    auto getIntegerv = REAL(glGetIntegerv);
    if (!getStringi || !getIntegerv) return false;
    GLint n = 0;
    getIntegerv(GL_NUM_EXTENSIONS, &n);
    for (GLint i = 0; i < n; ++i) {
      const auto* e = reinterpret_cast<const char*>(getStringi(GL_EXTENSIONS, GLuint(i)));
      if (e && std::strcmp(e, name) == 0) return true;
    }
    return false;
  }
  auto getString = REAL(glGetString);
  const auto* all = getString ? reinterpret_cast<const char*>(getString(GL_EXTENSIONS)) : nullptr;
  if (!all) return false;
  const size_t len = std::strlen(name);
  for (const char* p = all; (p = std::strstr(p, name)) != nullptr; p += len) {
    const bool starts = p == all || p[-1] == ' ';
    const bool ends = p[len] == 0 || p[len] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

namespace {

// EGL, typed by hand (EGL's headers would bring in Xlib's macros).
using EglGetCurrentDisplay = void* (*)();
using EglGetCurrentSurface = void* (*)(int32_t);
using EglQuerySurface = unsigned (*)(void*, void*, int32_t, int32_t*);
constexpr int32_t kEglDraw = 0x3059, kEglWidth = 0x3057, kEglHeight = 0x3056, kEglRenderBuffer = 0x3086,
                  kEglBackBuffer = 0x3084;

// eglQuerySurface of the current draw surface; false without one.
bool queryEglSurface(int32_t attribute, int32_t& value) {
  static RealSymbol display_symbol("eglGetCurrentDisplay"), surface_symbol("eglGetCurrentSurface"),
      query_symbol("eglQuerySurface");
  const auto display = reinterpret_cast<EglGetCurrentDisplay>(display_symbol.get());
  const auto surface = reinterpret_cast<EglGetCurrentSurface>(surface_symbol.get());
  const auto query = reinterpret_cast<EglQuerySurface>(query_symbol.get());
  if (!display || !surface || !query) return false;
  void* d = display();
  void* s = surface(kEglDraw);
  return d && s && query(d, s, attribute, &value) != 0;
}

}  // namespace

bool eglBackBuffered() {
  int32_t buffer = 0;
  return queryEglSurface(kEglRenderBuffer, buffer) && buffer == kEglBackBuffer;
}

bool drawableSize(const FrameTarget& target, int& w, int& h) {
  if (target.api == uint8_t(Context::Api::Glx) && target.display && target.drawable) {
    // glXQueryDrawable (GLX 1.3), typed by hand: the X headers' macros
    // (None, Bool, Status, Always) would clash with the layer's names.
    using QueryDrawable = void (*)(void*, unsigned long, int, unsigned int*);
    constexpr int kGlxWidth = 0x801D, kGlxHeight = 0x801E;
    if (auto query = reinterpret_cast<QueryDrawable>(realProc(Cmd::glXQueryDrawable))) {
      unsigned int qw = 0, qh = 0;
      query(target.display, target.drawable, kGlxWidth, &qw);
      query(target.display, target.drawable, kGlxHeight, &qh);
      if (qw && qh) {
        w = GLint(qw);
        h = GLint(qh);
        return true;
      }
    }
  }
  if (target.api == uint8_t(Context::Api::Egl)) {
    int32_t ew = 0, eh = 0;
    if (queryEglSurface(kEglWidth, ew) && queryEglSurface(kEglHeight, eh) && ew > 0 && eh > 0) {
      w = ew;
      h = eh;
      return true;
    }
  }
  if (target.api == uint8_t(Context::Api::OSMesa)) {
    using GetIntegerv = void (*)(GLint, GLint*);
    static auto get = reinterpret_cast<GetIntegerv>(realSymbol("OSMesaGetIntegerv"));
    if (get) {
      GLint ow = 0, oh = 0;
      get(OSMESA_WIDTH, &ow);
      get(OSMESA_HEIGHT, &oh);
      if (ow > 0 && oh > 0) {
        w = ow;
        h = oh;
        return true;
      }
    }
  }
  GLint vp[4] = {0, 0, 0, 0};
  CALL(glGetIntegerv, (GL_VIEWPORT, vp));
  if (vp[2] <= 0 || vp[3] <= 0) return false;
  w = vp[0] + vp[2];
  h = vp[1] + vp[3];
  return true;
}

}  // namespace inplace

namespace {

using inplace::Caps;
using inplace::hasExtension;
using inplace::logOnce;
using inplace::Pending;

// Raises `e` again without changing any state; false for the codes no call
// can raise harmlessly.
bool raiseAgain(GLenum e, const Caps& caps) {
  auto getIntegerv = REAL(glGetIntegerv);
  switch (e) {
    case GL_INVALID_ENUM: {
      GLint dummy[16];
      getIntegerv(GL_NONE, dummy);
      return true;
    }
    case GL_INVALID_VALUE:
      CALL(glLineWidth, (-1.0f));
      return true;
    case GL_INVALID_OPERATION:
      CALL(glEndList, ());  // not compiling a list (checked before drawing)
      return true;
    case GL_STACK_OVERFLOW: {
      // Fill the attribute stack with empty entries, one more overflows it.
      GLint depth = 0, max = 0;
      getIntegerv(GL_ATTRIB_STACK_DEPTH, &depth);
      getIntegerv(GL_MAX_ATTRIB_STACK_DEPTH, &max);
      if (max <= 0 || max > 1024 || depth < 0 || depth > max) return false;
      for (GLint i = depth; i < max; ++i) CALL(glPushAttrib, (0));
      CALL(glPushAttrib, (0));
      for (GLint i = depth; i < max; ++i) CALL(glPopAttrib, ());
      return true;
    }
    case GL_STACK_UNDERFLOW: {
      GLint depth = 1;
      getIntegerv(GL_ATTRIB_STACK_DEPTH, &depth);
      if (depth == 0) {
        CALL(glPopAttrib, ());
        return true;
      }
      getIntegerv(GL_CLIENT_ATTRIB_STACK_DEPTH, &depth);
      if (depth == 0) {
        CALL(glPopClientAttrib, ());
        return true;
      }
      // A matrix stack holding only its top.
      GLint mode = GL_MODELVIEW;
      getIntegerv(GL_MATRIX_MODE, &mode);
      const GLenum modes[][2] = {{GL_MODELVIEW, GL_MODELVIEW_STACK_DEPTH},
                                 {GL_PROJECTION, GL_PROJECTION_STACK_DEPTH},
                                 {GL_TEXTURE, GL_TEXTURE_STACK_DEPTH}};
      for (const auto& m : modes) {
        getIntegerv(m[1], &depth);
        if (depth == 1) {
          CALL(glMatrixMode, (m[0]));
          CALL(glPopMatrix, ());
          CALL(glMatrixMode, (GLenum(mode)));
          return true;
        }
      }
      return false;
    }
    case GL_INVALID_FRAMEBUFFER_OPERATION: {
      if (!caps.at_least(3, 0)) return false;
      auto check = REAL(glCheckFramebufferStatus);
      if (!check || check(GL_DRAW_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) return false;
      CALL(glClear, (0));
      return true;
    }
    default: return false;
  }
}

void restoreErrors(const Pending& pending, const Caps& caps) {
  if (pending.n == 0) return;
  static std::atomic<bool> lost_error{false};
  bool debug = false;
  if (caps.at_least(4, 3) || hasExtension(caps, "GL_KHR_debug")) {
    debug = REAL(glIsEnabled)(GL_DEBUG_OUTPUT);
    if (debug) REAL(glDisable)(GL_DEBUG_OUTPUT);
  }
  for (int i = 0; i < pending.n; ++i)
    if (!raiseAgain(GLenum(pending.codes[i]), caps)) {
      char what[96];
      std::snprintf(what, sizeof what, "the program's pending GL error 0x%04x could not be kept", pending.codes[i]);
      logOnce(lost_error, what);
    }
  if (debug) REAL(glEnable)(GL_DEBUG_OUTPUT);
}

struct Saved {
  GLint program = 0, pipeline = 0, draw_fbo = 0, read_fbo = 0, unpack = 0, active_texture = GL_TEXTURE0;
  bool debug_output = false;
  GLfloat modelview[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  GLfloat projection[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

// What a compatibility context has of the state glDrawPixels depends on.
struct CompatFeatures {
  bool shaders = false, pipelines = false, fbo = false, fbo_ext = false, pbo = false, debug = false;
  bool multitexture = false, window_pos = false, imaging = false;
};

CompatFeatures compatFeaturesOf(const Caps& caps) {
  CompatFeatures f;
  f.shaders = caps.at_least(2, 0);
  f.pipelines = caps.at_least(4, 1) || hasExtension(caps, "GL_ARB_separate_shader_objects");
  f.fbo = caps.at_least(3, 0) || hasExtension(caps, "GL_ARB_framebuffer_object");
  f.fbo_ext = !f.fbo && hasExtension(caps, "GL_EXT_framebuffer_object");
  f.pbo = caps.at_least(2, 1) || hasExtension(caps, "GL_ARB_pixel_buffer_object");
  f.debug = caps.at_least(4, 3) || hasExtension(caps, "GL_KHR_debug");
  f.multitexture = caps.at_least(1, 3);
  f.window_pos = caps.at_least(1, 4) || hasExtension(caps, "GL_ARB_window_pos");
  f.imaging = hasExtension(caps, "GL_ARB_imaging");
  return f;
}

// Frames left as the program drew them (true): a display list being
// compiled, a full attribute stack, the current program flagged for
// deletion, transform feedback active. s.program is read here.
bool leaveAloneCompat(const Caps& caps, const CompatFeatures& f, Saved& s) {
  auto getIntegerv = REAL(glGetIntegerv);
  GLint list = 0, attrib_depth = 0, attrib_max = 0, client_depth = 0, client_max = 0;
  getIntegerv(GL_LIST_INDEX, &list);
  getIntegerv(GL_ATTRIB_STACK_DEPTH, &attrib_depth);
  getIntegerv(GL_MAX_ATTRIB_STACK_DEPTH, &attrib_max);
  getIntegerv(GL_CLIENT_ATTRIB_STACK_DEPTH, &client_depth);
  getIntegerv(GL_MAX_CLIENT_ATTRIB_STACK_DEPTH, &client_max);
  if (list != 0) return true;
  if (attrib_depth >= attrib_max || client_depth >= client_max) {
    static std::atomic<bool> once{false};
    logOnce(once, "the program's attribute stack is full; such frames are left as the program drew them");
    return true;
  }
  if (f.shaders) {
    getIntegerv(GL_CURRENT_PROGRAM, &s.program);
    if (s.program != 0) {
      GLint deleted = GL_FALSE;
      if (auto getProgramiv = REAL(glGetProgramiv)) getProgramiv(GLuint(s.program), GL_DELETE_STATUS, &deleted);
      if (deleted) {
        static std::atomic<bool> once{false};
        logOnce(once, "the current GL program is flagged for deletion; such frames are left as the program drew them");
        return true;
      }
    }
  }
  if (caps.at_least(4, 0)) {
    GLint active = 0, paused = 0;
    getIntegerv(GL_TRANSFORM_FEEDBACK_BUFFER_ACTIVE, &active);
    getIntegerv(GL_TRANSFORM_FEEDBACK_BUFFER_PAUSED, &paused);
    if (active && !paused) return true;
  }
  return false;
}

// A capability turned off, to turn on again by hand after glPopAttrib.
struct Cap {
  GLint unit;  // the texture unit of a texturing enable, else -1
  GLenum cap;
};

// Every capability that would change what glDrawPixels writes, turned off
// and listed: some are in no attribute group (GL_RASTERIZER_DISCARD), and
// Mesa's glPopAttrib leaves others (GL_COLOR_SUM) as they were set.
void turnOffCompat(const Caps& caps, const CompatFeatures& f, std::vector<Cap>& turned_off) {
  auto isEnabled = REAL(glIsEnabled);
  auto disable = REAL(glDisable);
  GLint unit_now = -1;
  auto off = [&](GLenum cap) {
    if (!isEnabled(cap)) return;
    turned_off.push_back({unit_now, cap});
    disable(cap);
  };
  for (GLenum cap : {GLenum(GL_ALPHA_TEST), GLenum(GL_BLEND), GLenum(GL_COLOR_LOGIC_OP), GLenum(GL_INDEX_LOGIC_OP),
                     GLenum(GL_DEPTH_TEST), GLenum(GL_DITHER), GLenum(GL_FOG), GLenum(GL_SCISSOR_TEST),
                     GLenum(GL_STENCIL_TEST), GLenum(GL_LIGHTING)})
    off(cap);
  if (caps.at_least(1, 3))
    for (GLenum cap : {GLenum(GL_SAMPLE_ALPHA_TO_COVERAGE), GLenum(GL_SAMPLE_ALPHA_TO_ONE), GLenum(GL_SAMPLE_COVERAGE)})
      off(cap);
  if (caps.at_least(1, 4)) off(GL_COLOR_SUM);
  if (caps.at_least(3, 0)) off(GL_RASTERIZER_DISCARD);
  if (caps.at_least(3, 2)) off(GL_SAMPLE_MASK);
  if (caps.at_least(4, 0)) off(GL_SAMPLE_SHADING);
  if (caps.at_least(3, 0) || hasExtension(caps, "GL_ARB_framebuffer_sRGB") ||
      hasExtension(caps, "GL_EXT_framebuffer_sRGB"))
    off(GL_FRAMEBUFFER_SRGB);
  if (hasExtension(caps, "GL_ARB_fragment_program")) off(GL_FRAGMENT_PROGRAM_ARB);
  if (hasExtension(caps, "GL_ATI_fragment_shader")) off(GL_FRAGMENT_SHADER_ATI);
  if (hasExtension(caps, "GL_EXT_depth_bounds_test")) off(GL_DEPTH_BOUNDS_TEST_EXT);
  if (f.imaging)
    for (GLenum cap : {GLenum(GL_COLOR_TABLE), GLenum(GL_POST_CONVOLUTION_COLOR_TABLE),
                       GLenum(GL_POST_COLOR_MATRIX_COLOR_TABLE), GLenum(GL_CONVOLUTION_1D), GLenum(GL_CONVOLUTION_2D),
                       GLenum(GL_SEPARABLE_2D), GLenum(GL_HISTOGRAM), GLenum(GL_MINMAX)})
      off(cap);
  // Texturing on every fixed-function unit.
  const bool tex3d = caps.at_least(1, 2), cube = caps.at_least(1, 3);
  const bool rect = caps.at_least(3, 1) || hasExtension(caps, "GL_ARB_texture_rectangle") ||
                    hasExtension(caps, "GL_NV_texture_rectangle");
  GLint units = 1;
  if (f.multitexture) REAL(glGetIntegerv)(GL_MAX_TEXTURE_UNITS, &units);
  units = units < 1 ? 1 : units > 32 ? 32 : units;
  auto activeTexture = f.multitexture ? REAL(glActiveTexture) : nullptr;
  for (GLint u = 0; u < units; ++u) {
    if (activeTexture) activeTexture(GLenum(GL_TEXTURE0 + u));
    else if (u > 0) break;
    unit_now = activeTexture ? GLint(u) : -1;
    off(GL_TEXTURE_1D);
    off(GL_TEXTURE_2D);
    if (tex3d) off(GL_TEXTURE_3D);
    if (cube) off(GL_TEXTURE_CUBE_MAP);
    if (rect) off(GL_TEXTURE_RECTANGLE);
  }
  if (f.window_pos) return;
  // GL 1.3 and older draw at a raster position through the matrices.
  GLint planes = 6;
  REAL(glGetIntegerv)(GL_MAX_CLIP_PLANES, &planes);
  unit_now = -1;
  for (GLint i = 0; i < planes && i < 64; ++i) off(GLenum(GL_CLIP_PLANE0 + i));
  if (hasExtension(caps, "GL_ARB_vertex_program")) off(GL_VERTEX_PROGRAM_ARB);
}

// Pixel transfer and unpack state that passes the bytes through unchanged,
// and the zoom (both under the attribute stacks).
void setPixelPath(const Caps& caps, bool doublebuffer, GLfloat zoom_x, GLfloat zoom_y) {
  auto pixelStorei = REAL(glPixelStorei);
  auto pixelTransferf = REAL(glPixelTransferf);
  REAL(glColorMask)(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  REAL(glDrawBuffer)(doublebuffer ? GL_BACK : GL_FRONT);
  for (GLenum p : {GLenum(GL_RED_SCALE), GLenum(GL_GREEN_SCALE), GLenum(GL_BLUE_SCALE), GLenum(GL_ALPHA_SCALE)})
    pixelTransferf(p, 1.0f);
  for (GLenum p : {GLenum(GL_RED_BIAS), GLenum(GL_GREEN_BIAS), GLenum(GL_BLUE_BIAS), GLenum(GL_ALPHA_BIAS)})
    pixelTransferf(p, 0.0f);
  REAL(glPixelTransferi)(GL_MAP_COLOR, GL_FALSE);
  pixelStorei(GL_UNPACK_SWAP_BYTES, GL_FALSE);
  pixelStorei(GL_UNPACK_LSB_FIRST, GL_FALSE);
  pixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  pixelStorei(GL_UNPACK_SKIP_ROWS, 0);
  pixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  pixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (caps.at_least(1, 2)) {
    pixelStorei(GL_UNPACK_IMAGE_HEIGHT, 0);
    pixelStorei(GL_UNPACK_SKIP_IMAGES, 0);
  }
  REAL(glPixelZoom)(zoom_x, zoom_y);
}

// The raster position at the window's corner (glWindowPos, or on GL 1.3
// and older through identity matrices and a viewport over the drawable),
// and an identity colour matrix; restoreRaster puts the matrices back.
void setRaster(const CompatFeatures& f, GLint dw, GLint dh, Saved& s, GLfloat* colour_matrix) {
  if (f.window_pos) {
    CALL(glWindowPos2i, (0, 0));
  } else {
    CALL(glGetFloatv, (GL_MODELVIEW_MATRIX, s.modelview));
    CALL(glGetFloatv, (GL_PROJECTION_MATRIX, s.projection));
    CALL(glMatrixMode, (GL_MODELVIEW));
    CALL(glLoadIdentity, ());
    CALL(glMatrixMode, (GL_PROJECTION));
    CALL(glLoadIdentity, ());
    CALL(glViewport, (0, 0, dw, dh));
    CALL(glRasterPos2f, (-1.0f, -1.0f));
  }
  if (f.imaging) {
    CALL(glGetFloatv, (GL_COLOR_MATRIX, colour_matrix));
    CALL(glMatrixMode, (GL_COLOR));
    CALL(glLoadIdentity, ());
  }
}

void restoreRaster(const CompatFeatures& f, const Saved& s, const GLfloat* colour_matrix) {
  if (f.imaging) CALL(glLoadMatrixf, (colour_matrix));  // matrix mode is GL_COLOR
  if (!f.window_pos) {
    CALL(glMatrixMode, (GL_PROJECTION));
    CALL(glLoadMatrixf, (s.projection));
    CALL(glMatrixMode, (GL_MODELVIEW));
    CALL(glLoadMatrixf, (s.modelview));
  }
}

// The image, bottom row first as GL wants it.
void drawImage(const vk::Pixels& px) {
  thread_local std::vector<uint8_t> flipped;
  const size_t row = size_t(px.width) * 4;
  flipped.resize(px.rgba.size());
  for (uint32_t y = 0; y < px.height; ++y)
    std::memcpy(flipped.data() + size_t(y) * row, px.rgba.data() + size_t(px.height - 1 - y) * row, row);
  REAL(glDrawPixels)(GLsizei(px.width), GLsizei(px.height), GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
}

bool haveCompatCommands() {
  const void* all[] = {realProc(Cmd::glGetIntegerv), realProc(Cmd::glGetBooleanv), realProc(Cmd::glEnable), realProc(Cmd::glDisable), realProc(Cmd::glIsEnabled),
                       realProc(Cmd::glPushAttrib), realProc(Cmd::glPopAttrib), realProc(Cmd::glPushClientAttrib), realProc(Cmd::glPopClientAttrib),
                       realProc(Cmd::glDrawPixels), realProc(Cmd::glPixelStorei), realProc(Cmd::glPixelZoom), realProc(Cmd::glPixelTransferf),
                       realProc(Cmd::glPixelTransferi), realProc(Cmd::glDrawBuffer), realProc(Cmd::glColorMask)};
  for (const void* p : all)
    if (!p) return false;
  return true;
}

// Inplace on a compatibility context: glDrawPixels under the attribute stacks.
bool showWithDrawPixels(const vk::Pixels& px, const FrameTarget& target, const Caps& caps, const Pending& pending,
                        std::string& error) {
  if (!haveCompatCommands()) {
    error = "the GL library lacks the fixed-function calls inplace needs (glDrawPixels, glPushAttrib, ...)";
    return false;
  }
  auto getIntegerv = REAL(glGetIntegerv);
  const CompatFeatures f = compatFeaturesOf(caps);
  Saved s;
  if (leaveAloneCompat(caps, f, s)) {
    restoreErrors(pending, caps);
    return true;
  }
  if (f.pipelines) getIntegerv(GL_PROGRAM_PIPELINE_BINDING, &s.pipeline);
  if (f.fbo) getIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &s.draw_fbo);
  if (f.fbo_ext) getIntegerv(GL_FRAMEBUFFER_BINDING_EXT, &s.draw_fbo);
  if (f.pbo) getIntegerv(GL_PIXEL_UNPACK_BUFFER_BINDING, &s.unpack);
  if (f.debug) s.debug_output = REAL(glIsEnabled)(GL_DEBUG_OUTPUT);
  if (f.multitexture) getIntegerv(GL_ACTIVE_TEXTURE, &s.active_texture);

  // Where the image goes, and its scale.
  GLfloat zoom_x = 1, zoom_y = 1;
  int dw = int(px.width), dh = int(px.height);
  if (!config().present.size.empty() && inplace::drawableSize(target, dw, dh)) {
    zoom_x = GLfloat(dw) / GLfloat(px.width);
    zoom_y = GLfloat(dh) / GLfloat(px.height);
  }

  // --- set up
  auto bindProgramFramebuffer = [&] {
    if (f.fbo && s.draw_fbo) CALL(glBindFramebuffer, (GL_DRAW_FRAMEBUFFER, GLuint(s.draw_fbo)));
    if (f.fbo_ext && s.draw_fbo) CALL(glBindFramebufferEXT, (GL_FRAMEBUFFER_EXT, GLuint(s.draw_fbo)));
  };
  if (f.fbo && s.draw_fbo) CALL(glBindFramebuffer, (GL_DRAW_FRAMEBUFFER, 0));
  if (f.fbo_ext && s.draw_fbo) CALL(glBindFramebufferEXT, (GL_FRAMEBUFFER_EXT, 0));
  // GL_DOUBLEBUFFER is the draw framebuffer's: asked of the default one.
  GLboolean doublebuffer = GL_FALSE;
  REAL(glGetBooleanv)(GL_DOUBLEBUFFER, &doublebuffer);
  if (doublebuffer && !target.at_swap) {
    // The frame ended before its swap (a read-back or a copy): the program
    // reads its own image, and the swap that follows shows it.
    bindProgramFramebuffer();
    restoreErrors(pending, caps);
    return true;
  }
  if (f.debug && s.debug_output) REAL(glDisable)(GL_DEBUG_OUTPUT);
  REAL(glPushAttrib)(GL_ALL_ATTRIB_BITS);
  REAL(glPushClientAttrib)(GL_CLIENT_PIXEL_STORE_BIT);
  if (s.program) CALL(glUseProgram, (0));
  if (s.pipeline) CALL(glBindProgramPipeline, (0));
  if (s.unpack) CALL(glBindBuffer, (GL_PIXEL_UNPACK_BUFFER, 0));
  thread_local std::vector<Cap> turned_off;
  turned_off.clear();
  turnOffCompat(caps, f, turned_off);
  setPixelPath(caps, doublebuffer, zoom_x, zoom_y);
  GLfloat colour_matrix[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  setRaster(f, GLint(dw), GLint(dh), s, colour_matrix);

  drawImage(px);

  // --- restore
  restoreRaster(f, s, colour_matrix);
  REAL(glPopClientAttrib)();
  REAL(glPopAttrib)();
  auto activeTexture = f.multitexture ? REAL(glActiveTexture) : nullptr;
  for (const Cap& c : turned_off) {
    if (c.unit >= 0) activeTexture(GLenum(GL_TEXTURE0 + c.unit));
    REAL(glEnable)(c.cap);
  }
  if (activeTexture) activeTexture(GLenum(s.active_texture));
  if (s.unpack) CALL(glBindBuffer, (GL_PIXEL_UNPACK_BUFFER, GLuint(s.unpack)));
  if (s.pipeline) CALL(glBindProgramPipeline, (GLuint(s.pipeline)));
  if (s.program) CALL(glUseProgram, (GLuint(s.program)));
  bindProgramFramebuffer();

  // Our own errors, then the program's again.
  GLenum ours = GL_NO_ERROR;
  for (int i = 0; i < 8; ++i) {
    const GLenum e = REAL(glGetError)();
    if (e == GL_NO_ERROR) break;
    if (ours == GL_NO_ERROR) ours = e;
  }
  restoreErrors(pending, caps);
  if (f.debug && s.debug_output) REAL(glEnable)(GL_DEBUG_OUTPUT);
  if (ours != GL_NO_ERROR) {
    char what[96];
    std::snprintf(what, sizeof what, "GL error 0x%04x while drawing the styled image", ours);
    error = what;
    return false;
  }
  return true;
}

}  // namespace

Caps inplace::capsOf(const char* version) {
  Caps caps;
  if (std::strncmp(version, "OpenGL ES", 9) == 0) caps.es = true;
  std::sscanf(caps.es ? version + std::strcspn(version, "0123456789") : version, "%d.%d", &caps.major, &caps.minor);
  if (caps.es) return caps;
  if (caps.at_least(3, 2)) {
    GLint mask = 0;
    REAL(glGetIntegerv)(GL_CONTEXT_PROFILE_MASK, &mask);
    caps.core = (mask & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
  } else if (caps.major == 3 && caps.minor == 1) {
    caps.core = !hasExtension(caps, "GL_ARB_compatibility");
  }
  return caps;
}

bool showInplace(const vk::Pixels& px, const FrameTarget& target, std::string& error) {
  if (px.width == 0 || px.height == 0 || px.rgba.size() != size_t(px.width) * px.height * 4) {
    error = "no image to show";
    return false;
  }
  auto getError = REAL(glGetError);
  auto getString = REAL(glGetString);
  if (!getError || !getString || !REAL(glGetIntegerv)) {
    error = "the GL library lacks glGetError, glGetString or glGetIntegerv";
    return false;
  }
  // The program's pending errors, before any call of ours can add one.
  // glGetError without a context may answer forever: at most 8.
  Pending pending;
  bool lost = false;
  for (int i = 0; i < 8; ++i) {
    const GLenum e = getError();
    if (e == GL_NO_ERROR) break;
    if (e == GL_CONTEXT_LOST) lost = true;
    pending.codes[pending.n++] = e;
  }
  if (lost) {
    static std::atomic<bool> once{false};
    logOnce(once, "the GL context was lost; frames are left as the program drew them");
    return true;
  }
  const auto* version = reinterpret_cast<const char*>(getString(GL_VERSION));
  if (!version) {
    error = "no GL context is current at the end of the frame";
    return false;
  }
  const Caps caps = inplace::capsOf(version);
  if (caps.es || caps.core) return inplace::showWithShader(px, target, caps, pending, error);
  return showWithDrawPixels(px, target, caps, pending, error);
}

}  // namespace restyle::intercept
