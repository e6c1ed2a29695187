#include "intercept/dispatch.h"

#include <dlfcn.h>

#include <atomic>
#include <cstring>

#include "intercept/log.h"

namespace restyle::intercept {

extern void* const kExports[];

namespace {

constexpr const char* kNames[] = {
#define RESTYLE_FORWARD(ret, name, params, args) #name,
#define RESTYLE_ALIAS(ret, name, root, params, args) #name,
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS
};
constexpr const char* kRootNames[] = {
#define RESTYLE_FORWARD(ret, name, params, args) #name,
#define RESTYLE_ALIAS(ret, name, root, params, args) #root,
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS
};
static_assert(sizeof kNames / sizeof kNames[0] == kCmdCount);

// All of these are zero-initialized before any constructor runs, so a GL
// call made from another library's constructor still finds them usable.
std::atomic<void*> g_real[kCmdCount];
std::atomic<uint8_t> g_resolved[kCmdCount];
std::atomic<uint8_t> g_missing_logged[kCmdCount];
std::atomic<uint8_t> g_hooked[kCmdCount];
std::atomic<uint32_t> g_root[kCmdCount];  // root + 1; 0 = not computed

struct Extra {
  const char* name;
  void* fn;
};
constexpr int kMaxExtras = 32;
Extra g_extras[kMaxExtras];
std::atomic<int> g_extra_count{0};

constexpr const char* kRealLibraries[] = {"libGL.so.1", "libOpenGL.so.0", "libGLX.so.0", "libEGL.so.1",
                                          "libOSMesa.so.8"};

using GetProcFn = void* (*)(const char*);

// The driver's own lookup functions, for extension commands that the
// libraries do not export: GL commands from any of them, GLX commands
// (glXCreateContextAttribsARB, glXSwapIntervalEXT, ... which libglvnd's
// libGLX does not export) from glXGetProcAddressARB alone.
void* realGetProc(const char* name) {
  static constexpr const char* kLookups[] = {"OSMesaGetProcAddress", "glXGetProcAddressARB", "eglGetProcAddress"};
  const bool glx = !std::strncmp(name, "glX", 3);
  for (const char* lookup : kLookups) {
    if (glx && std::strcmp(lookup, "glXGetProcAddressARB") != 0) continue;
    auto fn = reinterpret_cast<GetProcFn>(realSymbol(lookup));
    if (!fn) continue;
    if (void* p = fn(name)) return p;
  }
  return nullptr;
}

bool isCommandIndex(Cmd c) { return uint32_t(c) < kCmdCount; }

}  // namespace

void* realSymbol(const char* name) {
  if (void* p = realDlsym(RTLD_NEXT, name)) return p;
  for (const char* lib : kRealLibraries) {
    void* h = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD);
    if (!h) continue;
    void* p = realDlsym(h, name);
    dlclose(h);
    if (p) return p;
  }
  return nullptr;
}

const char* commandName(Cmd c) { return isCommandIndex(c) ? kNames[uint32_t(c)] : "?"; }

Cmd commandByName(const char* name) {
  if (!name) return Cmd::kCount;
  // The generator writes the commands sorted by name (byte order).
  uint32_t lo = 0, hi = kCmdCount;
  while (lo < hi) {
    const uint32_t mid = (lo + hi) / 2;
    const int c = std::strcmp(kNames[mid], name);
    if (c == 0) return Cmd(mid);
    if (c < 0) lo = mid + 1;
    else hi = mid;
  }
  return Cmd::kCount;
}

Cmd rootOf(Cmd c) {
  if (!isCommandIndex(c)) return c;
  const uint32_t i = uint32_t(c);
  uint32_t r = g_root[i].load(std::memory_order_relaxed);
  if (!r) {
    const Cmd root = commandByName(kRootNames[i]);
    r = (isCommandIndex(root) ? uint32_t(root) : i) + 1;
    g_root[i].store(r, std::memory_order_relaxed);
  }
  return Cmd(r - 1);
}

void* realProc(Cmd c) {
  const uint32_t i = uint32_t(c);
  if (g_resolved[i].load(std::memory_order_acquire)) return g_real[i].load(std::memory_order_relaxed);
  const char* name = kNames[i];
  void* p = realSymbol(name);
  const bool gl = name[0] == 'g' && name[1] == 'l';
  if (!p && gl) p = realGetProc(name);
  if (!p) {
    // Try the other names of the same command (its root and the root's aliases).
    const Cmd root = rootOf(c);
    for (uint32_t k = 0; k < kCmdCount && !p; ++k) {
      if (k == i || rootOf(Cmd(k)) != root) continue;
      p = realSymbol(kNames[k]);
      if (!p && gl) p = realGetProc(kNames[k]);
    }
  }
  g_real[i].store(p, std::memory_order_relaxed);
  g_resolved[i].store(1, std::memory_order_release);
  return p;
}

std::atomic<uint32_t> g_generation{0};

void forgetRealFunctions() {
  for (auto& r : g_resolved) r.store(0, std::memory_order_relaxed);
  g_generation.fetch_add(1, std::memory_order_release);
}

uint32_t realGeneration() { return g_generation.load(std::memory_order_acquire); }

void missingReal(Cmd c) {
  const uint32_t i = uint32_t(c);
  if (!g_missing_logged[i].exchange(1)) log("%s has no real function in this process; the call does nothing", kNames[i]);
}

void registerHook(const char* name, void* fn) {
  const Cmd c = commandByName(name);
  if (isCommandIndex(c)) {
    g_hooked[uint32_t(c)].store(1, std::memory_order_relaxed);
    return;
  }
  const int n = g_extra_count.load(std::memory_order_relaxed);
  if (n < kMaxExtras) {
    g_extras[n] = {name, fn};
    g_extra_count.store(n + 1, std::memory_order_release);
  }
}

void* lookupResult(const char* name, void* real) {
  if (!real || !name) return real;
  if (name[0] == 'g' && name[1] == 'l') {
    const Cmd c = commandByName(name);
    if (!isCommandIndex(c)) return real;
    if (g_hooked[uint32_t(c)].load(std::memory_order_relaxed) ||
        g_hooked[uint32_t(rootOf(c))].load(std::memory_order_relaxed))
      return kExports[uint32_t(c)];
    return real;
  }
  const int n = g_extra_count.load(std::memory_order_acquire);
  for (int k = 0; k < n; ++k)
    if (std::strcmp(g_extras[k].name, name) == 0) return g_extras[k].fn;
  return real;
}

}  // namespace restyle::intercept
