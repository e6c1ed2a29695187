// EGL (hand-written: the registry files restyle reads have no egl.xml).
#include <EGL/egl.h>

#include "intercept/hooks.h"

using restyle::intercept::Context;
namespace ri = restyle::intercept;

namespace {
// Looked up again after libGL, libEGL or libOSMesa is unloaded (dispatch.h).
template <class F>
F realEgl(ri::RealSymbol& symbol) {
  return reinterpret_cast<F>(symbol.get());
}
}  // namespace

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
  RESTYLE_MIRROR(ctx, ctx->endFrame(restyle::scene::FrameEnd::SwapBuffers, true));
  return real ? real(dpy, surface) : EGL_FALSE;
}

RESTYLE_HOOK(__eglMustCastToProperFunctionPointerType, eglGetProcAddress, (const char* name)) {
  static ri::RealSymbol symbol("eglGetProcAddress");
  const auto real = realEgl<decltype(&::eglGetProcAddress)>(symbol);
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<__eglMustCastToProperFunctionPointerType>(ri::lookupResult(name, p));
}
