// Client arrays and draws: gl*Pointer, client state, glDraw*, glMultiDraw*,
// glInterleavedArrays, compiled vertex arrays.
#include "intercept/convert.h"
#include "intercept/glsl/capture.h"
#include "intercept/hooks.h"
#include "intercept/skip.h"

using restyle::intercept::ArrayState;
using restyle::intercept::Context;

namespace {

bool typeIn(GLenum type, std::initializer_list<GLenum> allowed) {
  for (GLenum t : allowed)
    if (t == type) return true;
  return false;
}

constexpr std::initializer_list<GLenum> kPositionTypes = {GL_SHORT, GL_INT, GL_FLOAT, GL_DOUBLE, GL_HALF_FLOAT};
constexpr std::initializer_list<GLenum> kColorTypes = {GL_BYTE, GL_UNSIGNED_BYTE, GL_SHORT, GL_UNSIGNED_SHORT, GL_INT,
                                                       GL_UNSIGNED_INT, GL_FLOAT, GL_DOUBLE, GL_HALF_FLOAT};

// Sets an array when GL accepts the arguments (size, type and stride as the
// GL 2.1 specification, table 2.4, with Mesa's extensions).
void pointer(Context* c, ArrayState& a, GLint size, GLint min_size, GLint max_size, bool bgra_ok, GLenum type,
             std::initializer_list<GLenum> types, GLsizei stride, const void* p) {
  if (stride < 0 || !typeIn(type, types)) return;
  const bool bgra = bgra_ok && size == GL_BGRA;
  if (bgra && type != GL_UNSIGNED_BYTE) return;
  if (!bgra && (size < min_size || size > max_size)) return;
  c->setArray(a, bgra ? 4 : size, type, stride, p, bgra);
}

}  // namespace

RESTYLE_VOID_HOOK(glVertexPointer, (GLint size, GLenum type, GLsizei stride, const void* p), (size, type, stride, p),
                  pointer(ctx, ctx->client().vertex, size, 2, 4, false, type, kPositionTypes, stride, p))
RESTYLE_VOID_HOOK(glNormalPointer, (GLenum type, GLsizei stride, const void* p), (type, stride, p),
                  pointer(ctx, ctx->client().normal, 3, 3, 3, false, type,
                          {GL_BYTE, GL_SHORT, GL_INT, GL_FLOAT, GL_DOUBLE, GL_HALF_FLOAT}, stride, p))
RESTYLE_VOID_HOOK(glColorPointer, (GLint size, GLenum type, GLsizei stride, const void* p), (size, type, stride, p),
                  pointer(ctx, ctx->client().color, size, 3, 4, true, type, kColorTypes, stride, p))
RESTYLE_VOID_HOOK(glSecondaryColorPointer, (GLint size, GLenum type, GLsizei stride, const void* p),
                  (size, type, stride, p),
                  pointer(ctx, ctx->client().secondary_color, size, 3, 3, true, type, kColorTypes, stride, p))
RESTYLE_VOID_HOOK(glTexCoordPointer, (GLint size, GLenum type, GLsizei stride, const void* p), (size, type, stride, p),
                  if (ctx->client().client_active_texture < restyle::scene::kMaxTexUnits)
                      pointer(ctx, ctx->client().texcoord[ctx->client().client_active_texture], size, 1, 4, false,
                              type, kPositionTypes, stride, p))
RESTYLE_VOID_HOOK(glEdgeFlagPointer, (GLsizei stride, const void* p), (stride, p),
                  if (stride >= 0) ctx->setArray(ctx->client().edge_flag, 1, GL_UNSIGNED_BYTE, stride, p, false))

RESTYLE_VOID_HOOK(glEnableClientState, (GLenum array), (array), ctx->enableClientState(array, true))
RESTYLE_VOID_HOOK(glDisableClientState, (GLenum array), (array), ctx->enableClientState(array, false))
RESTYLE_VOID_HOOK(glClientActiveTexture, (GLenum texture), (texture), ctx->clientActiveTexture(texture))
RESTYLE_VOID_HOOK(glPushClientAttrib, (GLbitfield mask), (mask), ctx->pushClientAttrib(mask))
RESTYLE_VOID_HOOK(glPopClientAttrib, (void), (), ctx->popClientAttrib())
RESTYLE_VOID_HOOK(glInterleavedArrays, (GLenum format, GLsizei stride, const void* p), (format, stride, p),
                  ctx->interleavedArrays(format, stride, p))

namespace {
namespace glsl = restyle::intercept::glsl;

// A draw with a GLSL program current is captured after its vertex stage
// (glsl/capture.h); the mirror records the others, and counts those it
// cannot capture.
void drawArrays(Context* c, GLenum mode, GLint first, GLsizei count) {
  if (!(c->vertexStage().program && glsl::captureArrays(c, mode, first, count))) c->drawArrays(mode, first, count);
}
void drawElements(Context* c, GLenum mode, GLsizei count, GLenum type, const void* indices) {
  if (!(c->vertexStage().program && glsl::captureElements(c, mode, count, type, indices, 0)))
    c->drawElements(mode, count, type, indices);
}
}  // namespace

RESTYLE_ARRAY_DRAW_HOOK(glDrawArrays, (GLenum mode, GLint first, GLsizei count), (mode, first, count),
                  drawArrays(ctx, mode, first, count))
RESTYLE_ARRAY_DRAW_HOOK(glDrawElements, (GLenum mode, GLsizei count, GLenum type, const void* indices),
                  (mode, count, type, indices), drawElements(ctx, mode, count, type, indices))
RESTYLE_ARRAY_DRAW_HOOK(glDrawRangeElements,
                  (GLenum mode, GLuint start, GLuint end, GLsizei count, GLenum type, const void* indices),
                  (mode, start, end, count, type, indices),
                  if (end >= start) drawElements(ctx, mode, count, type, indices))
RESTYLE_ARRAY_DRAW_HOOK(glMultiDrawArrays, (GLenum mode, const GLint* first, const GLsizei* count, GLsizei drawcount),
                  (mode, first, count, drawcount),
                  if (first && count) for (GLsizei i = 0; i < drawcount; ++i) drawArrays(ctx, mode, first[i], count[i]))
RESTYLE_ARRAY_DRAW_HOOK(glMultiDrawElements,
                  (GLenum mode, const GLsizei* count, GLenum type, const void* const* indices, GLsizei drawcount),
                  (mode, count, type, indices, drawcount),
                  if (count && indices) for (GLsizei i = 0; i < drawcount; ++i)
                      drawElements(ctx, mode, count[i], type, indices[i]))

// Compiled vertex arrays change no result: draws read the arrays as before.
RESTYLE_VOID_HOOK(glLockArraysEXT, (GLint first, GLsizei count), (first, count), (void)ctx)
RESTYLE_VOID_HOOK(glUnlockArraysEXT, (void), (), (void)ctx)
