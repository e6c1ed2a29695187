/* app_inplace_state: does `restyle run --present inplace` leave the
 * program's GL state as it was? Built twice: app_inplace_state (OSMesa,
 * 160x120, frames end at glFinish) and app_inplace_state_glx (APP_GLX: an
 * Xlib window of 160x120, double-buffered, frames end at glXSwapBuffers).
 *
 * Each of 8 frames draws a cube of coloured quads in a plain state, then
 * pushes every attribute and sets distinctive state just before the frame
 * ends: viewport, scissor, the three matrix stacks (one pushed) and the
 * matrix mode, depth/blend/stencil/alpha/fog/lighting/logic-op/cull/
 * polygon/line/point state, colour and depth masks, texturing on units 1
 * and 2 and the active and client-active units, current colour, normal,
 * texture coordinates and raster position, pixel store (unpack and pack),
 * pixel zoom and transfer (scale, bias, GL_MAP_COLOR), draw and read
 * buffers, and, as the version allows, a GLSL program, buffer bindings
 * (array, pixel unpack and pack), a framebuffer object bound for drawing
 * and reading (complete, or incomplete), sRGB and rasterizer discard, and
 * GL_DEBUG_OUTPUT with a callback. It then reads all of it back
 * (glGetFloatv of about 150 values, and per texture unit), raises a GL
 * error of its own (none, GL_INVALID_ENUM, GL_INVALID_VALUE,
 * GL_INVALID_OPERATION, GL_STACK_OVERFLOW, GL_STACK_UNDERFLOW,
 * GL_INVALID_FRAMEBUFFER_OPERATION), ends the frame, and checks that
 * glGetError returns exactly its error and then GL_NO_ERROR, that every
 * value reads back the same, and that its debug callback heard of no
 * error it did not raise. Mismatches are printed to stderr; the exit
 * status is 0 when everything matched, 1 otherwise.
 *
 * After the last frame (the plain state restored) the final image is
 * written to argv[1] as PPM: the OSMesa buffer, or the GLX window as the X
 * server shows it after the swap (XGetImage).
 *
 * usage: app_inplace_state OUT.ppm
 */
#define GL_GLEXT_PROTOTYPES 1
#ifdef APP_GLX
#define APP_NO_OSMESA 1
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#endif
#include "common.h"

#include <GL/glext.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 160
#define H 120
#define FRAMES 8

#ifndef GL_DEBUG_OUTPUT
#define GL_DEBUG_OUTPUT 0x92E0
#endif

static int g_major = 1, g_minor = 0;
static int at_least(int a, int b) { return g_major > a || (g_major == a && g_minor >= b); }
static int g_failures = 0;
static unsigned g_debug_errors = 0;

#define NAME(p) {p, #p}
typedef struct {
  GLenum pname;
  const char* name;
} Query;

