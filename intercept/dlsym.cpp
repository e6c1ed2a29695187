// dlsym, interposed: programs that dlopen libGL and look names up (GLFW,
// SDL, glad-style loaders) get our hooks for the names we hook, as they
// would through glXGetProcAddress (apitrace does the same in its dlsym.cpp).
//
// This file is built without sanitizer instrumentation and uses no inline
// library code: the sanitizer runtimes look up their real functions with
// dlsym(RTLD_NEXT) before they are initialized, and instrumented code run
// then would crash. Only GL names reach the instrumented rest of the layer.
#include <dlfcn.h>
#include <link.h>
#include <string.h>

#include "intercept/dispatch.h"
#include "intercept/layer.h"

namespace ri = restyle::intercept;

namespace {

using DlsymFn = void* (*)(void*, const char*);

DlsymFn g_real_dlsym = nullptr;

void* plainDlsym(void* handle, const char* name) {
  DlsymFn f = __atomic_load_n(&g_real_dlsym, __ATOMIC_ACQUIRE);
  if (!f) {
    // glibc 2.34 moved dlsym into libc with a new version; older ones have 2.2.5.
    f = reinterpret_cast<DlsymFn>(dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.34"));
    if (!f) f = reinterpret_cast<DlsymFn>(dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.2.5"));
    if (!f) f = reinterpret_cast<DlsymFn>(dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.17"));  // aarch64
    __atomic_store_n(&g_real_dlsym, f, __ATOMIC_RELEASE);
  }
  return f ? f(handle, name) : nullptr;
}

// glBegin, glXSwapBuffers, eglMakeCurrent, OSMesaMakeCurrent; not glob.
bool isGlName(const char* n) {
  auto upper = [](char c) { return c >= 'A' && c <= 'Z'; };
  return (n[0] == 'g' && n[1] == 'l' && upper(n[2])) || (n[0] == 'e' && n[1] == 'g' && n[2] == 'l' && upper(n[3])) ||
         strncmp(n, "OSMesa", 6) == 0;
}

// The GL implementation's own lookups must see the real functions: glvnd
// and Mesa fill dispatch tables with dlsym, and handing them our hooks would
// make our forwarders call themselves.
bool isGlImplementation(const void* caller) {
  Dl_info info;
  if (!dladdr(caller, &info) || !info.dli_fname) return false;
  const char* base = strrchr(info.dli_fname, '/');
  base = base ? base + 1 : info.dli_fname;
  static const char* const kPrefixes[] = {"libGL", "libEGL", "libOpenGL", "libOSMesa", "libglapi",
                                          "libgallium", "libvulkan", "libgbm", "librestyle"};
  for (const char* p : kPrefixes)
    if (strncmp(base, p, strlen(p)) == 0) return true;
  return strstr(base, "_dri.so") != nullptr;
}

// RTLD_NEXT on behalf of the caller: the first object after the caller's in
// load order that defines the symbol. (Forwarding RTLD_NEXT from here would
// search after this library instead of after the caller.) A link_map is not
// a usable dlsym handle for objects that were not dlopened, so each object is
// reopened with RTLD_NOLOAD, and a hit counts only if that object itself
// defines the symbol (a handle lookup also searches its dependencies).
void* nextAfter(const void* caller, const char* name) {
  Dl_info info;
  struct link_map* self = nullptr;
  if (!dladdr1(caller, &info, reinterpret_cast<void**>(&self), RTLD_DL_LINKMAP) || !self)
    return plainDlsym(RTLD_DEFAULT, name);
  // A sanitizer runtime looks up the functions it intercepts while it starts,
  // when its own dlopen is not usable yet. It is loaded first, and nothing
  // between it and this library defines those names: "next after this
  // library" is the same answer.
  const char* base = info.dli_fname ? strrchr(info.dli_fname, '/') : nullptr;
  base = base ? base + 1 : (info.dli_fname ? info.dli_fname : "");
  for (const char* runtime : {"libasan", "libubsan", "liblsan", "libtsan", "libclang_rt"})
    if (strncmp(base, runtime, strlen(runtime)) == 0) return plainDlsym(RTLD_NEXT, name);
  for (struct link_map* l = self->l_next; l; l = l->l_next) {
    if (!l->l_name || !*l->l_name) continue;
    void* h = dlopen(l->l_name, RTLD_LAZY | RTLD_NOLOAD);
    if (!h) continue;
    void* p = plainDlsym(h, name);
    dlclose(h);
    Dl_info where;
    struct link_map* definer = nullptr;
    if (p && dladdr1(p, &where, reinterpret_cast<void**>(&definer), RTLD_DL_LINKMAP) && definer == l) return p;
  }
  return nullptr;
}

}  // namespace

namespace restyle::intercept {
void* realDlsym(void* handle, const char* name) { return plainDlsym(handle, name); }
}  // namespace restyle::intercept

extern "C" __attribute__((visibility("default"))) void* dlsym(void* handle, const char* name) {
  const void* caller = __builtin_return_address(0);
  void* real = handle == RTLD_NEXT ? nextAfter(caller, name) : plainDlsym(handle, name);
  if (!real || !isGlName(name) || isGlImplementation(caller)) return real;
  if (ri::config().inert) return real;
  return ri::lookupResult(name, real);
}

// dlclose, interposed: a program that dlcloses libGL (or libEGL, libOSMesa)
// may unload it, and dlopen it again at another address. Once a GL library
// is really gone, the real functions we found are forgotten and looked up
// again at their next call (dispatch.h), so none is called in unloaded code.
// The GL implementation's own dlcloses (glvnd's vendor libraries) and ours
// are passed through: they happen while the library itself is loaded.
namespace {

using DlcloseFn = int (*)(void*);

bool isGlLibrary(const char* path) {
  const char* base = strrchr(path, '/');
  base = base ? base + 1 : path;
  static const char* const kPrefixes[] = {"libGL.", "libGLX.", "libOpenGL.", "libEGL.", "libOSMesa.", "libGLdispatch."};
  for (const char* p : kPrefixes)
    if (strncmp(base, p, strlen(p)) == 0) return true;
  return false;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int dlclose(void* handle) {
  static DlcloseFn real = nullptr;
  DlcloseFn f = __atomic_load_n(&real, __ATOMIC_ACQUIRE);
  if (!f) {
    f = reinterpret_cast<DlcloseFn>(plainDlsym(RTLD_NEXT, "dlclose"));
    __atomic_store_n(&real, f, __ATOMIC_RELEASE);
  }
  if (!f) return -1;
  const void* caller = __builtin_return_address(0);
  struct link_map* map = nullptr;
  char name[4096];
  name[0] = 0;
  // dlfcn.h declares handle non-null, but a program may pass null: the
  // check must survive (the real dlclose then reports the error).
  void* h = handle;
  __asm__("" : "+r"(h));
  if (h && !isGlImplementation(caller) && dlinfo(h, RTLD_DI_LINKMAP, &map) == 0 && map && map->l_name &&
      isGlLibrary(map->l_name) && strlen(map->l_name) < sizeof name)
    strcpy(name, map->l_name);
  const int rc = f(handle);
  if (rc == 0 && name[0]) {
    void* still = dlopen(name, RTLD_LAZY | RTLD_NOLOAD);
    if (still) f(still);
    else ri::forgetRealFunctions();
  }
  return rc;
}
