// Real-symbol dispatch: finding the real GL/GLX/EGL/OSMesa functions, and
// answering lookups (glXGetProcAddress, eglGetProcAddress, OSMesaGetProcAddress,
// dlsym) with our hooks for the names we hook and the real pointer otherwise.
#pragma once

#include <atomic>

#include <cstdint>

namespace restyle::intercept {

// One enumerator per registry command, in the generated order.
enum class Cmd : uint32_t {
#define RESTYLE_FORWARD(ret, name, params, args) name,
#define RESTYLE_ALIAS(ret, name, root, params, args) name,
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS
  kCount
};
constexpr uint32_t kCmdCount = uint32_t(Cmd::kCount);

// The real function for a command, resolved on first use and cached:
// dlsym(RTLD_NEXT) first, then the GL libraries the process has already
// loaded (libGL.so.1, libOpenGL.so.0, libGLX.so.0, libEGL.so.1,
// libOSMesa.so.8), then the real glXGetProcAddressARB / OSMesaGetProcAddress
// / eglGetProcAddress, then the same for the command's aliases. May be null.
void* realProc(Cmd c);

// Logs once that a command has no real function (the call then does nothing).
void missingReal(Cmd c);

// A real non-registry symbol (EGL, OSMesa, or anything else), resolved the same
// way as realProc but uncached: callers cache it.
void* realSymbol(const char* name);

// A GL library was unloaded (dlclose, seen in dlsym.cpp): every real
// function is looked up again at its next call, so that none points into
// the unloaded library. realGeneration() counts these.
void forgetRealFunctions();
uint32_t realGeneration();

// realSymbol(name), cached until the next forgetRealFunctions().
class RealSymbol {
 public:
  explicit constexpr RealSymbol(const char* name) : name_(name) {}
  void* get() {
    const uint32_t now = realGeneration() + 1;
    if (generation_.load(std::memory_order_acquire) != now) {
      fn_.store(realSymbol(name_), std::memory_order_relaxed);
      generation_.store(now, std::memory_order_release);
    }
    return fn_.load(std::memory_order_relaxed);
  }

 private:
  const char* name_;
  std::atomic<void*> fn_{nullptr};
  std::atomic<uint32_t> generation_{0};
};

// The real dlsym of libc, never our interposed one (defined in dlsym.cpp).
void* realDlsym(void* handle, const char* name);

const char* commandName(Cmd c);
// The command with this name, or Cmd::kCount.
Cmd commandByName(const char* name);
// The root of an alias chain (itself for non-aliases).
Cmd rootOf(Cmd c);

// Hand-written hooks register themselves (see RESTYLE_HOOK in hooks.h).
void registerHook(const char* name, void* fn);

// What a lookup hands back for a name whose real pointer is `real`: our
// export when the name (or the root of its alias chain) is hooked, else
// `real`. A null `real` stays null, so we never advertise what the driver
// lacks.
void* lookupResult(const char* name, void* real);

}  // namespace restyle::intercept
