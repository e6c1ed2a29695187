// dlsym, interposed: programs that dlopen libGL and look names up (GLFW,
// SDL, glad-style loaders) get our hooks for the names we hook, as they
// would through glXGetProcAddress (apitrace does the same in its dlsym.cpp).
#include <dlfcn.h>
#include <link.h>

#include <cstring>

#include "intercept/dispatch.h"
#include "intercept/layer.h"

namespace ri = restyle::intercept;

namespace {

bool isGlName(const char* n) {
  return (n[0] == 'g' && n[1] == 'l') || (n[0] == 'e' && n[1] == 'g' && n[2] == 'l') ||
         std::strncmp(n, "OSMesa", 6) == 0;
}

// The GL implementation's own lookups must see the real functions: glvnd
// and Mesa fill dispatch tables with dlsym, and handing them our hooks would
// make our forwarders call themselves.
bool isGlImplementation(const void* caller) {
  Dl_info info;
  if (!dladdr(caller, &info) || !info.dli_fname) return false;
  const char* base = std::strrchr(info.dli_fname, '/');
  base = base ? base + 1 : info.dli_fname;
  static constexpr const char* kPrefixes[] = {"libGL", "libEGL", "libOpenGL", "libOSMesa", "libglapi",
                                              "libgallium", "libvulkan", "libgbm", "librestyle"};
  for (const char* p : kPrefixes)
    if (std::strncmp(base, p, std::strlen(p)) == 0) return true;
  return std::strstr(base, "_dri.so") != nullptr;
}

// RTLD_NEXT on behalf of the caller: the first object after the caller's in
// load order that has the symbol. (Forwarding RTLD_NEXT from here would
// search after this library instead of after the caller.)
void* nextAfter(const void* caller, const char* name) {
  Dl_info info;
  struct link_map* self = nullptr;
  if (!dladdr1(caller, &info, reinterpret_cast<void**>(&self), RTLD_DL_LINKMAP) || !self)
    return ri::realDlsym(RTLD_DEFAULT, name);
  for (struct link_map* l = self->l_next; l; l = l->l_next)
    if (void* p = ri::realDlsym(l, name)) return p;
  return nullptr;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void* dlsym(void* handle, const char* name) {
  const void* caller = __builtin_return_address(0);
  void* real = handle == RTLD_NEXT ? nextAfter(caller, name) : ri::realDlsym(handle, name);
  if (!real || !name || !isGlName(name)) return real;
  if (ri::config().inert || isGlImplementation(caller)) return real;
  return ri::lookupResult(name, real);
}
