// The logic behind the generated entry points (entrypoints.inc).
//
// Every GL and GLX command of the registry is exported. A command without a
// hand-written hook forwards straight to the real function. Its definition is
// weak, so a hook defined (strongly) in one of the hooks_*.cpp files replaces
// it at link time. An alias (glActiveTextureARB) calls its root's export
// (glActiveTexture), which is the root's hook when there is one; the registry
// promises the two share a signature up to type spelling.
#pragma once

#include <type_traits>

#include "intercept/dispatch.h"

#define RESTYLE_EXPORT extern "C" __attribute__((visibility("default")))
#define RESTYLE_WEAK_EXPORT extern "C" __attribute__((visibility("default"), weak))

namespace restyle::intercept {
template <class T>
inline T zeroOf() {
  if constexpr (std::is_void_v<T>) return;
  else return T{};
}
}  // namespace restyle::intercept

#define RESTYLE_FORWARD_DEFINE(ret, name, params, args)                                           \
  RESTYLE_WEAK_EXPORT ret name params {                                                           \
    using Fn = ret(*) params;                                                                     \
    auto fn = reinterpret_cast<Fn>(::restyle::intercept::realProc(::restyle::intercept::Cmd::name)); \
    if (__builtin_expect(fn == nullptr, 0)) {                                                     \
      ::restyle::intercept::missingReal(::restyle::intercept::Cmd::name);                         \
      return ::restyle::intercept::zeroOf<ret>();                                                 \
    }                                                                                             \
    return fn args;                                                                               \
  }

#define RESTYLE_ALIAS_DEFINE(ret, name, root, params, args) \
  RESTYLE_WEAK_EXPORT ret name params {                     \
    using Fn = ret(*) params;                               \
    return reinterpret_cast<Fn>(&::root) args;              \
  }
