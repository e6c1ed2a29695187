// Display lists: recorded once at glNewList/glEndList, replayed into the
// Stream at each glCallList(s) with the matrices current then.
#include "intercept/hooks.h"

using restyle::intercept::Op;

RESTYLE_VOID_HOOK(glNewList, (GLuint list, GLenum mode), (list, mode), ctx->newList(list, mode))
RESTYLE_VOID_HOOK(glEndList, (void), (), ctx->endList())
RESTYLE_VOID_HOOK(glCallList, (GLuint list), (list), ctx->call(Op::CallList, {list}))
RESTYLE_VOID_HOOK(glCallLists, (GLsizei n, GLenum type, const void* lists), (n, type, lists),
                  ctx->callLists(n, type, lists))
RESTYLE_VOID_HOOK(glListBase, (GLuint base), (base), ctx->call(Op::ListBase, {base}))
RESTYLE_VOID_HOOK(glDeleteLists, (GLuint list, GLsizei range), (list, range), ctx->deleteLists(list, range))