static const Query kQueries[] = {
    NAME(GL_VIEWPORT), NAME(GL_SCISSOR_BOX), NAME(GL_SCISSOR_TEST), NAME(GL_MODELVIEW_MATRIX),
    NAME(GL_PROJECTION_MATRIX), NAME(GL_TEXTURE_MATRIX), NAME(GL_MATRIX_MODE), NAME(GL_MODELVIEW_STACK_DEPTH),
    NAME(GL_PROJECTION_STACK_DEPTH), NAME(GL_TEXTURE_STACK_DEPTH), NAME(GL_ATTRIB_STACK_DEPTH),
    NAME(GL_CLIENT_ATTRIB_STACK_DEPTH), NAME(GL_DEPTH_TEST), NAME(GL_DEPTH_FUNC), NAME(GL_DEPTH_WRITEMASK),
    NAME(GL_DEPTH_RANGE), NAME(GL_DEPTH_CLEAR_VALUE), NAME(GL_BLEND), NAME(GL_BLEND_SRC), NAME(GL_BLEND_DST),
    NAME(GL_LIGHTING), NAME(GL_LIGHT0), NAME(GL_LIGHT1), NAME(GL_COLOR_MATERIAL), NAME(GL_NORMALIZE),
    NAME(GL_LIGHT_MODEL_TWO_SIDE), NAME(GL_LIGHT_MODEL_AMBIENT), NAME(GL_FOG), NAME(GL_FOG_COLOR),
    NAME(GL_FOG_MODE), NAME(GL_FOG_START), NAME(GL_FOG_END), NAME(GL_ALPHA_TEST), NAME(GL_ALPHA_TEST_FUNC),
    NAME(GL_ALPHA_TEST_REF), NAME(GL_STENCIL_TEST), NAME(GL_STENCIL_FUNC), NAME(GL_STENCIL_REF),
    NAME(GL_STENCIL_VALUE_MASK), NAME(GL_STENCIL_WRITEMASK), NAME(GL_STENCIL_FAIL),
    NAME(GL_STENCIL_PASS_DEPTH_FAIL), NAME(GL_STENCIL_PASS_DEPTH_PASS), NAME(GL_STENCIL_CLEAR_VALUE),
    NAME(GL_COLOR_WRITEMASK), NAME(GL_COLOR_CLEAR_VALUE), NAME(GL_DITHER), NAME(GL_COLOR_LOGIC_OP),
    NAME(GL_LOGIC_OP_MODE), NAME(GL_CULL_FACE), NAME(GL_CULL_FACE_MODE), NAME(GL_FRONT_FACE),
    NAME(GL_POLYGON_MODE), NAME(GL_POLYGON_OFFSET_FILL), NAME(GL_POLYGON_OFFSET_LINE),
    NAME(GL_POLYGON_OFFSET_FACTOR), NAME(GL_POLYGON_OFFSET_UNITS), NAME(GL_POLYGON_STIPPLE),
    NAME(GL_LINE_WIDTH), NAME(GL_LINE_SMOOTH), NAME(GL_LINE_STIPPLE), NAME(GL_POINT_SIZE), NAME(GL_POINT_SMOOTH),
    NAME(GL_SHADE_MODEL), NAME(GL_TEXTURE_1D), NAME(GL_TEXTURE_2D), NAME(GL_TEXTURE_BINDING_1D),
    NAME(GL_TEXTURE_BINDING_2D), NAME(GL_CURRENT_COLOR), NAME(GL_CURRENT_INDEX), NAME(GL_CURRENT_NORMAL),
    NAME(GL_CURRENT_TEXTURE_COORDS), NAME(GL_CURRENT_RASTER_POSITION), NAME(GL_CURRENT_RASTER_COLOR),
    NAME(GL_CURRENT_RASTER_TEXTURE_COORDS), NAME(GL_CURRENT_RASTER_POSITION_VALID),
    NAME(GL_CURRENT_RASTER_DISTANCE), NAME(GL_UNPACK_ALIGNMENT), NAME(GL_UNPACK_ROW_LENGTH),
    NAME(GL_UNPACK_SKIP_PIXELS), NAME(GL_UNPACK_SKIP_ROWS), NAME(GL_UNPACK_SWAP_BYTES), NAME(GL_UNPACK_LSB_FIRST),
    NAME(GL_PACK_ALIGNMENT), NAME(GL_PACK_ROW_LENGTH), NAME(GL_PACK_SKIP_PIXELS), NAME(GL_PACK_SKIP_ROWS),
    NAME(GL_PACK_SWAP_BYTES), NAME(GL_ZOOM_X), NAME(GL_ZOOM_Y), NAME(GL_RED_SCALE), NAME(GL_RED_BIAS),
    NAME(GL_GREEN_SCALE), NAME(GL_GREEN_BIAS), NAME(GL_BLUE_SCALE), NAME(GL_BLUE_BIAS), NAME(GL_ALPHA_SCALE),
    NAME(GL_ALPHA_BIAS), NAME(GL_DEPTH_SCALE), NAME(GL_DEPTH_BIAS), NAME(GL_MAP_COLOR), NAME(GL_MAP_STENCIL),
    NAME(GL_INDEX_SHIFT), NAME(GL_INDEX_OFFSET), NAME(GL_DRAW_BUFFER), NAME(GL_READ_BUFFER), NAME(GL_LIST_BASE),
    NAME(GL_LIST_INDEX), NAME(GL_LIST_MODE), NAME(GL_RENDER_MODE), NAME(GL_CLIP_PLANE0), NAME(GL_TEXTURE_GEN_S),
    NAME(GL_AUTO_NORMAL), NAME(GL_MAP1_VERTEX_3), NAME(GL_ACCUM_CLEAR_VALUE), NAME(GL_EDGE_FLAG),
    NAME(GL_VERTEX_ARRAY), NAME(GL_COLOR_ARRAY), NAME(GL_NORMAL_ARRAY), NAME(GL_TEXTURE_COORD_ARRAY),
    NAME(GL_VERTEX_ARRAY_SIZE), NAME(GL_VERTEX_ARRAY_STRIDE), NAME(GL_PERSPECTIVE_CORRECTION_HINT),
    NAME(GL_FOG_HINT), NAME(GL_LINE_SMOOTH_HINT),
};
static const Query kQueries12[] = {
    NAME(GL_TEXTURE_3D), NAME(GL_TEXTURE_BINDING_3D), NAME(GL_UNPACK_IMAGE_HEIGHT), NAME(GL_UNPACK_SKIP_IMAGES),
    NAME(GL_PACK_IMAGE_HEIGHT), NAME(GL_RESCALE_NORMAL), NAME(GL_LIGHT_MODEL_COLOR_CONTROL),
};
static const Query kQueries13[] = {
    NAME(GL_ACTIVE_TEXTURE), NAME(GL_CLIENT_ACTIVE_TEXTURE), NAME(GL_TEXTURE_CUBE_MAP), NAME(GL_MULTISAMPLE),
    NAME(GL_SAMPLE_COVERAGE), NAME(GL_SAMPLE_ALPHA_TO_COVERAGE), NAME(GL_SAMPLE_ALPHA_TO_ONE),
    NAME(GL_SAMPLE_COVERAGE_VALUE), NAME(GL_SAMPLE_COVERAGE_INVERT),
};
static const Query kQueries14[] = {
    NAME(GL_COLOR_SUM), NAME(GL_CURRENT_SECONDARY_COLOR), NAME(GL_BLEND_COLOR), NAME(GL_BLEND_EQUATION),
    NAME(GL_BLEND_SRC_RGB), NAME(GL_BLEND_DST_RGB), NAME(GL_BLEND_SRC_ALPHA), NAME(GL_BLEND_DST_ALPHA),
    NAME(GL_CURRENT_FOG_COORD),
};
static const Query kQueries15[] = {NAME(GL_ARRAY_BUFFER_BINDING), NAME(GL_ELEMENT_ARRAY_BUFFER_BINDING)};
static const Query kQueries20[] = {
    NAME(GL_CURRENT_PROGRAM), NAME(GL_BLEND_EQUATION_ALPHA), NAME(GL_STENCIL_BACK_FUNC), NAME(GL_STENCIL_BACK_REF),
    NAME(GL_STENCIL_BACK_WRITEMASK), NAME(GL_POINT_SPRITE), NAME(GL_VERTEX_PROGRAM_POINT_SIZE),
};
static const Query kQueries21[] = {NAME(GL_PIXEL_UNPACK_BUFFER_BINDING), NAME(GL_PIXEL_PACK_BUFFER_BINDING)};
static const Query kQueries30[] = {
    NAME(GL_DRAW_FRAMEBUFFER_BINDING), NAME(GL_READ_FRAMEBUFFER_BINDING), NAME(GL_RENDERBUFFER_BINDING),
    NAME(GL_FRAMEBUFFER_SRGB), NAME(GL_RASTERIZER_DISCARD), NAME(GL_VERTEX_ARRAY_BINDING),
    NAME(GL_CLAMP_READ_COLOR), NAME(GL_DRAW_BUFFER0), NAME(GL_DRAW_BUFFER1),
};
static const Query kQueries31[] = {NAME(GL_TEXTURE_BINDING_RECTANGLE), NAME(GL_PRIMITIVE_RESTART)};
static const Query kQueries32[] = {NAME(GL_SAMPLE_MASK), NAME(GL_PROVOKING_VERTEX), NAME(GL_DEPTH_CLAMP)};
static const Query kQueries33[] = {NAME(GL_SAMPLER_BINDING)};
static const Query kQueries40[] = {NAME(GL_SAMPLE_SHADING), NAME(GL_TRANSFORM_FEEDBACK_BINDING)};
static const Query kQueries41[] = {NAME(GL_PROGRAM_PIPELINE_BINDING)};
static const Query kQueries43[] = {NAME(GL_DEBUG_OUTPUT), NAME(GL_DEBUG_OUTPUT_SYNCHRONOUS)};

