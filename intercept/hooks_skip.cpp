// --skip-app-draws (skip.h): the commands that read the default framebuffer
// back, and the state that makes a draw no candidate for skipping (the draw
// framebuffer, active queries, transform feedback, the render mode). Each is
// forwarded as it is; the hooks only watch.
#include "intercept/hooks.h"
#include "intercept/skip.h"

namespace skip = restyle::intercept::skip;

// Reads of the read framebuffer: a read of the window's pixels when it is 0.
#define READ_HOOK(name, params, args)          \
  RESTYLE_HOOK(void, name, params) {           \
    skip::read(#name " read the window's pixels", true); \
    RESTYLE_CALL_REAL(name, args);             \
  }

READ_HOOK(glReadnPixels, (GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type, GLsizei bufSize, void *data), (x, y, width, height, format, type, bufSize, data))
READ_HOOK(glBlitFramebuffer, (GLint srcX0, GLint srcY0, GLint srcX1, GLint srcY1, GLint dstX0, GLint dstY0, GLint dstX1, GLint dstY1, GLbitfield mask, GLenum filter), (srcX0, srcY0, srcX1, srcY1, dstX0, dstY0, dstX1, dstY1, mask, filter))
READ_HOOK(glCopyTextureSubImage1D, (GLuint texture, GLint level, GLint xoffset, GLint x, GLint y, GLsizei width), (texture, level, xoffset, x, y, width))
READ_HOOK(glCopyTextureSubImage2D, (GLuint texture, GLint level, GLint xoffset, GLint yoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texture, level, xoffset, yoffset, x, y, width, height))
READ_HOOK(glCopyTextureSubImage3D, (GLuint texture, GLint level, GLint xoffset, GLint yoffset, GLint zoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texture, level, xoffset, yoffset, zoffset, x, y, width, height))
READ_HOOK(glCopyTextureImage1DEXT, (GLuint texture, GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei width, GLint border), (texture, target, level, internalformat, x, y, width, border))
READ_HOOK(glCopyTextureImage2DEXT, (GLuint texture, GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei width, GLsizei height, GLint border), (texture, target, level, internalformat, x, y, width, height, border))
READ_HOOK(glCopyTextureSubImage1DEXT, (GLuint texture, GLenum target, GLint level, GLint xoffset, GLint x, GLint y, GLsizei width), (texture, target, level, xoffset, x, y, width))
READ_HOOK(glCopyTextureSubImage2DEXT, (GLuint texture, GLenum target, GLint level, GLint xoffset, GLint yoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texture, target, level, xoffset, yoffset, x, y, width, height))
READ_HOOK(glCopyTextureSubImage3DEXT, (GLuint texture, GLenum target, GLint level, GLint xoffset, GLint yoffset, GLint zoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texture, target, level, xoffset, yoffset, zoffset, x, y, width, height))
READ_HOOK(glCopyMultiTexImage1DEXT, (GLenum texunit, GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei width, GLint border), (texunit, target, level, internalformat, x, y, width, border))
READ_HOOK(glCopyMultiTexImage2DEXT, (GLenum texunit, GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei width, GLsizei height, GLint border), (texunit, target, level, internalformat, x, y, width, height, border))
READ_HOOK(glCopyMultiTexSubImage1DEXT, (GLenum texunit, GLenum target, GLint level, GLint xoffset, GLint x, GLint y, GLsizei width), (texunit, target, level, xoffset, x, y, width))
READ_HOOK(glCopyMultiTexSubImage2DEXT, (GLenum texunit, GLenum target, GLint level, GLint xoffset, GLint yoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texunit, target, level, xoffset, yoffset, x, y, width, height))
READ_HOOK(glCopyMultiTexSubImage3DEXT, (GLenum texunit, GLenum target, GLint level, GLint xoffset, GLint yoffset, GLint zoffset, GLint x, GLint y, GLsizei width, GLsizei height), (texunit, target, level, xoffset, yoffset, zoffset, x, y, width, height))
READ_HOOK(glCopyColorTable, (GLenum target, GLenum internalformat, GLint x, GLint y, GLsizei width), (target, internalformat, x, y, width))
READ_HOOK(glCopyColorSubTable, (GLenum target, GLsizei start, GLint x, GLint y, GLsizei width), (target, start, x, y, width))
READ_HOOK(glCopyConvolutionFilter1D, (GLenum target, GLenum internalformat, GLint x, GLint y, GLsizei width), (target, internalformat, x, y, width))
READ_HOOK(glCopyConvolutionFilter2D, (GLenum target, GLenum internalformat, GLint x, GLint y, GLsizei width, GLsizei height), (target, internalformat, x, y, width, height))

// glAccum reads and writes the colour buffer of the default framebuffer (no
// framebuffer object has an accumulation buffer).
RESTYLE_HOOK(void, glAccum, (GLenum op, GLfloat value)) {
  skip::read("glAccum read the window's pixels", false);
  RESTYLE_CALL_REAL(glAccum, (op, value));
}

RESTYLE_HOOK(void, glBlitNamedFramebuffer,
             (GLuint readFramebuffer, GLuint drawFramebuffer, GLint srcX0, GLint srcY0, GLint srcX1, GLint srcY1,
              GLint dstX0, GLint dstY0, GLint dstX1, GLint dstY1, GLbitfield mask, GLenum filter)) {
  if (readFramebuffer == 0) skip::read("glBlitNamedFramebuffer read the window's pixels", false);
  RESTYLE_CALL_REAL(glBlitNamedFramebuffer, (readFramebuffer, drawFramebuffer, srcX0, srcY0, srcX1, srcY1, dstX0,
                                             dstY0, dstX1, dstY1, mask, filter));
}

// Selection and feedback hand the program its geometry back, drawn or not.
RESTYLE_HOOK(GLint, glRenderMode, (GLenum mode)) {
  if (mode != GL_RENDER) skip::read("glRenderMode(GL_SELECT or GL_FEEDBACK) hands geometry back", false);
  auto real = RESTYLE_REAL(glRenderMode);
  return real ? real(mode) : 0;
}

RESTYLE_HOOK(void, glBindFramebuffer, (GLenum target, GLuint framebuffer)) {
  RESTYLE_CALL_REAL(glBindFramebuffer, (target, framebuffer));
  skip::bindFramebuffer(target, framebuffer);
}
RESTYLE_HOOK(void, glBindFramebufferEXT, (GLenum target, GLuint framebuffer)) {
  RESTYLE_CALL_REAL(glBindFramebufferEXT, (target, framebuffer));
  skip::bindFramebuffer(target, framebuffer);
}

// Queries count what the draws produce (samples, primitives, time).
RESTYLE_HOOK(void, glBeginQuery, (GLenum target, GLuint id)) {
  RESTYLE_CALL_REAL(glBeginQuery, (target, id));
  skip::beginQuery(target, 0);
}
RESTYLE_HOOK(void, glEndQuery, (GLenum target)) {
  RESTYLE_CALL_REAL(glEndQuery, (target));
  skip::endQuery(target, 0);
}
RESTYLE_HOOK(void, glBeginQueryIndexed, (GLenum target, GLuint index, GLuint id)) {
  RESTYLE_CALL_REAL(glBeginQueryIndexed, (target, index, id));
  skip::beginQuery(target, index);
}
RESTYLE_HOOK(void, glEndQueryIndexed, (GLenum target, GLuint index)) {
  RESTYLE_CALL_REAL(glEndQueryIndexed, (target, index));
  skip::endQuery(target, index);
}

RESTYLE_HOOK(void, glBeginTransformFeedback, (GLenum mode)) {
  RESTYLE_CALL_REAL(glBeginTransformFeedback, (mode));
  skip::transformFeedback(true);
}
RESTYLE_HOOK(void, glEndTransformFeedback, (void)) {
  RESTYLE_CALL_REAL(glEndTransformFeedback, ());
  skip::transformFeedback(false);
}
