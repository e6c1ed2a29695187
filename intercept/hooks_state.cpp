// Matrix stacks and the fixed-function state that styles need.
#include <cmath>

#include "intercept/hooks.h"
#include "intercept/matrix.h"
#include "intercept/skip.h"

using restyle::intercept::Context;
using restyle::intercept::fbits;
using restyle::intercept::Mat4;
using restyle::intercept::Op;
namespace ri = restyle::intercept;

namespace {

template <class T>
Mat4 toMat(const T* m) {
  Mat4 r;
  for (int i = 0; i < 16; ++i) r[i] = double(m[i]);
  return r;
}

void loadMatrix(Context* c, const Mat4& m) {
  uint32_t a[32];
  for (int i = 0; i < 16; ++i) __builtin_memcpy(a + 2 * i, &m[i], 8);
  c->call(Op::LoadMatrix, a, 32);
}

void doubles2(Context* c, Op op, double x, double y) {
  uint32_t a[4];
  __builtin_memcpy(a, &x, 8);
  __builtin_memcpy(a + 2, &y, 8);
  c->call(op, a, 4);
}

// Integer colour parameters of glLight/glMaterial/glLightModel map
// [-2^31, 2^31 - 1] linearly onto [-1, 1]; the others convert directly.
bool isColorParam(GLenum pname) {
  return pname == GL_AMBIENT || pname == GL_DIFFUSE || pname == GL_SPECULAR || pname == GL_EMISSION ||
         pname == GL_AMBIENT_AND_DIFFUSE || pname == GL_LIGHT_MODEL_AMBIENT;
}
float intParam(GLenum pname, GLint v) { return isColorParam(pname) ? float((2.0 * v + 1.0) / 4294967295.0) : float(v); }

// How many values a vector parameter has (0: not a vector parameter we follow).
int paramCount(GLenum pname) {
  switch (pname) {
    case GL_AMBIENT: case GL_DIFFUSE: case GL_SPECULAR: case GL_POSITION: case GL_EMISSION:
    case GL_AMBIENT_AND_DIFFUSE: case GL_LIGHT_MODEL_AMBIENT: return 4;
    case GL_SPOT_DIRECTION: return 3;
    case GL_COLOR_INDEXES: return 3;
    default: return 1;
  }
}

void withParams(Context* c, Op op, const uint32_t* head, int nhead, GLenum pname, const float* v, int n) {
  uint32_t a[8] = {};
  for (int i = 0; i < nhead; ++i) a[i] = head[i];
  for (int i = 0; i < 4; ++i) a[nhead + i] = fbits(i < n ? v[i] : (i == 3 ? 1.0f : 0.0f));
  c->call(op, a, uint32_t(nhead + 4));
}

void lightfv(Context* c, GLenum light, GLenum pname, const float* v) {
  const uint32_t head[2] = {light, pname};
  withParams(c, Op::Light, head, 2, pname, v, paramCount(pname));
}
void materialfv(Context* c, GLenum face, GLenum pname, const float* v) {
  const uint32_t head[2] = {face, pname};
  withParams(c, Op::Material, head, 2, pname, v, paramCount(pname));
}
void lightModelfv(Context* c, GLenum pname, const float* v) {
  const uint32_t head[1] = {pname};
  withParams(c, Op::LightModel, head, 1, pname, v, paramCount(pname));
}
template <class F>
void withIntParams(GLenum pname, const GLint* v, F f) {
  float fv[4] = {0, 0, 0, 1};
  const int n = paramCount(pname);
  for (int i = 0; i < n; ++i) fv[i] = intParam(pname, v[i]);
  f(fv);
}
bool isScalar(GLenum pname) { return paramCount(pname) == 1; }

}  // namespace