#define MAX_VALUES 4096
typedef struct {
  int n;
  GLfloat v[MAX_VALUES][16];
  const char* name[MAX_VALUES];
  int unit[MAX_VALUES];
} Snapshot;

static void take(Snapshot* s, const Query* q, int count, int unit, int check) {
  for (int i = 0; i < count && s->n < MAX_VALUES; ++i) {
    GLfloat* v = s->v[s->n];
    for (int k = 0; k < 16; ++k) v[k] = -12345.0f;
    glGetFloatv(q[i].pname, v);
    if (check) {
      const GLenum e = glGetError();
      if (e != GL_NO_ERROR) {
        fprintf(stderr, "app_inplace_state: glGetFloatv(%s) raised 0x%04x (a test bug)\n", q[i].name, e);
        ++g_failures;
      }
    }
    s->name[s->n] = q[i].name;
    s->unit[s->n] = unit;
    s->n++;
  }
}

static void snapshot(Snapshot* s, int check) {
  s->n = 0;
#define TAKE(list, a, b) \
  if (at_least(a, b)) take(s, list, (int)(sizeof list / sizeof list[0]), -1, check)
  TAKE(kQueries, 1, 0);
  TAKE(kQueries12, 1, 2);
  TAKE(kQueries13, 1, 3);
  TAKE(kQueries14, 1, 4);
  TAKE(kQueries15, 1, 5);
  TAKE(kQueries20, 2, 0);
  TAKE(kQueries21, 2, 1);
  TAKE(kQueries30, 3, 0);
  TAKE(kQueries31, 3, 1);
  TAKE(kQueries32, 3, 2);
  TAKE(kQueries33, 3, 3);
  TAKE(kQueries40, 4, 0);
  TAKE(kQueries41, 4, 1);
  TAKE(kQueries43, 4, 3);
#undef TAKE
  if (!at_least(1, 3)) return;
  /* Every texture unit's enables, bindings, matrix and environment. */
  static const Query per_unit[] = {NAME(GL_TEXTURE_1D), NAME(GL_TEXTURE_2D), NAME(GL_TEXTURE_3D),
                                   NAME(GL_TEXTURE_CUBE_MAP), NAME(GL_TEXTURE_BINDING_2D), NAME(GL_TEXTURE_MATRIX),
                                   NAME(GL_TEXTURE_STACK_DEPTH), NAME(GL_TEXTURE_GEN_S)};
  GLint active = GL_TEXTURE0;
  glGetIntegerv(GL_ACTIVE_TEXTURE, &active);
  for (int u = 0; u < 4; ++u) {
    glActiveTexture((GLenum)(GL_TEXTURE0 + u));
    take(s, per_unit, (int)(sizeof per_unit / sizeof per_unit[0]), u, check);
    if (s->n < MAX_VALUES) {
      GLfloat* v = s->v[s->n];
      for (int k = 0; k < 16; ++k) v[k] = -12345.0f;
      glGetTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, v);
      glGetTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, v + 1);
      s->name[s->n] = "GL_TEXTURE_ENV_MODE/COLOR";
      s->unit[s->n] = u;
      s->n++;
    }
  }
  glActiveTexture((GLenum)active);
}

