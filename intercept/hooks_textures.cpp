// Texture calls: the texture environment and alpha test (into the mirror's
// state, compiled into display lists like the rest), and the calls that
// change a texture's texels or parameters (intercept/textures.h).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include "intercept/hooks.h"
#include "intercept/layer.h"
#include "intercept/mirror.h"
#include "intercept/textures.h"

using restyle::intercept::fbits;
using restyle::intercept::Op;
namespace textures = restyle::intercept::textures;

namespace {

void texEnv(restyle::intercept::Context* c, GLenum target, GLenum pname, const float* v, bool integer_color) {
  if (target != GL_TEXTURE_ENV || !v) return;
  if (pname == GL_TEXTURE_ENV_MODE) c->call(Op::TexEnvMode, {uint32_t(v[0])});
  if (pname == GL_TEXTURE_ENV_COLOR) {
    // Integer colours map the full int range onto [-1, 1] (GL 4.6 compatibility, 2.3.5).
    const float k = integer_color ? 1.0f / 2147483647.0f : 1.0f;
    c->call(Op::TexEnvColor, {fbits(v[0] * k), fbits(v[1] * k), fbits(v[2] * k), fbits(v[3] * k)});
  }
}

// glTexEnv*: n values of p (GL_TEXTURE_ENV_COLOR takes 4, the mode 1).
template <typename T>
void texEnvOf(restyle::intercept::Context* c, GLenum target, GLenum pname, const T* p, bool integer_color) {
  if (!p) return;
  const int n = pname == GL_TEXTURE_ENV_COLOR ? 4 : 1;
  float v[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) v[i] = float(p[i]);
  texEnv(c, target, pname, v, integer_color);
}

}  // namespace

RESTYLE_VOID_HOOK(glTexEnvi, (GLenum target, GLenum pname, GLint p), (target, pname, p),
                  if (pname == GL_TEXTURE_ENV_MODE) texEnvOf(ctx, target, pname, &p, false))
RESTYLE_VOID_HOOK(glTexEnvf, (GLenum target, GLenum pname, GLfloat p), (target, pname, p),
                  if (pname == GL_TEXTURE_ENV_MODE) texEnvOf(ctx, target, pname, &p, false))
RESTYLE_VOID_HOOK(glTexEnviv, (GLenum target, GLenum pname, const GLint* p), (target, pname, p),
                  texEnvOf(ctx, target, pname, p, true))
RESTYLE_VOID_HOOK(glTexEnvfv, (GLenum target, GLenum pname, const GLfloat* p), (target, pname, p),
                  texEnvOf(ctx, target, pname, p, false))
RESTYLE_VOID_HOOK(glAlphaFunc, (GLenum func, GLfloat ref), (func, ref), ctx->call(Op::AlphaFunc, {func, fbits(ref)}))

// Texels: the texture bound to the target changed (the copies from the
// framebuffer are hooked in hooks_frame.cpp, where they also end frames).
RESTYLE_VOID_HOOK(glTexImage1D,
                  (GLenum t, GLint l, GLint i, GLsizei w, GLint b, GLenum f, GLenum ty, const void* p),
                  (t, l, i, w, b, f, ty, p), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glTexImage2D,
                  (GLenum t, GLint l, GLint i, GLsizei w, GLsizei h, GLint b, GLenum f, GLenum ty, const void* p),
                  (t, l, i, w, h, b, f, ty, p), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glTexSubImage2D,
                  (GLenum t, GLint l, GLint x, GLint y, GLsizei w, GLsizei h, GLenum f, GLenum ty, const void* p),
                  (t, l, x, y, w, h, f, ty, p), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glCompressedTexImage2D,
                  (GLenum t, GLint l, GLenum i, GLsizei w, GLsizei h, GLint b, GLsizei n, const void* p),
                  (t, l, i, w, h, b, n, p), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glCompressedTexSubImage2D,
                  (GLenum t, GLint l, GLint x, GLint y, GLsizei w, GLsizei h, GLenum f, GLsizei n, const void* p),
                  (t, l, x, y, w, h, f, n, p), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glTexStorage2D, (GLenum t, GLsizei levels, GLenum i, GLsizei w, GLsizei h), (t, levels, i, w, h),
                  textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glGenerateMipmap, (GLenum t), (t), textures::changed(ctx, t))
RESTYLE_VOID_HOOK(glGenerateMipmapEXT, (GLenum t), (t), textures::changed(ctx, t))

// Parameters.
RESTYLE_VOID_HOOK(glTexParameteri, (GLenum t, GLenum p, GLint v), (t, p, v), textures::paramsChanged(ctx, t))
RESTYLE_VOID_HOOK(glTexParameterf, (GLenum t, GLenum p, GLfloat v), (t, p, v), textures::paramsChanged(ctx, t))
RESTYLE_VOID_HOOK(glTexParameteriv, (GLenum t, GLenum p, const GLint* v), (t, p, v), textures::paramsChanged(ctx, t))
RESTYLE_VOID_HOOK(glTexParameterfv, (GLenum t, GLenum p, const GLfloat* v), (t, p, v), textures::paramsChanged(ctx, t))

RESTYLE_VOID_HOOK(glDeleteTextures, (GLsizei n, const GLuint* names), (n, names), textures::deleted(ctx, n, names))
