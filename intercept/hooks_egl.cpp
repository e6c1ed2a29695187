// EGL (hand-written: the registry files restyle reads have no egl.xml).
//
// EGL window surfaces on X11 get the overlay like GLX windows: the X
// display of each EGLDisplay (eglGetDisplay, eglGetPlatformDisplay[EXT] with
// EGL_PLATFORM_X11_KHR; EGL_DEFAULT_DISPLAY is $DISPLAY) and the X window
// of each window surface (eglCreateWindowSurface,
// eglCreatePlatformWindowSurface[EXT]) are kept, and a frame ends at
// eglSwapBuffers or eglSwapBuffersWithDamage{KHR,EXT} with that window as
// its target.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <unordered_map>

#include "intercept/hooks.h"

// Extension entry points eglext.h declares only as pointer types.
extern "C" {
EGLDisplay eglGetPlatformDisplayEXT(EGLenum platform, void* native, const EGLint* attribs);
EGLSurface eglCreatePlatformWindowSurfaceEXT(EGLDisplay d, EGLConfig config, void* window, const EGLint* attribs);
EGLBoolean eglSwapBuffersWithDamageKHR(EGLDisplay dpy, EGLSurface surface, const EGLint* rects, EGLint n);
EGLBoolean eglSwapBuffersWithDamageEXT(EGLDisplay dpy, EGLSurface surface, const EGLint* rects, EGLint n);
}

using restyle::intercept::Context;
namespace ri = restyle::intercept;

namespace {
// Looked up again after libGL, libEGL or libOSMesa is unloaded (dispatch.h).
template <class F>
F realEgl(ri::RealSymbol& symbol) {
  return reinterpret_cast<F>(symbol.get());
}
// The X side of EGL displays and window surfaces.
struct X11 {
  std::mutex mutex;
  std::unordered_map<EGLDisplay, void*> displays;         // EGLDisplay -> Display* (null: $DISPLAY)
  std::unordered_map<EGLSurface, unsigned long> windows;  // window surface -> X window
};
X11& x11() {
  static X11* x = new X11;  // never destroyed: hooks may run during exit
  return *x;
}

void displayOpened(EGLDisplay d, void* native) {
  if (d == EGL_NO_DISPLAY) return;
  std::lock_guard lock(x11().mutex);
  x11().displays[d] = native;
}

void windowSurfaceCreated(EGLDisplay d, EGLSurface s, unsigned long window) {
  if (s == EGL_NO_SURFACE || !window) return;
  std::lock_guard lock(x11().mutex);
  if (x11().displays.count(d)) x11().windows[s] = window;
}

// The swap of surface ends the frame (the mirror's statement runs between
// the target set and cleared).
template <class F>
EGLBoolean swap(EGLDisplay d, EGLSurface surface, F&& real) {
  void* display = nullptr;
  unsigned long window = 0;
  {
    std::lock_guard lock(x11().mutex);
    auto w = x11().windows.find(surface);
    auto it = x11().displays.find(d);
    if (w != x11().windows.end() && it != x11().displays.end()) {
      window = w->second;
      display = it->second;
    }
  }
  if (window) ri::setSwapTarget(display, window, display ? nullptr : std::getenv("DISPLAY"));
  RESTYLE_MIRROR(ctx, ctx->endFrame(restyle::scene::FrameEnd::SwapBuffers, true));
  ri::setSwapTarget(nullptr, 0, nullptr);
  return real();
}

}  // namespace

RESTYLE_HOOK(EGLDisplay, eglGetDisplay, (EGLNativeDisplayType native)) {
  static ri::RealSymbol symbol("eglGetDisplay");
  const auto real = realEgl<decltype(&::eglGetDisplay)>(symbol);
  const EGLDisplay d = real ? real(native) : EGL_NO_DISPLAY;
  // Mesa's eglGetDisplay takes a native display for its default platform,
  // X11 here; EGL_DEFAULT_DISPLAY opens $DISPLAY.
  displayOpened(d, reinterpret_cast<void*>(native));
  return d;
}

RESTYLE_HOOK(EGLDisplay, eglGetPlatformDisplay, (EGLenum platform, void* native, const EGLAttrib* attribs)) {
  static ri::RealSymbol symbol("eglGetPlatformDisplay");
  const auto real = realEgl<decltype(&::eglGetPlatformDisplay)>(symbol);
  const EGLDisplay d = real ? real(platform, native, attribs) : EGL_NO_DISPLAY;
  if (platform == EGL_PLATFORM_X11_KHR) displayOpened(d, native);
  return d;
}

RESTYLE_HOOK(EGLDisplay, eglGetPlatformDisplayEXT, (EGLenum platform, void* native, const EGLint* attribs)) {
  static ri::RealSymbol symbol("eglGetPlatformDisplayEXT");
  const auto real = realEgl<PFNEGLGETPLATFORMDISPLAYEXTPROC>(symbol);
  const EGLDisplay d = real ? real(platform, native, attribs) : EGL_NO_DISPLAY;
  if (platform == EGL_PLATFORM_X11_KHR) displayOpened(d, native);
  return d;
}