static void compare(const Snapshot* a, const Snapshot* b, int frame) {
  if (a->n != b->n) {
    fprintf(stderr, "frame %d: %d values before, %d after\n", frame, a->n, b->n);
    ++g_failures;
    return;
  }
  for (int i = 0; i < a->n; ++i) {
    if (memcmp(a->v[i], b->v[i], sizeof a->v[i]) == 0) continue;
    fprintf(stderr, "frame %d: %s", frame, a->name[i]);
    if (a->unit[i] >= 0) fprintf(stderr, " (unit %d)", a->unit[i]);
    fprintf(stderr, " changed:");
    for (int k = 0; k < 16 && a->v[i][k] != -12345.0f; ++k) fprintf(stderr, " %g->%g", a->v[i][k], b->v[i][k]);
    fprintf(stderr, "\n");
    ++g_failures;
  }
}

static void draw_cube(void) {
  static const float v[6][4][3] = {
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},     {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},
      {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},     {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},
      {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}},     {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
  };
  static const float c[6][3] = {{0.9f, 0.2f, 0.2f}, {0.2f, 0.9f, 0.2f}, {0.2f, 0.3f, 0.9f},
                                {0.9f, 0.9f, 0.2f}, {0.9f, 0.3f, 0.9f}, {0.2f, 0.9f, 0.9f}};
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glColor3fv(c[f]);
    for (int k = 0; k < 4; ++k) glVertex3fv(v[f][k]);
  }
  glEnd();
}

