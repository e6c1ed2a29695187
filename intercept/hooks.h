// Helpers for the hand-written hooks (hooks_*.cpp).
//
// A hook forwards the call to the real function first, then tells the
// mirror. The mirror part runs only while recording, and never lets an
// exception out: a failure inside it logs once and stops recording.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "intercept/dispatch.h"
#include "intercept/layer.h"

#define RESTYLE_EXPORT extern "C" __attribute__((visibility("default")))

namespace restyle::intercept {
struct HookRegistrar {
  HookRegistrar(const char* name, void* fn) { registerHook(name, fn); }
};
}  // namespace restyle::intercept

// Defines hook `name`: an exported function with GL's prototype, registered
// so that lookups (glXGetProcAddress, dlsym, ...) hand it out.
#define RESTYLE_HOOK(ret, name, params)                                                                   \
  static ::restyle::intercept::HookRegistrar restyle_registrar_##name(#name, reinterpret_cast<void*>(&::name)); \
  RESTYLE_EXPORT ret name params

// The real function of a registry command, typed as GL's prototype.
#define RESTYLE_REAL(name) \
  reinterpret_cast<decltype(&::name)>(::restyle::intercept::realProc(::restyle::intercept::Cmd::name))

// Calls the real function of a void command.
#define RESTYLE_CALL_REAL(name, args)                                                \
  do {                                                                               \
    if (auto restyle_fn_ = RESTYLE_REAL(name)) restyle_fn_ args;                     \
    else ::restyle::intercept::missingReal(::restyle::intercept::Cmd::name);         \
  } while (0)

// Runs `stmt` with `ctx` bound to the recording context, if any. Nothing
// thrown inside gets out: the layer logs once and stops recording.
#define RESTYLE_MIRROR(ctx, stmt)                                                              \
  do {                                                                                         \
    if (::restyle::intercept::recording()) {                                                   \
      try {                                                                                    \
        if (::restyle::intercept::Context* ctx = ::restyle::intercept::recordingContext()) {  \
          stmt;                                                                                \
        }                                                                                      \
      } catch (...) {                                                                          \
        ::restyle::intercept::internalError(__func__);                                         \
      }                                                                                        \
    }                                                                                          \
  } while (0)

// A void hook: forward, then run the mirror statement.
#define RESTYLE_VOID_HOOK(name, params, args, stmt) \
  RESTYLE_HOOK(void, name, params) {                \
    RESTYLE_CALL_REAL(name, args);                  \
    RESTYLE_MIRROR(ctx, stmt);                      \
  }

namespace restyle::intercept {
inline uint32_t fbits(float f) {
  uint32_t u;
  __builtin_memcpy(&u, &f, 4);
  return u;
}
}  // namespace restyle::intercept
