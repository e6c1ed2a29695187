// Immediate mode: glBegin/glEnd and every vertex-attribute command variant.
#include "intercept/convert.h"
#include "intercept/hooks.h"
#include "intercept/skip.h"

using restyle::intercept::Context;
using restyle::intercept::fbits;
using restyle::intercept::normalized;
using restyle::intercept::Op;

namespace {
// Integer normals and colours are normalized; float and double pass as is.
inline float nrm(GLbyte v) { return normalized(int8_t(v)); }
inline float nrm(GLubyte v) { return normalized(uint8_t(v)); }
inline float nrm(GLshort v) { return normalized(int16_t(v)); }
inline float nrm(GLushort v) { return normalized(uint16_t(v)); }
inline float nrm(GLint v) { return normalized(int32_t(v)); }
inline float nrm(GLuint v) { return normalized(uint32_t(v)); }
inline float nrm(GLfloat v) { return v; }
inline float nrm(GLdouble v) { return float(v); }

void color(Context* c, float r, float g, float b, float a) { c->call(Op::Color, {fbits(r), fbits(g), fbits(b), fbits(a)}); }
void normal(Context* c, float x, float y, float z) { c->call(Op::Normal, {fbits(x), fbits(y), fbits(z)}); }
void secondary(Context* c, float r, float g, float b) { c->call(Op::SecondaryColor, {fbits(r), fbits(g), fbits(b)}); }
uint32_t unitOf(GLenum target) { return target - GL_TEXTURE0; }  // past kMaxTexUnits: ignored by the mirror
}  // namespace

// --skip-app-draws: the rasterizer discard spans the whole primitive (it
// cannot change between glBegin and glEnd).
RESTYLE_HOOK(void, glBegin, (GLenum mode)) {
  restyle::intercept::skip::begin(mode);
  RESTYLE_CALL_REAL(glBegin, (mode));
  RESTYLE_MIRROR(ctx, ctx->call(Op::Begin, {mode}));
}
RESTYLE_HOOK(void, glEnd, (void)) {
  RESTYLE_CALL_REAL(glEnd, ());
  restyle::intercept::skip::end();
  RESTYLE_MIRROR(ctx, ctx->call(Op::End, {}));
}