static void GLAPIENTRY on_debug(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length,
                                const GLchar* message, const void* user) {
  (void)source, (void)id, (void)severity, (void)length, (void)message, (void)user;
  if (type == GL_DEBUG_TYPE_ERROR) ++g_debug_errors;
}

static GLuint g_tex, g_prog, g_buf, g_fbo, g_fbo_incomplete, g_rbo;

static void setup_objects(void) {
  static const unsigned char texels[4 * 4 * 4] = {255, 0, 0, 255, 0, 255, 0, 255};
  glGenTextures(1, &g_tex);
  glBindTexture(GL_TEXTURE_2D, g_tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 4, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
  if (at_least(1, 5)) glGenBuffers(1, &g_buf);
  if (at_least(2, 0)) {
    const char* vs = "void main() { gl_Position = ftransform(); gl_FrontColor = gl_Color; }";
    const char* fs = "void main() { gl_FragColor = vec4(1.0, 1.0, 0.0, 1.0) * gl_Color; }";
    GLuint v = glCreateShader(GL_VERTEX_SHADER), f = glCreateShader(GL_FRAGMENT_SHADER);
    glShaderSource(v, 1, &vs, NULL);
    glShaderSource(f, 1, &fs, NULL);
    glCompileShader(v);
    glCompileShader(f);
    g_prog = glCreateProgram();
    glAttachShader(g_prog, v);
    glAttachShader(g_prog, f);
    glLinkProgram(g_prog);
    GLint ok = 0;
    glGetProgramiv(g_prog, GL_LINK_STATUS, &ok);
    if (!ok) {
      fprintf(stderr, "app_inplace_state: the GLSL program does not link\n");
      ++g_failures;
    }
  }
  if (at_least(3, 0)) {
    glGenRenderbuffers(1, &g_rbo);
    glBindRenderbuffer(GL_RENDERBUFFER, g_rbo);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 32, 32);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glGenFramebuffers(1, &g_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, g_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g_rbo);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      fprintf(stderr, "app_inplace_state: the framebuffer object is incomplete\n");
      ++g_failures;
    }
    glGenFramebuffers(1, &g_fbo_incomplete);
    glBindFramebuffer(GL_FRAMEBUFFER, g_fbo_incomplete);  /* no attachments */
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
}

