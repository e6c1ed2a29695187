// Frame boundaries that are GL commands: where the program reads or copies
// the finished image, and glFinish for single-buffered and OSMesa programs.
// A buffer swap (hooks_context.cpp) always ends a frame; these end one only
// when something was drawn since the last boundary.
#include "intercept/hooks.h"
#include "intercept/skip.h"
#include "intercept/textures.h"

using restyle::scene::FrameEnd;

namespace {
void endFrame(restyle::intercept::Context* c, FrameEnd why) {
  if (!c->compiling()) c->endFrame(why, false);
}
}  // namespace

RESTYLE_HOOK(void, glReadPixels,
             (GLint x, GLint y, GLsizei w, GLsizei h, GLenum format, GLenum type, void* pixels)) {
  // The frame ends before the read, so its Stream is complete when the
  // program sees the image.
  restyle::intercept::skip::read("glReadPixels read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::ReadPixels));
  RESTYLE_CALL_REAL(glReadPixels, (x, y, w, h, format, type, pixels));
}

RESTYLE_HOOK(void, glCopyPixels, (GLint x, GLint y, GLsizei w, GLsizei h, GLenum type)) {
  restyle::intercept::skip::read("glCopyPixels read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyPixels));
  RESTYLE_CALL_REAL(glCopyPixels, (x, y, w, h, type));
}

RESTYLE_HOOK(void, glCopyTexImage1D,
             (GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei w, GLint border)) {
  restyle::intercept::skip::read("glCopyTexImage1D read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyTexImage));
  RESTYLE_CALL_REAL(glCopyTexImage1D, (target, level, internalformat, x, y, w, border));
}

RESTYLE_HOOK(void, glCopyTexImage2D,
             (GLenum target, GLint level, GLenum internalformat, GLint x, GLint y, GLsizei w, GLsizei h, GLint border)) {
  restyle::intercept::skip::read("glCopyTexImage2D read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyTexImage));
  RESTYLE_CALL_REAL(glCopyTexImage2D, (target, level, internalformat, x, y, w, h, border));
  RESTYLE_MIRROR(ctx, restyle::intercept::textures::changed(ctx, target));
}

RESTYLE_HOOK(void, glCopyTexSubImage1D, (GLenum target, GLint level, GLint xoff, GLint x, GLint y, GLsizei w)) {
  restyle::intercept::skip::read("glCopyTexSubImage1D read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyTexImage));
  RESTYLE_CALL_REAL(glCopyTexSubImage1D, (target, level, xoff, x, y, w));
}

RESTYLE_HOOK(void, glCopyTexSubImage2D,
             (GLenum target, GLint level, GLint xoff, GLint yoff, GLint x, GLint y, GLsizei w, GLsizei h)) {
  restyle::intercept::skip::read("glCopyTexSubImage2D read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyTexImage));
  RESTYLE_CALL_REAL(glCopyTexSubImage2D, (target, level, xoff, yoff, x, y, w, h));
  RESTYLE_MIRROR(ctx, restyle::intercept::textures::changed(ctx, target));
}

RESTYLE_HOOK(void, glCopyTexSubImage3D,
             (GLenum target, GLint level, GLint xoff, GLint yoff, GLint zoff, GLint x, GLint y, GLsizei w, GLsizei h)) {
  restyle::intercept::skip::read("glCopyTexSubImage3D read the window's pixels", true);
  RESTYLE_MIRROR(ctx, endFrame(ctx, FrameEnd::CopyTexImage));
  RESTYLE_CALL_REAL(glCopyTexSubImage3D, (target, level, xoff, yoff, zoff, x, y, w, h));
}

RESTYLE_HOOK(void, glFinish, (void)) {
  RESTYLE_MIRROR(ctx, if (restyle::intercept::finishEndsFrame(*ctx)) endFrame(ctx, FrameEnd::Finish));
  RESTYLE_CALL_REAL(glFinish, ());
}