// glVertex{2,3,4}{s,i,f,d}[v]
#define VERTEX_HOOKS(suf, T)                                                                                     \
  RESTYLE_VOID_HOOK(glVertex2##suf, (T x, T y), (x, y), ctx->vertex(float(x), float(y), 0, 1))                  \
  RESTYLE_VOID_HOOK(glVertex3##suf, (T x, T y, T z), (x, y, z), ctx->vertex(float(x), float(y), float(z), 1))   \
  RESTYLE_VOID_HOOK(glVertex4##suf, (T x, T y, T z, T w), (x, y, z, w),                                         \
                    ctx->vertex(float(x), float(y), float(z), float(w)))                                        \
  RESTYLE_VOID_HOOK(glVertex2##suf##v, (const T* v), (v), if (v) ctx->vertex(float(v[0]), float(v[1]), 0, 1))   \
  RESTYLE_VOID_HOOK(glVertex3##suf##v, (const T* v), (v),                                                       \
                    if (v) ctx->vertex(float(v[0]), float(v[1]), float(v[2]), 1))                               \
  RESTYLE_VOID_HOOK(glVertex4##suf##v, (const T* v), (v),                                                       \
                    if (v) ctx->vertex(float(v[0]), float(v[1]), float(v[2]), float(v[3])))
VERTEX_HOOKS(s, GLshort)
VERTEX_HOOKS(i, GLint)
VERTEX_HOOKS(f, GLfloat)
VERTEX_HOOKS(d, GLdouble)

// glTexCoord{1,2,3,4}{s,i,f,d}[v] and glMultiTexCoord{1,2,3,4}{s,i,f,d}[v]
#define TEXCOORD_HOOKS(suf, T)                                                                                     \
  RESTYLE_VOID_HOOK(glTexCoord1##suf, (T s), (s), ctx->texCoord(0, float(s), 0, 0, 1))                             \
  RESTYLE_VOID_HOOK(glTexCoord2##suf, (T s, T t), (s, t), ctx->texCoord(0, float(s), float(t), 0, 1))              \
  RESTYLE_VOID_HOOK(glTexCoord3##suf, (T s, T t, T r), (s, t, r),                                                  \
                    ctx->texCoord(0, float(s), float(t), float(r), 1))                                             \
  RESTYLE_VOID_HOOK(glTexCoord4##suf, (T s, T t, T r, T q), (s, t, r, q),                                          \
                    ctx->texCoord(0, float(s), float(t), float(r), float(q)))                                      \
  RESTYLE_VOID_HOOK(glTexCoord1##suf##v, (const T* v), (v), if (v) ctx->texCoord(0, float(v[0]), 0, 0, 1))         \
  RESTYLE_VOID_HOOK(glTexCoord2##suf##v, (const T* v), (v),                                                        \
                    if (v) ctx->texCoord(0, float(v[0]), float(v[1]), 0, 1))                                       \
  RESTYLE_VOID_HOOK(glTexCoord3##suf##v, (const T* v), (v),                                                        \
                    if (v) ctx->texCoord(0, float(v[0]), float(v[1]), float(v[2]), 1))                             \
  RESTYLE_VOID_HOOK(glTexCoord4##suf##v, (const T* v), (v),                                                        \
                    if (v) ctx->texCoord(0, float(v[0]), float(v[1]), float(v[2]), float(v[3])))                   \
  RESTYLE_VOID_HOOK(glMultiTexCoord1##suf, (GLenum u, T s), (u, s), ctx->texCoord(unitOf(u), float(s), 0, 0, 1))   \
  RESTYLE_VOID_HOOK(glMultiTexCoord2##suf, (GLenum u, T s, T t), (u, s, t),                                        \
                    ctx->texCoord(unitOf(u), float(s), float(t), 0, 1))                                            \
  RESTYLE_VOID_HOOK(glMultiTexCoord3##suf, (GLenum u, T s, T t, T r), (u, s, t, r),                                \
                    ctx->texCoord(unitOf(u), float(s), float(t), float(r), 1))                                     \
  RESTYLE_VOID_HOOK(glMultiTexCoord4##suf, (GLenum u, T s, T t, T r, T q), (u, s, t, r, q),                        \
                    ctx->texCoord(unitOf(u), float(s), float(t), float(r), float(q)))                              \
  RESTYLE_VOID_HOOK(glMultiTexCoord1##suf##v, (GLenum u, const T* v), (u, v),                                      \
                    if (v) ctx->texCoord(unitOf(u), float(v[0]), 0, 0, 1))                                         \
  RESTYLE_VOID_HOOK(glMultiTexCoord2##suf##v, (GLenum u, const T* v), (u, v),                                      \
                    if (v) ctx->texCoord(unitOf(u), float(v[0]), float(v[1]), 0, 1))                               \
  RESTYLE_VOID_HOOK(glMultiTexCoord3##suf##v, (GLenum u, const T* v), (u, v),                                      \
                    if (v) ctx->texCoord(unitOf(u), float(v[0]), float(v[1]), float(v[2]), 1))                     \
  RESTYLE_VOID_HOOK(glMultiTexCoord4##suf##v, (GLenum u, const T* v), (u, v),                                      \
                    if (v) ctx->texCoord(unitOf(u), float(v[0]), float(v[1]), float(v[2]), float(v[3])))
TEXCOORD_HOOKS(s, GLshort)
TEXCOORD_HOOKS(i, GLint)
TEXCOORD_HOOKS(f, GLfloat)
TEXCOORD_HOOKS(d, GLdouble)

// glNormal3{b,s,i,f,d}[v]
#define NORMAL_HOOKS(suf, T)                                                                         \
  RESTYLE_VOID_HOOK(glNormal3##suf, (T x, T y, T z), (x, y, z), normal(ctx, nrm(x), nrm(y), nrm(z))) \
  RESTYLE_VOID_HOOK(glNormal3##suf##v, (const T* v), (v), if (v) normal(ctx, nrm(v[0]), nrm(v[1]), nrm(v[2])))
NORMAL_HOOKS(b, GLbyte)
NORMAL_HOOKS(s, GLshort)
NORMAL_HOOKS(i, GLint)
NORMAL_HOOKS(f, GLfloat)
NORMAL_HOOKS(d, GLdouble)

// glColor{3,4}{b,s,i,f,d,ub,us,ui}[v] and glSecondaryColor3{...}[v]
#define COLOR_HOOKS(suf, T)                                                                                       \
  RESTYLE_VOID_HOOK(glColor3##suf, (T r, T g, T b), (r, g, b), color(ctx, nrm(r), nrm(g), nrm(b), 1))             \
  RESTYLE_VOID_HOOK(glColor4##suf, (T r, T g, T b, T a), (r, g, b, a), color(ctx, nrm(r), nrm(g), nrm(b), nrm(a))) \
  RESTYLE_VOID_HOOK(glColor3##suf##v, (const T* v), (v), if (v) color(ctx, nrm(v[0]), nrm(v[1]), nrm(v[2]), 1))   \
  RESTYLE_VOID_HOOK(glColor4##suf##v, (const T* v), (v),                                                          \
                    if (v) color(ctx, nrm(v[0]), nrm(v[1]), nrm(v[2]), nrm(v[3])))                                \
  RESTYLE_VOID_HOOK(glSecondaryColor3##suf, (T r, T g, T b), (r, g, b), secondary(ctx, nrm(r), nrm(g), nrm(b)))   \
  RESTYLE_VOID_HOOK(glSecondaryColor3##suf##v, (const T* v), (v),                                                 \
                    if (v) secondary(ctx, nrm(v[0]), nrm(v[1]), nrm(v[2])))
COLOR_HOOKS(b, GLbyte)
COLOR_HOOKS(s, GLshort)
COLOR_HOOKS(i, GLint)
COLOR_HOOKS(f, GLfloat)
COLOR_HOOKS(d, GLdouble)
COLOR_HOOKS(ub, GLubyte)
COLOR_HOOKS(us, GLushort)
COLOR_HOOKS(ui, GLuint)

RESTYLE_VOID_HOOK(glEdgeFlag, (GLboolean flag), (flag), ctx->call(Op::EdgeFlag, {uint32_t(flag != 0)}))
RESTYLE_VOID_HOOK(glEdgeFlagv, (const GLboolean* flag), (flag), if (flag) ctx->call(Op::EdgeFlag, {uint32_t(*flag != 0)}))

// glRect{s,i,f,d}[v]
#define RECT_HOOKS(suf, T)                                                                                    \
  RESTYLE_DRAW_HOOK(glRect##suf, (T x1, T y1, T x2, T y2), (x1, y1, x2, y2),                                  \
                    ctx->rect(float(x1), float(y1), float(x2), float(y2)))                                    \
  RESTYLE_DRAW_HOOK(glRect##suf##v, (const T* a, const T* b), (a, b),                                         \
                    if (a && b) ctx->rect(float(a[0]), float(a[1]), float(b[0]), float(b[1])))
RECT_HOOKS(s, GLshort)
RECT_HOOKS(i, GLint)
RECT_HOOKS(f, GLfloat)
RECT_HOOKS(d, GLdouble)

RESTYLE_VOID_HOOK(glArrayElement, (GLint i), (i), ctx->arrayElement(i))