/* The state in force when frame f ends (after glPushAttrib/glPushClientAttrib). */
static void distinctive_state(int f) {
  glViewport(3 + f, 5, 150, 100);
  glScissor(2, 3, 40 + f, 50);
  glEnable(GL_SCISSOR_TEST);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(-2 - f, 2, -1.5, 1.5, -10, 10);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslatef(0.5f, 0.25f, -1.0f);
  glPushMatrix();
  glRotatef(10.0f * (float)f, 0, 0, 1);
  glColor4f(0.3f, 0.6f, 0.9f, 0.5f);
  glNormal3f(0.0f, 0.6f, 0.8f);
  glTexCoord4f(0.25f, 0.75f, 0.5f, 2.0f);
  glRasterPos3f(0.1f, 0.2f, 0.0f);

  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_FALSE);
  glDepthRange(0.1, 0.9);
  glClearDepth(0.75);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT1);
  glEnable(GL_COLOR_MATERIAL);
  glEnable(GL_NORMALIZE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  const GLfloat ambient[4] = {0.3f, 0.2f, 0.1f, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glEnable(GL_FOG);
  glFogi(GL_FOG_MODE, GL_LINEAR);
  const GLfloat fog[4] = {0.5f, 0.25f, 0.125f, 1.0f};
  glFogfv(GL_FOG_COLOR, fog);
  glFogf(GL_FOG_START, 2.0f);
  glFogf(GL_FOG_END, 9.0f);
  glEnable(GL_ALPHA_TEST);
  glAlphaFunc(GL_GREATER, 0.25f);
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_EQUAL, 3, 0x0f);
  glStencilMask(0x05);
  glStencilOp(GL_INCR, GL_DECR, GL_INVERT);
  glClearStencil(2);
  glColorMask(GL_TRUE, GL_FALSE, GL_TRUE, GL_FALSE);
  glClearColor(0.2f, 0.4f, 0.6f, 0.8f);
  glDisable(GL_DITHER);
  if (f % 2 == 0) {
    glEnable(GL_COLOR_LOGIC_OP);
    glLogicOp(GL_XOR);
  }
  glEnable(GL_CULL_FACE);
  glCullFace(GL_FRONT);
  glFrontFace(GL_CW);
  glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glEnable(GL_POLYGON_STIPPLE);
  glPolygonOffset(1.5f, 2.0f);
  glLineWidth(3.0f);
  glEnable(GL_LINE_SMOOTH);
  glEnable(GL_LINE_STIPPLE);
  glPointSize(4.0f);
  glShadeModel(GL_FLAT);
  glEnable(GL_CLIP_PLANE0);
  glEnable(GL_TEXTURE_GEN_S);
  glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_FASTEST);
  glListBase(7);
  glEnable(GL_TEXTURE_2D);  /* unit 0, nothing bound */

  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 7);
  glPixelStorei(GL_UNPACK_SKIP_PIXELS, 2);
  glPixelStorei(GL_UNPACK_SKIP_ROWS, 3);
  glPixelStorei(GL_UNPACK_SWAP_BYTES, GL_TRUE);
  glPixelStorei(GL_UNPACK_LSB_FIRST, GL_TRUE);
  glPixelStorei(GL_PACK_ALIGNMENT, 2);
  glPixelStorei(GL_PACK_ROW_LENGTH, 9);
  glPixelStorei(GL_PACK_SKIP_ROWS, 1);
  glPixelZoom(2.0f, -3.0f);
  glPixelTransferf(GL_RED_SCALE, 0.5f);
  glPixelTransferf(GL_GREEN_BIAS, 0.125f);
  glPixelTransferf(GL_ALPHA_SCALE, 0.25f);
  glPixelTransferi(GL_MAP_COLOR, GL_TRUE);
  glReadBuffer(GL_FRONT);
  if (f % 2 == 1) glDrawBuffer(GL_FRONT);

  if (at_least(1, 2)) {
    glPixelStorei(GL_UNPACK_IMAGE_HEIGHT, 5);
    glPixelStorei(GL_UNPACK_SKIP_IMAGES, 1);
    glEnable(GL_RESCALE_NORMAL);
  }
  if (at_least(1, 3)) {
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, g_tex);
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_DECAL);
    glMatrixMode(GL_TEXTURE);
    glScalef(2.0f, 3.0f, 1.0f);
    glActiveTexture(GL_TEXTURE2);
    glEnable(GL_TEXTURE_1D);
    glEnable(GL_TEXTURE_CUBE_MAP);
    glActiveTexture(GL_TEXTURE1);
    glClientActiveTexture(GL_TEXTURE2);
    glEnable(GL_SAMPLE_COVERAGE);
    glSampleCoverage(0.5f, GL_TRUE);
    glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  }
  glMatrixMode(f % 2 ? GL_TEXTURE : GL_PROJECTION);
  if (at_least(1, 4)) {
    glEnable(GL_COLOR_SUM);
    glSecondaryColor3f(0.1f, 0.2f, 0.3f);
    glBlendColor(0.1f, 0.2f, 0.3f, 0.4f);
    glBlendEquation(GL_FUNC_REVERSE_SUBTRACT);
    glFogCoordf(0.5f);
  }
  if (at_least(1, 5)) glBindBuffer(GL_ARRAY_BUFFER, g_buf);
  if (at_least(2, 0) && f % 3 != 0) glUseProgram(g_prog);
  if (at_least(2, 1) && f % 2 == 1) {
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, g_buf);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, g_buf);
  }
  if (at_least(3, 0)) {
    if (f % 2 == 0) glEnable(GL_FRAMEBUFFER_SRGB);
    if (f % 3 == 2) glEnable(GL_RASTERIZER_DISCARD);
    glBindRenderbuffer(GL_RENDERBUFFER, g_rbo);
    if (f == 3 || f == 7) glBindFramebuffer(GL_FRAMEBUFFER, g_fbo);
    if (f == 5) glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g_fbo);
    if (f % 7 == 6) glBindFramebuffer(GL_DRAW_FRAMEBUFFER, g_fbo_incomplete);
  }
  if (at_least(3, 2)) glProvokingVertex(GL_FIRST_VERTEX_CONVENTION);
  if (at_least(4, 3) && f % 2 == 0) glEnable(GL_DEBUG_OUTPUT);
}

