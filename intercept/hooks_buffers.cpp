// Buffer objects: shadow copies of GL_ARRAY_BUFFER and GL_ELEMENT_ARRAY_BUFFER
// contents, so draws from buffers can be recorded without reading GL memory.
#include "intercept/hooks.h"

RESTYLE_VOID_HOOK(glBindBuffer, (GLenum target, GLuint buffer), (target, buffer), ctx->bindBuffer(target, buffer))
RESTYLE_VOID_HOOK(glBufferData, (GLenum target, GLsizeiptr size, const void* data, GLenum usage),
                  (target, size, data, usage), ctx->bufferData(target, size, data))
RESTYLE_VOID_HOOK(glBufferSubData, (GLenum target, GLintptr offset, GLsizeiptr size, const void* data),
                  (target, offset, size, data), ctx->bufferSubData(target, offset, size, data))
RESTYLE_VOID_HOOK(glDeleteBuffers, (GLsizei n, const GLuint* buffers), (n, buffers), ctx->deleteBuffers(n, buffers))
RESTYLE_VOID_HOOK(glFlushMappedBufferRange, (GLenum target, GLintptr offset, GLsizeiptr length),
                  (target, offset, length), ctx->flushMappedRange(target, offset, length))

RESTYLE_HOOK(void*, glMapBuffer, (GLenum target, GLenum access)) {
  auto real = RESTYLE_REAL(glMapBuffer);
  void* p = real ? real(target, access) : nullptr;
  // GL_WRITE_ONLY / GL_READ_WRITE write; as GL_MAP_WRITE_BIT for the mirror.
  const uint32_t bits = (access == GL_WRITE_ONLY || access == GL_READ_WRITE) ? GL_MAP_WRITE_BIT : 0;
  RESTYLE_MIRROR(ctx, ctx->mapBuffer(target, p, 0, UINT64_MAX, bits));
  return p;
}

RESTYLE_HOOK(void*, glMapBufferRange, (GLenum target, GLintptr offset, GLsizeiptr length, GLbitfield access)) {
  auto real = RESTYLE_REAL(glMapBufferRange);
  void* p = real ? real(target, offset, length, access) : nullptr;
  RESTYLE_MIRROR(ctx, if (offset >= 0 && length >= 0) ctx->mapBuffer(target, p, uint64_t(offset), uint64_t(length), access));
  return p;
}

RESTYLE_HOOK(GLboolean, glUnmapBuffer, (GLenum target)) {
  // The mirror copies the mapped bytes before the real unmap invalidates them.
  RESTYLE_MIRROR(ctx, ctx->unmapBuffer(target));
  auto real = RESTYLE_REAL(glUnmapBuffer);
  return real ? real(target) : GL_FALSE;
}
