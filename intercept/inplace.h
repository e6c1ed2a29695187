// What the two inplace paths share (inplace.cpp: glDrawPixels under the
// attribute stacks, for compatibility contexts; inplace_shader.cpp: a
// textured triangle drawn with a program of the layer's own, for OpenGL ES
// and core-profile contexts). Internal to intercept/; include after the GL
// headers (GL_GLEXT_PROTOTYPES), since REAL names the prototypes' types.
#pragma once

#include <atomic>
#include <string>

#include "intercept/dispatch.h"
#include "intercept/present.h"

namespace restyle::intercept::inplace {

// The real function of a GL command (may be null); every call the layer
// makes goes through realProc, so the mirror never records it.
#define REAL(name) reinterpret_cast<decltype(&::name)>(realProc(Cmd::name))
// Calls a void command when the GL library has it.
#define CALL(name, args)                 \
  do {                                   \
    if (auto fn_ = REAL(name)) fn_ args; \
  } while (0)

// The current context's version, from GL_VERSION.
struct Caps {
  int major = 0, minor = 0;
  bool es = false;    // "OpenGL ES ..."
  bool core = false;  // a core profile (3.2+), or 3.1 without GL_ARB_compatibility
  bool at_least(int a, int b) const { return major > a || (major == a && minor >= b); }
};

// The version and profile of a context from its GL_VERSION string (asks the
// current context for its profile mask and extensions).
Caps capsOf(const char* version);

// The program's errors pending when the frame ended (glGetError until
// GL_NO_ERROR, at most 8: Mesa keeps one), to raise again afterwards.
struct Pending {
  unsigned codes[8] = {};
  int n = 0;
};

// Logs "inplace: what" once per process (skips are not failures: no fallback).
void logOnce(std::atomic<bool>& flag, const char* what);

// Whether the current context advertises the extension (glGetStringi on
// 3.0+ and ES 3.0+, else the GL_EXTENSIONS string).
bool hasExtension(const Caps& caps, const char* name);

// The drawable's size in pixels, for scaling an image of another size
// (RESTYLE_SIZE) over it: glXQueryDrawable for GLX, eglQuerySurface of the
// current draw surface for EGL, OSMesaGetIntegerv for OSMesa, else the
// viewport's far corner. False when it cannot be told.
bool drawableSize(const FrameTarget& target, int& w, int& h);

// Whether the current EGL draw surface renders to a back buffer
// (EGL_RENDER_BUFFER); false without EGL or a current surface.
bool eglBackBuffered();

// Inplace for OpenGL ES 2.0/3.x and core-profile contexts
// (inplace_shader.cpp). Called by showInplace with the program's context
// current, its pending errors already read into `pending` (raised again
// before returning) and `caps` filled. Same contract as showInplace: true
// when the image was drawn or the frame is deliberately left as the program
// drew it, false with `error` when the presenter must fall back.
bool showWithShader(const vk::Pixels& px, const FrameTarget& target, const Caps& caps, const Pending& pending,
                    std::string& error);

}  // namespace restyle::intercept::inplace