/* Raises the frame's GL error (changing no state); returns it. */
static GLenum raise_error(int f) {
  switch (f % 7) {
    case 1:
      glEnable(0x7fff);
      return GL_INVALID_ENUM;
    case 2: {
      GLuint t;
      glGenTextures(-1, &t);
      return GL_INVALID_VALUE;
    }
    case 3:
      glEndList();
      return GL_INVALID_OPERATION;
    case 4: {
      GLint mode, depth, max;
      glGetIntegerv(GL_MATRIX_MODE, &mode);
      glMatrixMode(GL_MODELVIEW);
      glGetIntegerv(GL_MODELVIEW_STACK_DEPTH, &depth);
      glGetIntegerv(GL_MAX_MODELVIEW_STACK_DEPTH, &max);
      for (int i = depth; i < max; ++i) glPushMatrix();
      glPushMatrix(); /* overflows */
      for (int i = depth; i < max; ++i) glPopMatrix();
      glMatrixMode((GLenum)mode);
      return GL_STACK_OVERFLOW;
    }
    case 5: {
      GLint mode;
      glGetIntegerv(GL_MATRIX_MODE, &mode);
      glMatrixMode(GL_PROJECTION);
      glPopMatrix(); /* the projection stack holds only its top */
      glMatrixMode((GLenum)mode);
      return GL_STACK_UNDERFLOW;
    }
    case 6:
      if (!at_least(3, 0)) return GL_NO_ERROR;
      glClear(GL_COLOR_BUFFER_BIT); /* the incomplete framebuffer object is bound */
      return GL_INVALID_FRAMEBUFFER_OPERATION;
    default: return GL_NO_ERROR;
  }
}

#ifdef APP_GLX
static Display* g_dpy;
static Window g_win;
static Bool is_map_notify(Display* dpy, XEvent* ev, XPointer arg) {
  (void)dpy;
  return ev->type == MapNotify && ev->xmap.window == *(Window*)arg;
}
static void end_frame(void) { glXSwapBuffers(g_dpy, g_win); }
/* The window's pixels as the X server shows them (XGetImage after the
 * swap), written as PPM: what a screenshot of the window would show. */
static int write_window_ppm(Display* dpy, Window win, int w, int h, const char* path) {
  XSync(dpy, False);
  XImage* img = XGetImage(dpy, win, 0, 0, (unsigned)w, (unsigned)h, AllPlanes, ZPixmap);
  if (!img) {
    fprintf(stderr, "XGetImage failed\n");
    return 1;
  }
  unsigned char* rgb = malloc((size_t)w * (size_t)h * 3);
  if (!rgb) return 1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned long p = XGetPixel(img, x, y);
      unsigned char* d = rgb + 3 * ((size_t)(h - 1 - y) * (size_t)w + (size_t)x); /* app_write_ppm flips */
      d[0] = (unsigned char)((p & img->red_mask) >> __builtin_ctzl(img->red_mask));
      d[1] = (unsigned char)((p & img->green_mask) >> __builtin_ctzl(img->green_mask));
      d[2] = (unsigned char)((p & img->blue_mask) >> __builtin_ctzl(img->blue_mask));
    }
  XDestroyImage(img);
  const int rc = app_write_ppm(path, rgb, w, h, w * 3, 1);
  free(rgb);
  return rc;
}

