// OSMesa: contexts (with share lists), binding, and OSMesaGetProcAddress.
// OSMesa contexts are single-buffered: glFinish ends their frames.
#include <GL/osmesa.h>

#include "intercept/hooks.h"

using restyle::intercept::Context;
namespace ri = restyle::intercept;

namespace {
// Looked up again after libGL, libEGL or libOSMesa is unloaded (dispatch.h).
template <class F>
F realOSMesa(ri::RealSymbol& symbol) {
  return reinterpret_cast<F>(symbol.get());
}
}  // namespace

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContext, (GLenum format, OSMesaContext share)) {
  static ri::RealSymbol symbol("OSMesaCreateContext");
  const auto real = realOSMesa<decltype(&::OSMesaCreateContext)>(symbol);
  OSMesaContext c = real ? real(format, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContextExt,
             (GLenum format, GLint depth, GLint stencil, GLint accum, OSMesaContext share)) {
  static ri::RealSymbol symbol("OSMesaCreateContextExt");
  const auto real = realOSMesa<decltype(&::OSMesaCreateContextExt)>(symbol);
  OSMesaContext c = real ? real(format, depth, stencil, accum, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(OSMesaContext, OSMesaCreateContextAttribs, (const int* attribs, OSMesaContext share)) {
  static ri::RealSymbol symbol("OSMesaCreateContextAttribs");
  const auto real = realOSMesa<decltype(&::OSMesaCreateContextAttribs)>(symbol);
  OSMesaContext c = real ? real(attribs, share) : nullptr;
  ri::contextCreated(c, share);
  return c;
}

RESTYLE_HOOK(void, OSMesaDestroyContext, (OSMesaContext ctx)) {
  static ri::RealSymbol symbol("OSMesaDestroyContext");
  const auto real = realOSMesa<decltype(&::OSMesaDestroyContext)>(symbol);
  if (real) real(ctx);
  ri::contextDestroyed(ctx);
}

RESTYLE_HOOK(GLboolean, OSMesaMakeCurrent, (OSMesaContext ctx, void* buffer, GLenum type, GLsizei w, GLsizei h)) {
  static ri::RealSymbol symbol("OSMesaMakeCurrent");
  const auto real = realOSMesa<decltype(&::OSMesaMakeCurrent)>(symbol);
  const GLboolean ok = real ? real(ctx, buffer, type, w, h) : GL_FALSE;
  ri::contextMadeCurrent(ctx, Context::Api::OSMesa, ok == GL_TRUE);
  return ok;
}

RESTYLE_HOOK(OSMESAproc, OSMesaGetProcAddress, (const char* name)) {
  static ri::RealSymbol symbol("OSMesaGetProcAddress");
  const auto real = realOSMesa<decltype(&::OSMesaGetProcAddress)>(symbol);
  void* p = real ? reinterpret_cast<void*>(real(name)) : nullptr;
  return reinterpret_cast<OSMESAproc>(ri::lookupResult(name, p));
}
