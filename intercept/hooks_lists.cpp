// Display lists: recorded once at glNewList/glEndList, replayed into the
// Stream at each glCallList(s) with the matrices current then.
#include "intercept/hooks.h"
#include "intercept/skip.h"

namespace skip = restyle::intercept::skip;

using restyle::intercept::Op;

RESTYLE_VOID_HOOK(glNewList, (GLuint list, GLenum mode), (list, mode), ctx->newList(list, mode))
RESTYLE_VOID_HOOK(glEndList, (void), (), ctx->endList())

// --skip-app-draws: a list runs whole under the rasterizer discard, so every
// state change in it still happens; lists with a glClear are forwarded (the
// discard would drop the clear too).
RESTYLE_HOOK(void, glCallList, (GLuint list)) {
  const bool skipped = !skip::listsHaveClear() && skip::draw();
  if (skipped) skip::enter();
  RESTYLE_CALL_REAL(glCallList, (list));
  if (skipped) skip::leave();
  RESTYLE_MIRROR(ctx, ctx->call(Op::CallList, {list}));
}
RESTYLE_HOOK(void, glCallLists, (GLsizei n, GLenum type, const void* lists)) {
  const bool skipped = !skip::listsHaveClear() && skip::draw();
  if (skipped) skip::enter();
  RESTYLE_CALL_REAL(glCallLists, (n, type, lists));
  if (skipped) skip::leave();
  RESTYLE_MIRROR(ctx, ctx->callLists(n, type, lists));
}
RESTYLE_VOID_HOOK(glListBase, (GLuint base), (base), ctx->call(Op::ListBase, {base}))
RESTYLE_VOID_HOOK(glDeleteLists, (GLuint list, GLsizei range), (list, range), ctx->deleteLists(list, range))
