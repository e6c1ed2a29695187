// OSMesa: contexts (with share lists), binding, and OSMesaGetProcAddress.
// OSMesa contexts are single-buffered: glFinish ends their frames.
#include <GL/osmesa.h>

#include "intercept/hooks.h"

using restyle::intercept::Context;
namespace ri = restyle::intercept;

namespace {
template <class F>
F realOSMesa(const char* name) {
  return reinterpret_cast<F>(ri::realSymbol(name));
}
}  // namespace

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContext, (GLenum format, OSMesaContext share)) {
  static auto real = realOSMesa<decltype(&::OSMesaCreateContext)>("OSMesaCreateContext");
  OSMesaContext c = real ? real(format, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContextExt,
             (GLenum format, GLint depth, GLint stencil, GLint accum, OSMesaContext share)) {
  static auto real = realOSMesa<decltype(&::OSMesaCreateContextExt)>("OSMesaCreateContextExt");
  OSMesaContext c = real ? real(format, depth, stencil, accum, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContextAttribs, (const int* attribs, OSMesaContext share)) {
  static auto real = realOSMesa<decltype(&::OSMesaCreateContextAttribs)>("OSMesaCreateContextAttribs");
  OSMesaContext c = real ? real(attribs, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(void, OSMesaDestroyContext, (OSMesaContext ctx)) {
  static auto real = realOSMesa<decltype(&::OSMesaDestroyContext)>("OSMesaDestroyContext");
  if (real) real(ctx);
  ri::contextDestroyed(ctx);
}

RESTYLE_HOOK(GLboolean, OSMesaMakeCurrent, (OSMesaContext ctx, void* buffer, GLenum type, GLsizei w, GLsizei h)) {
  static auto real = realOSMesa<decltype(&::OSMesaMakeCurrent)>("OSMesaMakeCurrent");
  const GLboolean ok = real ? real(ctx, buffer, type, w, h) : GL_FALSE;
  ri::contextMadeCurrent(ctx, Context::Api::OSMesa, ok == GL_TRUE);
  return ok;
}

RESTYLE_HOOK(OSMESAproc, OSMesaGetProcAddress, (const char* name)) {
  static auto real = realOSMesa<decltype(&::OSMesaGetProcAddress)>("OSMesaGetProcAddress");
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<OSMESAproc>(ri::lookupResult(name, p));
}
