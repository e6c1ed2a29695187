// GLX: contexts (creation with sharing, binding), GLXWindows (so that the
// overlay follows the X window one draws into), buffer swaps as frame
// boundaries, and glXGetProcAddress(ARB) answering with our hooks.
#include "intercept/hooks.h"

#define GLX_GLXEXT_PROTOTYPES 1
#include <GL/glx.h>
#include <GL/glxext.h>

using restyle::intercept::Context;
namespace ri = restyle::intercept;

RESTYLE_HOOK(GLXContext, glXCreateContext, (Display* dpy, XVisualInfo* vis, GLXContext share, Bool direct)) {
  auto real = RESTYLE_REAL(glXCreateContext);
  GLXContext c = real ? real(dpy, vis, share, direct) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(GLXContext, glXCreateNewContext,
             (Display* dpy, GLXFBConfig config, int type, GLXContext share, Bool direct)) {
  auto real = RESTYLE_REAL(glXCreateNewContext);
  GLXContext c = real ? real(dpy, config, type, share, direct) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(GLXContext, glXCreateContextAttribsARB,
             (Display* dpy, GLXFBConfig config, GLXContext share, Bool direct, const int* attribs)) {
  auto real = RESTYLE_REAL(glXCreateContextAttribsARB);
  GLXContext c = real ? real(dpy, config, share, direct, attribs) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(void, glXDestroyContext, (Display* dpy, GLXContext ctx)) {
  RESTYLE_CALL_REAL(glXDestroyContext, (dpy, ctx));
  ri::contextDestroyed(ctx);
}

RESTYLE_HOOK(GLXWindow, glXCreateWindow, (Display* dpy, GLXFBConfig config, Window win, const int* attribs)) {
  auto real = RESTYLE_REAL(glXCreateWindow);
  const GLXWindow w = real ? real(dpy, config, win, attribs) : 0;
  if (w) ri::glxWindowCreated(w, win);
  return w;
}

RESTYLE_HOOK(void, glXDestroyWindow, (Display* dpy, GLXWindow win)) {
  RESTYLE_CALL_REAL(glXDestroyWindow, (dpy, win));
  ri::glxWindowDestroyed(win);
}

RESTYLE_HOOK(Bool, glXMakeCurrent, (Display* dpy, GLXDrawable drawable, GLXContext ctx)) {
  auto real = RESTYLE_REAL(glXMakeCurrent);
  const Bool ok = real ? real(dpy, drawable, ctx) : False;
  ri::contextMadeCurrent(ctx, Context::Api::Glx, ok);
  return ok;
}

RESTYLE_HOOK(Bool, glXMakeContextCurrent, (Display* dpy, GLXDrawable draw, GLXDrawable read, GLXContext ctx)) {
  auto real = RESTYLE_REAL(glXMakeContextCurrent);
  const Bool ok = real ? real(dpy, draw, read, ctx) : False;
  ri::contextMadeCurrent(ctx, Context::Api::Glx, ok);
  return ok;
}

RESTYLE_HOOK(void, glXSwapBuffers, (Display* dpy, GLXDrawable drawable)) {
  ri::setSwapTarget(dpy, drawable);
  RESTYLE_MIRROR(ctx, ctx->endFrame(restyle::scene::FrameEnd::SwapBuffers, true));
  ri::setSwapTarget(nullptr, 0);
  RESTYLE_CALL_REAL(glXSwapBuffers, (dpy, drawable));
}

RESTYLE_HOOK(__GLXextFuncPtr, glXGetProcAddressARB, (const GLubyte* name)) {
  auto real = RESTYLE_REAL(glXGetProcAddressARB);
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<__GLXextFuncPtr>(ri::lookupResult(reinterpret_cast<const char*>(name), p));
}

RESTYLE_HOOK(__GLXextFuncPtr, glXGetProcAddress, (const GLubyte* name)) {
  auto real = RESTYLE_REAL(glXGetProcAddress);
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<__GLXextFuncPtr>(ri::lookupResult(reinterpret_cast<const char*>(name), p));
}