RESTYLE_HOOK(EGLSurface, eglCreateWindowSurface,
             (EGLDisplay d, EGLConfig config, EGLNativeWindowType window, const EGLint* attribs)) {
  static ri::RealSymbol symbol("eglCreateWindowSurface");
  const auto real = realEgl<decltype(&::eglCreateWindowSurface)>(symbol);
  const EGLSurface s = real ? real(d, config, window, attribs) : EGL_NO_SURFACE;
  windowSurfaceCreated(d, s, static_cast<unsigned long>(window));
  return s;
}

// The platform forms take a pointer to the X window (EGL_KHR_platform_x11).
RESTYLE_HOOK(EGLSurface, eglCreatePlatformWindowSurface,
             (EGLDisplay d, EGLConfig config, void* window, const EGLAttrib* attribs)) {
  static ri::RealSymbol symbol("eglCreatePlatformWindowSurface");
  const auto real = realEgl<decltype(&::eglCreatePlatformWindowSurface)>(symbol);
  const EGLSurface s = real ? real(d, config, window, attribs) : EGL_NO_SURFACE;
  if (window) windowSurfaceCreated(d, s, *static_cast<unsigned long*>(window));
  return s;
}

RESTYLE_HOOK(EGLSurface, eglCreatePlatformWindowSurfaceEXT,
             (EGLDisplay d, EGLConfig config, void* window, const EGLint* attribs)) {
  static ri::RealSymbol symbol("eglCreatePlatformWindowSurfaceEXT");
  const auto real = realEgl<PFNEGLCREATEPLATFORMWINDOWSURFACEEXTPROC>(symbol);
  const EGLSurface s = real ? real(d, config, window, attribs) : EGL_NO_SURFACE;
  if (window) windowSurfaceCreated(d, s, *static_cast<unsigned long*>(window));
  return s;
}

RESTYLE_HOOK(EGLBoolean, eglDestroySurface, (EGLDisplay d, EGLSurface s)) {
  static ri::RealSymbol symbol("eglDestroySurface");
  const auto real = realEgl<decltype(&::eglDestroySurface)>(symbol);
  {
    std::lock_guard lock(x11().mutex);
    x11().windows.erase(s);
  }
  return real ? real(d, s) : EGL_FALSE;
}

RESTYLE_HOOK(EGLContext, eglCreateContext, (EGLDisplay dpy, EGLConfig config, EGLContext share, const EGLint* attribs)) {
  static ri::RealSymbol symbol("eglCreateContext");
  const auto real = realEgl<decltype(&::eglCreateContext)>(symbol);
  EGLContext c = real ? real(dpy, config, share, attribs) : EGL_NO_CONTEXT;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(EGLBoolean, eglMakeCurrent, (EGLDisplay dpy, EGLSurface draw, EGLSurface read, EGLContext ctx)) {
  static ri::RealSymbol symbol("eglMakeCurrent");
  const auto real = realEgl<decltype(&::eglMakeCurrent)>(symbol);
  const EGLBoolean ok = real ? real(dpy, draw, read, ctx) : EGL_FALSE;
  ri::contextMadeCurrent(ctx, Context::Api::Egl, ok == EGL_TRUE);
  return ok;
}

RESTYLE_HOOK(EGLBoolean, eglSwapBuffers, (EGLDisplay dpy, EGLSurface surface)) {
  static ri::RealSymbol symbol("eglSwapBuffers");
  const auto real = realEgl<decltype(&::eglSwapBuffers)>(symbol);
  return swap(dpy, surface, [&] { return real ? real(dpy, surface) : EGL_FALSE; });
}

RESTYLE_HOOK(EGLBoolean, eglSwapBuffersWithDamageKHR, (EGLDisplay dpy, EGLSurface surface, const EGLint* rects, EGLint n)) {
  static ri::RealSymbol symbol("eglSwapBuffersWithDamageKHR");
  const auto real = realEgl<PFNEGLSWAPBUFFERSWITHDAMAGEKHRPROC>(symbol);
  return swap(dpy, surface, [&] { return real ? real(dpy, surface, rects, n) : EGL_FALSE; });
}

RESTYLE_HOOK(EGLBoolean, eglSwapBuffersWithDamageEXT, (EGLDisplay dpy, EGLSurface surface, const EGLint* rects, EGLint n)) {
  static ri::RealSymbol symbol("eglSwapBuffersWithDamageEXT");
  const auto real = realEgl<PFNEGLSWAPBUFFERSWITHDAMAGEEXTPROC>(symbol);
  return swap(dpy, surface, [&] { return real ? real(dpy, surface, rects, n) : EGL_FALSE; });
}

RESTYLE_HOOK(__eglMustCastToProperFunctionPointerType, eglGetProcAddress, (const char* name)) {
  static ri::RealSymbol symbol("eglGetProcAddress");
  const auto real = realEgl<decltype(&::eglGetProcAddress)>(symbol);
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<__eglMustCastToProperFunctionPointerType>(ri::lookupResult(name, p));
}