#else
static void end_frame(void) { glFinish(); }
#endif

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
#ifdef APP_GLX
  g_dpy = XOpenDisplay(NULL);
  if (!g_dpy) {
    fprintf(stderr, "app_inplace_state: cannot open display\n");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                   GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(g_dpy, DefaultScreen(g_dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_inplace_state: no double-buffered RGBA visual\n");
    return 1;
  }
  Window root = RootWindow(g_dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(g_dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask;
  g_win = XCreateWindow(g_dpy, root, 0, 0, W, H, 0, vi->depth, InputOutput, vi->visual,
                        CWBorderPixel | CWColormap | CWEventMask, &swa);
  XMapWindow(g_dpy, g_win);
  XEvent ev;
  XIfEvent(g_dpy, &ev, is_map_notify, (XPointer)&g_win);
  GLXContext ctx = glXCreateContext(g_dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(g_dpy, g_win, ctx)) {
    fprintf(stderr, "app_inplace_state: cannot create or bind a GLX context\n");
    return 1;
  }
#else
  AppContext app;
  app_create(&app, W, H, NULL);
#endif
  const char* version = (const char*)glGetString(GL_VERSION);
  if (!version || sscanf(version, "%d.%d", &g_major, &g_minor) != 2) {
    fprintf(stderr, "app_inplace_state: no GL version\n");
    return 1;
  }
  printf("GL_VERSION %s\n", version);
  setup_objects();
  if (at_least(4, 3)) glDebugMessageCallback(on_debug, NULL);
  glClearColor(0.1f, 0.1f, 0.2f, 1.0f);

  static Snapshot before, after;
  for (int f = 0; f < FRAMES; ++f) {
    /* The frame, in a plain state. */
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    app_frustum(W, H);
    glEnable(GL_DEPTH_TEST);
    glTranslatef(0, 0, -5);
    glRotatef(25.0f + 9.0f * (float)f, 1, 0, 0);
    glRotatef(35.0f + 13.0f * (float)f, 0, 1, 0);
    draw_cube();
    glDisable(GL_DEPTH_TEST);

    glPushAttrib(GL_ALL_ATTRIB_BITS);
    glPushClientAttrib(GL_CLIENT_ALL_ATTRIB_BITS);
    distinctive_state(f);
    if (glGetError() != GL_NO_ERROR) {
      fprintf(stderr, "frame %d: setting the state raised an error (a test bug)\n", f);
      ++g_failures;
    }
    snapshot(&before, 1);
    const unsigned debug_before = g_debug_errors;
    const GLenum raised = raise_error(f);
    const unsigned debug_raised = g_debug_errors - debug_before;
    end_frame();
    const GLenum e1 = glGetError();
    const GLenum e2 = glGetError();
    if (e1 != raised || e2 != GL_NO_ERROR) {
      fprintf(stderr, "frame %d: glGetError after the frame gave 0x%04x then 0x%04x; the program raised 0x%04x\n", f,
              e1, e2, raised);
      ++g_failures;
    }
    if (g_debug_errors - debug_before != debug_raised) {
      fprintf(stderr, "frame %d: the debug callback heard of %u errors; the program raised %u\n", f,
              g_debug_errors - debug_before, debug_raised);
      ++g_failures;
    }
    snapshot(&after, 0);
    compare(&before, &after, f);
    printf("frame %d: %d values compared, error 0x%04x\n", f, before.n, raised);

    /* Back to the plain state. */
    if (at_least(2, 0)) glUseProgram(0);
    if (at_least(1, 5)) glBindBuffer(GL_ARRAY_BUFFER, 0);
    if (at_least(2, 1)) {
      glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
      glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    }
    if (at_least(3, 0)) {
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glBindRenderbuffer(GL_RENDERBUFFER, 0);
    }
    glMatrixMode(GL_MODELVIEW);
    glPopMatrix();
    glPopClientAttrib();
    glPopAttrib();
    if (glGetError() != GL_NO_ERROR) {
      fprintf(stderr, "frame %d: restoring the plain state raised an error (a test bug)\n", f);
      ++g_failures;
    }
  }

  int rc;
#ifdef APP_GLX
  glFinish();
  rc = write_window_ppm(g_dpy, g_win, W, H, out);
  glXMakeCurrent(g_dpy, None, NULL);
  glXDestroyContext(g_dpy, ctx);
  XDestroyWindow(g_dpy, g_win);
  XFree(vi);
  XCloseDisplay(g_dpy);
#else
  rc = app_write_buffer(&app, out);
  app_destroy(&app);
#endif
  if (rc != 0) return 1;
  if (g_failures) {
    fprintf(stderr, "app_inplace_state: %d mismatches\n", g_failures);
    return 1;
  }
  printf("app_inplace_state: all state matched\n");
  return 0;
}