// Matrices. glTranslate/glRotate/... are recorded as the matrix they multiply by.
RESTYLE_VOID_HOOK(glMatrixMode, (GLenum mode), (mode), ctx->call(Op::MatrixMode, {mode}))
RESTYLE_VOID_HOOK(glLoadIdentity, (void), (), ctx->call(Op::LoadIdentity, {}))
RESTYLE_VOID_HOOK(glPushMatrix, (void), (), ctx->call(Op::PushMatrix, {}))
RESTYLE_VOID_HOOK(glPopMatrix, (void), (), ctx->call(Op::PopMatrix, {}))
RESTYLE_VOID_HOOK(glLoadMatrixf, (const GLfloat* m), (m), if (m) loadMatrix(ctx, toMat(m)))
RESTYLE_VOID_HOOK(glLoadMatrixd, (const GLdouble* m), (m), if (m) loadMatrix(ctx, toMat(m)))
RESTYLE_VOID_HOOK(glMultMatrixf, (const GLfloat* m), (m), if (m) ctx->multMatrix(toMat(m)))
RESTYLE_VOID_HOOK(glMultMatrixd, (const GLdouble* m), (m), if (m) ctx->multMatrix(toMat(m)))
RESTYLE_VOID_HOOK(glLoadTransposeMatrixf, (const GLfloat* m), (m), if (m) loadMatrix(ctx, ri::transposed(toMat(m))))
RESTYLE_VOID_HOOK(glLoadTransposeMatrixd, (const GLdouble* m), (m), if (m) loadMatrix(ctx, ri::transposed(toMat(m))))
RESTYLE_VOID_HOOK(glMultTransposeMatrixf, (const GLfloat* m), (m), if (m) ctx->multMatrix(ri::transposed(toMat(m))))
RESTYLE_VOID_HOOK(glMultTransposeMatrixd, (const GLdouble* m), (m), if (m) ctx->multMatrix(ri::transposed(toMat(m))))
RESTYLE_VOID_HOOK(glTranslatef, (GLfloat x, GLfloat y, GLfloat z), (x, y, z), ctx->multMatrix(ri::translation(x, y, z)))
RESTYLE_VOID_HOOK(glTranslated, (GLdouble x, GLdouble y, GLdouble z), (x, y, z), ctx->multMatrix(ri::translation(x, y, z)))
RESTYLE_VOID_HOOK(glScalef, (GLfloat x, GLfloat y, GLfloat z), (x, y, z), ctx->multMatrix(ri::scaling(x, y, z)))
RESTYLE_VOID_HOOK(glScaled, (GLdouble x, GLdouble y, GLdouble z), (x, y, z), ctx->multMatrix(ri::scaling(x, y, z)))
RESTYLE_VOID_HOOK(glRotatef, (GLfloat a, GLfloat x, GLfloat y, GLfloat z), (a, x, y, z),
                  ctx->multMatrix(ri::rotation(a, x, y, z)))
RESTYLE_VOID_HOOK(glRotated, (GLdouble a, GLdouble x, GLdouble y, GLdouble z), (a, x, y, z),
                  ctx->multMatrix(ri::rotation(a, x, y, z)))
// GL_INVALID_VALUE cases (no effect): a zero-size box, and for glFrustum a
// non-positive near or far.
RESTYLE_VOID_HOOK(glFrustum, (GLdouble l, GLdouble r, GLdouble b, GLdouble t, GLdouble n, GLdouble f),
                  (l, r, b, t, n, f),
                  if (n > 0 && f > 0 && l != r && b != t && n != f) ctx->multMatrix(ri::frustum(l, r, b, t, n, f)))
RESTYLE_VOID_HOOK(glOrtho, (GLdouble l, GLdouble r, GLdouble b, GLdouble t, GLdouble n, GLdouble f), (l, r, b, t, n, f),
                  if (l != r && b != t && n != f) ctx->multMatrix(ri::ortho(l, r, b, t, n, f)))

// Enables.
RESTYLE_VOID_HOOK(glEnable, (GLenum cap), (cap), ctx->call(Op::Enable, {cap}))
RESTYLE_VOID_HOOK(glDisable, (GLenum cap), (cap), ctx->call(Op::Disable, {cap}))
RESTYLE_VOID_HOOK(glPushAttrib, (GLbitfield mask), (mask), ctx->call(Op::PushAttrib, {mask}))
RESTYLE_VOID_HOOK(glPopAttrib, (void), (), ctx->call(Op::PopAttrib, {}))

// Lighting.
RESTYLE_VOID_HOOK(glLightf, (GLenum light, GLenum pname, GLfloat v), (light, pname, v),
                  if (isScalar(pname)) lightfv(ctx, light, pname, &v))
RESTYLE_VOID_HOOK(glLighti, (GLenum light, GLenum pname, GLint v), (light, pname, v),
                  if (isScalar(pname)) { const float f = float(v); lightfv(ctx, light, pname, &f); })
RESTYLE_VOID_HOOK(glLightfv, (GLenum light, GLenum pname, const GLfloat* v), (light, pname, v),
                  if (v) lightfv(ctx, light, pname, v))
RESTYLE_VOID_HOOK(glLightiv, (GLenum light, GLenum pname, const GLint* v), (light, pname, v),
                  if (v) withIntParams(pname, v, [&](const float* f) { lightfv(ctx, light, pname, f); }))
RESTYLE_VOID_HOOK(glMaterialf, (GLenum face, GLenum pname, GLfloat v), (face, pname, v),
                  if (isScalar(pname)) materialfv(ctx, face, pname, &v))
RESTYLE_VOID_HOOK(glMateriali, (GLenum face, GLenum pname, GLint v), (face, pname, v),
                  if (isScalar(pname)) { const float f = float(v); materialfv(ctx, face, pname, &f); })
RESTYLE_VOID_HOOK(glMaterialfv, (GLenum face, GLenum pname, const GLfloat* v), (face, pname, v),
                  if (v) materialfv(ctx, face, pname, v))
