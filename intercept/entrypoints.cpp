// The generated entry points: one forwarder or alias per registry command
// (see forward.h), plus the table of their addresses used by lookups.
#include "intercept/registry_types.h"
#include "intercept/forward.h"

// Declarations first, so an alias may call a root defined later in the file.
#define RESTYLE_FORWARD(ret, name, params, args) extern "C" ret name params;
#define RESTYLE_ALIAS(ret, name, root, params, args) extern "C" ret name params;
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS

#define RESTYLE_FORWARD(ret, name, params, args) RESTYLE_FORWARD_DEFINE(ret, name, params, args)
#define RESTYLE_ALIAS(ret, name, root, params, args) RESTYLE_ALIAS_DEFINE(ret, name, root, params, args)
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS

namespace restyle::intercept {
// Addresses of our exports, by command. A hooked command's address is its
// hook's (the strong definition wins at link time).
extern void* const kExports[];
void* const kExports[] = {
#define RESTYLE_FORWARD(ret, name, params, args) reinterpret_cast<void*>(&::name),
#define RESTYLE_ALIAS(ret, name, root, params, args) reinterpret_cast<void*>(&::name),
#include "entrypoints.inc"
#undef RESTYLE_FORWARD
#undef RESTYLE_ALIAS
};
}  // namespace restyle::intercept