RESTYLE_VOID_HOOK(glMaterialiv, (GLenum face, GLenum pname, const GLint* v), (face, pname, v),
                  if (v) withIntParams(pname, v, [&](const float* f) { materialfv(ctx, face, pname, f); }))
RESTYLE_VOID_HOOK(glLightModelf, (GLenum pname, GLfloat v), (pname, v), if (isScalar(pname)) lightModelfv(ctx, pname, &v))
RESTYLE_VOID_HOOK(glLightModeli, (GLenum pname, GLint v), (pname, v),
                  if (isScalar(pname)) { const float f = float(v); lightModelfv(ctx, pname, &f); })
RESTYLE_VOID_HOOK(glLightModelfv, (GLenum pname, const GLfloat* v), (pname, v), if (v) lightModelfv(ctx, pname, v))
RESTYLE_VOID_HOOK(glLightModeliv, (GLenum pname, const GLint* v), (pname, v),
                  if (v) withIntParams(pname, v, [&](const float* f) { lightModelfv(ctx, pname, f); }))
RESTYLE_VOID_HOOK(glColorMaterial, (GLenum face, GLenum mode), (face, mode), ctx->call(Op::ColorMaterial, {face, mode}))
RESTYLE_VOID_HOOK(glShadeModel, (GLenum mode), (mode), ctx->call(Op::ShadeModel, {mode}))

// Rasterization and per-fragment state.
RESTYLE_VOID_HOOK(glFrontFace, (GLenum mode), (mode), ctx->call(Op::FrontFace, {mode}))
RESTYLE_VOID_HOOK(glCullFace, (GLenum mode), (mode), ctx->call(Op::CullFace, {mode}))
RESTYLE_VOID_HOOK(glPolygonMode, (GLenum face, GLenum mode), (face, mode), ctx->call(Op::PolygonMode, {face, mode}))
RESTYLE_VOID_HOOK(glDepthFunc, (GLenum func), (func), ctx->call(Op::DepthFunc, {func}))
RESTYLE_VOID_HOOK(glDepthMask, (GLboolean flag), (flag), ctx->call(Op::DepthMask, {uint32_t(flag != 0)}))
RESTYLE_VOID_HOOK(glBlendFunc, (GLenum s, GLenum d), (s, d), ctx->call(Op::BlendFunc, {s, d}))
// The colour factors of separate blending (SFML and most 2D layers set the
// alpha factors apart); the style reproduces colour blending only.
RESTYLE_VOID_HOOK(glBlendFuncSeparate, (GLenum s, GLenum d, GLenum sa, GLenum da), (s, d, sa, da),
                  ctx->call(Op::BlendFunc, {s, d}))
RESTYLE_VOID_HOOK(glBlendFuncSeparateEXT, (GLenum s, GLenum d, GLenum sa, GLenum da), (s, d, sa, da),
                  ctx->call(Op::BlendFunc, {s, d}))
RESTYLE_VOID_HOOK(glLineWidth, (GLfloat w), (w), ctx->call(Op::LineWidth, {fbits(w)}))
RESTYLE_VOID_HOOK(glPointSize, (GLfloat s), (s), ctx->call(Op::PointSize, {fbits(s)}))
RESTYLE_VOID_HOOK(glViewport, (GLint x, GLint y, GLsizei w, GLsizei h), (x, y, w, h),
                  ctx->call(Op::Viewport, {uint32_t(x), uint32_t(y), uint32_t(w), uint32_t(h)}))
RESTYLE_VOID_HOOK(glDepthRange, (GLdouble n, GLdouble f), (n, f), doubles2(ctx, Op::DepthRange, n, f))
RESTYLE_VOID_HOOK(glDepthRangef, (GLfloat n, GLfloat f), (n, f), doubles2(ctx, Op::DepthRange, n, f))

// Framebuffer clears: the clear colour (GL_COLOR_BUFFER_BIT state) and the
// frame's first colour clear, which gives the Stream its background.
RESTYLE_VOID_HOOK(glClearColor, (GLfloat r, GLfloat g, GLfloat b, GLfloat a), (r, g, b, a),
                  ctx->call(Op::ClearColor, {fbits(r), fbits(g), fbits(b), fbits(a)}))
// A clear compiled into a list keeps lists from being skipped (skip.h).
RESTYLE_VOID_HOOK(glClear, (GLbitfield mask), (mask),
                  if (ctx->compiling()) restyle::intercept::skip::clearCompiled();
                  ctx->call(Op::Clear, {mask}))

// Textures.
RESTYLE_VOID_HOOK(glBindTexture, (GLenum target, GLuint texture), (target, texture),
                  ctx->call(Op::BindTexture, {target, texture}))
RESTYLE_VOID_HOOK(glActiveTexture, (GLenum texture), (texture), ctx->call(Op::ActiveTexture, {texture}))
