/* app_immediate: immediate mode (glBegin/glEnd) with every primitive type,
 * glRect*, glArrayElement, and a spread of attribute entry points and types.
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100) (object coordinates
 * are pixels, origin bottom left), modelview identity, viewport 0 0 128 96.
 * The picture is a 4x4 grid of 32x24 cells; each part draws in its own cell,
 * so every vertex position of the frame is unique.
 *
 * ONE frame (ended by glFinish). Every part is source "immediate":
 *
 *   part                                         points  segs  tris  verts
 *   P1  GL_POINTS, 6 glVertex2*                       6     -     -      6
 *   P2  GL_LINES, 7 glVertex3* (7th incomplete)       -     3     -      7
 *   P3  GL_LINE_STRIP, 4 glVertex4*                   -     3     -      4
 *   P4  GL_LINE_LOOP, 4 glVertex4*v                   -     4     -      4
 *   P5  GL_TRIANGLES, 6 (edge flags)                  -     -     2      6
 *   P6  GL_TRIANGLE_STRIP, 5                          -     -     3      5
 *   P7  GL_TRIANGLE_FAN, 6                            -     -     4      6
 *   P8  GL_QUADS, 8 (2 quads)                         -     -     4      8
 *   P9  GL_QUAD_STRIP, 6                              -     -     4      6
 *   P10 GL_POLYGON, 5                                 -     -     3      5
 *   P11 glRecti, glRects, glRectf, glRectdv           -     -     8     16
 *   P12 glArrayElement: GL_TRIANGLES 3 elements,
 *       GL_TRIANGLE_STRIP 4 elements                  -     -     3      7
 *   P13 lit GL_QUADS, 8 (glNormal3b/s/i/f/d + v)      -     -     4      8
 *   P14 lit GL_TRIANGLES, 6 (texcoords, multitex,
 *       secondary colours)                            -     -     2      6
 *   -----------------------------------------------------------------------
 *   frame 0 total                                     6    10    37     94
 *
 * Lighting (GL_LIGHT0, GL_NORMALIZE) is on for P13 and P14 only.
 *
 * Concrete values (object space, as the Stream must hold them):
 *   - first vertex of the frame: P1, position (6, 84, 0, 1), colour from
 *     glColor3ub(255, 128, 0) = (1, 128/255, 0, 1)
 *   - P2 vertex at (40, 78, 0, 1) has colour glColor3b(100, 50, 0)
 *     = (201/255, 101/255, 1/255, 1)
 *   - P3 second vertex is glVertex4f(140, 160, 0, 2): position (140, 160, 0, 2)
 *   - P12 first vertex (100, 28, 0, 1), colour array GL_UNSIGNED_BYTE
 *     (255, 0, 255, 255) = (1, 0, 1, 1)
 *   - P13 first vertex (4, 4, 0, 1), normal glNormal3b(0, 0, 127)
 *     = (1/255, 1/255, 1)
 *   - P14 first vertex (68, 4, 0, 1): glTexCoord2f(0.25, 0.75) = (0.25, 0.75, 0, 1),
 *     glMultiTexCoord2f(GL_TEXTURE1, 0.5, 0.125) = (0.5, 0.125, 0, 1),
 *     glSecondaryColor3ub(255, 0, 0) = (1, 0, 0), glColor3f(0.9, 0.8, 0.1)
 * Checkpoints printed: "setup", "points-lines", "triangles", "rects-arrays",
 * "lit", "end"; all 0x0000.
 */
#define GL_GLEXT_PROTOTYPES
#include "common.h"

#include <GL/glext.h>
#include <limits.h>
#include <stdio.h>

/* Cell origins: column c (0..3) from the left, row r (0..3) from the top. */
#define CX(c) ((c) * 32 + 4)
#define CY(r) ((3 - (r)) * 24 + 2)

static void points(void) { /* P1, cell (0, 0): origin (4, 74) */
  const GLint iv[2] = {CX(0) + 2 + 16, CY(0) + 10};
  const GLfloat fv[2] = {CX(0) + 2 + 20, CY(0) + 10};
  glPointSize(3);
  glBegin(GL_POINTS);
  glColor3ub(255, 128, 0);
  glVertex2i(CX(0) + 2, CY(0) + 10); /* (6, 84): first vertex of the frame */
  glColor3s(32767, 0, 16383);
  glVertex2s(CX(0) + 2 + 4, CY(0) + 10);
  glColor3us(0, 65535, 0);
  glVertex2f(CX(0) + 2 + 8, CY(0) + 10);
  glColor4f(0, 0, 1, 1);
  glVertex2d(CX(0) + 2 + 12, CY(0) + 10);
  glColor3ui(UINT_MAX, UINT_MAX, 0);
  glVertex2iv(iv);
  glColor3i(INT_MAX, 0, INT_MAX);
  glVertex2fv(fv);
  glEnd();
  glPointSize(1);
}

static void lines(void) { /* P2, cell (1, 0): origin (36, 74) */
  const GLshort sv[3] = {CX(1) + 20, CY(0) + 4, 0};
  const GLdouble dv[3] = {CX(1) + 22, CY(0) + 18, 0};
  const GLint ivv[3] = {CX(1) + 12, CY(0) + 10, 0};
  glBegin(GL_LINES);
  glColor3b(100, 50, 0);
  glVertex3s(CX(1), CY(0) + 4, 0); /* (36, 78) */
  glVertex3i(CX(1) + 4, CY(0) + 4, 0);  /* (40, 78): glColor3b vertex */
  glColor3f(0.2f, 0.9f, 0.2f);
  glVertex3f(CX(1), CY(0) + 18, 0);
  glVertex3d(CX(1) + 10, CY(0) + 18, 0);
  glColor3d(0.9, 0.2, 0.9);
  glVertex3sv(sv);
  glVertex3dv(dv);
  glVertex3iv(ivv); /* incomplete: dropped */
  glEnd();
}

static void line_strip(void) { /* P3, cell (2, 0): origin (68, 74) */
  glColor4ub(255, 255, 255, 255);
  glBegin(GL_LINE_STRIP);
  glVertex4s(CX(2), CY(0), 0, 1);
  glVertex4f(2.0f * (CX(2) + 2), 2.0f * (CY(0) + 6), 0, 2); /* (140, 160, 0, 2) */
  glVertex4i(CX(2) + 20, CY(0) + 2, 0, 1);
  glVertex4d(CX(2) + 24, CY(0) + 18, 0, 1);
  glEnd();
}

static void line_loop(void) { /* P4, cell (3, 0): origin (100, 74) */
  const GLfloat a[4] = {CX(3), CY(0), 0, 1};
  const GLshort b[4] = {CX(3) + 24, CY(0), 0, 1};
  const GLint c[4] = {CX(3) + 24, CY(0) + 18, 0, 1};
  const GLdouble d[4] = {CX(3), CY(0) + 18, 0, 1};
  glColor3ub(255, 255, 0);
  glBegin(GL_LINE_LOOP);
  glVertex4fv(a);
  glVertex4sv(b);
  glVertex4iv(c);
  glVertex4dv(d);
  glEnd();
}

static void triangles(void) { /* P5, cell (0, 1): origin (4, 50) */
  const GLboolean no = GL_FALSE;
  glBegin(GL_TRIANGLES);
  glColor4ub(255, 0, 0, 255);
  glEdgeFlag(GL_TRUE);
  glVertex2i(CX(0), CY(1));
  glColor4b(0, 127, 0, 127);
  glEdgeFlagv(&no);
  glVertex2i(CX(0) + 10, CY(1));
  glColor4s(0, 0, 32767, 32767);
  glEdgeFlag(GL_TRUE);
  glVertex2i(CX(0), CY(1) + 18);
  glColor4us(65535, 65535, 0, 65535);
  glVertex2i(CX(0) + 14, CY(1) + 18);
  glColor4i(0, INT_MAX, INT_MAX, INT_MAX);
  glEdgeFlag(GL_FALSE);
  glVertex2i(CX(0) + 12, CY(1) + 2);
  glColor4ui(UINT_MAX, 0, UINT_MAX, UINT_MAX);
  glEdgeFlag(GL_TRUE);
  glVertex2i(CX(0) + 24, CY(1) + 16);
  glEnd();
}

static void triangle_strip(void) { /* P6, cell (1, 1): origin (36, 50) */
  const GLfloat c1[4] = {0.3f, 0.6f, 1.0f, 1.0f};
  const GLubyte c2[4] = {255, 160, 40, 255};
  const GLdouble c3[4] = {0.5, 1.0, 0.5, 1.0};
  const GLbyte c4[3] = {127, 0, 64};
  glBegin(GL_TRIANGLE_STRIP);
  glColor4d(1.0, 0.4, 0.4, 1.0);
  glVertex2f(CX(1), CY(1));
  glColor4fv(c1);
  glVertex2f(CX(1), CY(1) + 18);
  glColor4ubv(c2);
  glVertex2f(CX(1) + 12, CY(1) + 2);
  glColor4dv(c3);
  glVertex2f(CX(1) + 12, CY(1) + 20);
  glColor3bv(c4);
  glVertex2f(CX(1) + 24, CY(1) + 4);
  glEnd();
}

static void triangle_fan(void) { /* P7, cell (2, 1): origin (68, 50) */
  const float cx = CX(2) + 12, cy = CY(1) + 10;
  const GLushort us[3] = {65535, 32768, 0};
  const GLuint ui[3] = {0, UINT_MAX, UINT_MAX / 2};
  const GLshort ss[3] = {16383, 16383, 32767};
  const GLint is[3] = {INT_MAX, INT_MAX / 2, 0};
  const GLdouble ds[3] = {0.7, 0.2, 0.2};
  glBegin(GL_TRIANGLE_FAN);
  glColor3f(1, 1, 1);
  glVertex2f(cx, cy);
  glColor3usv(us);
  glVertex2f(cx + 11, cy);
  glColor3uiv(ui);
  glVertex2f(cx + 6, cy + 9);
  glColor3sv(ss);
  glVertex2f(cx - 6, cy + 9);
  glColor3iv(is);
  glVertex2f(cx - 11, cy);
  glColor3dv(ds);
  glVertex2f(cx - 6, cy - 9);
  glEnd();
}

static void quads(void) { /* P8, cell (3, 1): origin (100, 50) */
  const GLfloat fc[3] = {0.1f, 0.5f, 0.9f};
  const GLushort us[4] = {0, 40000, 65535, 65535};
  const GLuint ui[4] = {UINT_MAX, UINT_MAX / 4, 0, UINT_MAX};
  const GLshort ss[4] = {32767, 32767, 0, 32767};
  const GLint is[4] = {0, INT_MAX / 2, INT_MAX, INT_MAX};
  const GLbyte bs[4] = {127, 64, 0, 127};
  glBegin(GL_QUADS);
  glColor3fv(fc);
  glVertex2s(CX(3), CY(1));
  glVertex2s(CX(3) + 10, CY(1));
  glVertex2s(CX(3) + 10, CY(1) + 8);
  glVertex2s(CX(3), CY(1) + 8);
  glColor4usv(us);
  glVertex2d(CX(3) + 12, CY(1) + 10);
  glColor4uiv(ui);
  glVertex2d(CX(3) + 24, CY(1) + 10);
  glColor4sv(ss);
  glVertex2d(CX(3) + 24, CY(1) + 20);
  glColor4iv(is);
  glVertex2d(CX(3) + 12, CY(1) + 20);
  glColor4bv(bs); /* current colour only: no vertex follows in this block */
  glEnd();
}

static void quad_strip(void) { /* P9, cell (0, 2): origin (4, 26) */
  glBegin(GL_QUAD_STRIP);
  for (int i = 0; i < 3; ++i) {
    glColor3ub((GLubyte)(80 * i + 60), 200, (GLubyte)(220 - 80 * i));
    glVertex3f(CX(0) + 12.0f * i, CY(2), 0);
    glVertex3f(CX(0) + 12.0f * i, CY(2) + 18 - 4.0f * i, 0);
  }
  glEnd();
}

static void polygon(void) { /* P10, cell (1, 2): origin (36, 26) */
  glBegin(GL_POLYGON);
  glColor3ub(255, 100, 100);
  glVertex2f(CX(1) + 12, CY(2));
  glColor3ub(100, 255, 100);
  glVertex2f(CX(1) + 24, CY(2) + 8);
  glColor3ub(100, 100, 255);
  glVertex2f(CX(1) + 18, CY(2) + 20);
  glColor3ub(255, 255, 100);
  glVertex2f(CX(1) + 6, CY(2) + 20);
  glColor3ub(100, 255, 255);
  glVertex2f(CX(1), CY(2) + 8);
  glEnd();
}

static void rects(void) { /* P11, cell (2, 2): origin (68, 26) */
  const GLdouble a[2] = {CX(2) + 14, CY(2) + 11}, b[2] = {CX(2) + 24, CY(2) + 20};
  glColor3f(0.9f, 0.5f, 0.1f);
  glRecti(CX(2), CY(2), CX(2) + 10, CY(2) + 9);
  glColor3f(0.1f, 0.9f, 0.5f);
  glRects(CX(2) + 14, CY(2), CX(2) + 24, CY(2) + 9);
  glColor3f(0.5f, 0.1f, 0.9f);
  glRectf(CX(2), CY(2) + 11, CX(2) + 10, CY(2) + 20);
  glColor3f(0.9f, 0.9f, 0.9f);
  glRectdv(a, b);
}

static void array_elements(void) { /* P12, cell (3, 2): origin (100, 26) */
  static const GLfloat v[7][2] = {
      {CX(3), CY(2) + 2}, {CX(3) + 10, CY(2) + 2}, {CX(3) + 5, CY(2) + 18},                    /* tri */
      {CX(3) + 12, CY(2)}, {CX(3) + 12, CY(2) + 20}, {CX(3) + 24, CY(2)}, {CX(3) + 24, CY(2) + 20}, /* strip */
  };
  static const GLubyte c[7][4] = {
      {255, 0, 255, 255}, {255, 255, 0, 255}, {0, 255, 255, 255},
      {255, 0, 0, 255},   {0, 255, 0, 255},   {0, 0, 255, 255}, {255, 255, 255, 255},
  };
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, c);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glBegin(GL_TRIANGLES);
  for (int i = 0; i < 3; ++i) glArrayElement(i);
  glEnd();
  glBegin(GL_TRIANGLE_STRIP);
  for (int i = 3; i < 7; ++i) glArrayElement(i);
  glEnd();
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

static void lit_quads(void) { /* P13, cells (0, 3) and (1, 3): origin (4, 2) and (36, 2) */
  const GLbyte nb[3] = {40, 40, 100};
  const GLfloat nf[3] = {-0.3f, 0.3f, 1.0f};
  const GLdouble nd[3] = {0.0, -0.5, 1.0};
  const GLshort ns[3] = {-8000, -8000, 20000};
  const GLint ni[3] = {INT_MAX / 3, 0, INT_MAX / 2};
  glBegin(GL_QUADS);
  glNormal3b(0, 0, 127);
  glVertex2f(CX(0), CY(3)); /* (4, 2) */
  glNormal3s(8000, 0, 30000);
  glVertex2f(CX(0) + 24, CY(3));
  glNormal3i(INT_MAX / 4, INT_MAX / 4, INT_MAX / 2);
  glVertex2f(CX(0) + 24, CY(3) + 20);
  glNormal3f(-0.5f, 0.5f, 1.0f);
  glVertex2f(CX(0), CY(3) + 20);
  glNormal3d(0.5, -0.5, 1.0);
  glVertex2f(CX(1), CY(3));
  glNormal3bv(nb);
  glVertex2f(CX(1) + 24, CY(3));
  glNormal3fv(nf);
  glVertex2f(CX(1) + 24, CY(3) + 20);
  glNormal3dv(nd);
  glVertex2f(CX(1), CY(3) + 20);
  glNormal3sv(ns); /* current normal only */
  glNormal3iv(ni);
  glEnd();
}

static void lit_textured(void) { /* P14, cells (2, 3) and (3, 3): origin (68, 2) and (100, 2) */
  const GLfloat tf[2] = {0.5f, 0.5f};
  const GLdouble td[3] = {0.1, 0.2, 0.3};
  const GLshort ts[4] = {1, 0, 1, 1};
  const GLint ti[1] = {3};
  const GLfloat mt[3] = {0.25f, 0.5f, 0.75f};
  const GLdouble mtd[4] = {1, 2, 3, 4};
  const GLfloat sf[3] = {0.0f, 0.5f, 1.0f};
  const GLubyte sub[3] = {0, 255, 0};
  const GLdouble sd[3] = {0.2, 0.4, 0.6};
  glNormal3f(0, 0, 1);
  glBegin(GL_TRIANGLES);
  glColor3f(0.9f, 0.8f, 0.1f);
  glTexCoord2f(0.25f, 0.75f);
  glMultiTexCoord2f(GL_TEXTURE1, 0.5f, 0.125f);
  glSecondaryColor3ub(255, 0, 0);
  glVertex2f(CX(2), CY(3)); /* (68, 2) */
  glTexCoord1f(1.0f);
  glMultiTexCoord1d(GL_TEXTURE1, 0.5);
  glSecondaryColor3f(0.0f, 1.0f, 0.0f);
  glVertex2f(CX(2) + 24, CY(3));
  glTexCoord3d(0.5, 0.5, 0.5);
  glMultiTexCoord3fv(GL_TEXTURE1, mt);
  glSecondaryColor3fv(sf);
  glVertex2f(CX(2) + 12, CY(3) + 20);
  glColor3f(0.2f, 0.6f, 0.9f);
  glTexCoord4s(1, 1, 0, 1);
  glMultiTexCoord4dv(GL_TEXTURE2, mtd);
  glSecondaryColor3ubv(sub);
  glVertex2f(CX(3), CY(3) + 20);
  glTexCoord2fv(tf);
  glTexCoord3dv(td);
  glMultiTexCoord2i(GL_TEXTURE1, 1, 2);
  glSecondaryColor3dv(sd);
  glVertex2f(CX(3) + 24, CY(3) + 20);
  glTexCoord4sv(ts);
  glTexCoord1iv(ti);
  glMultiTexCoord4f(GL_TEXTURE3, 0, 0, 0, 1);
  glSecondaryColor3s(32767, 0, 0);
  glVertex2f(CX(3) + 12, CY(3));
  glEnd();
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.1f, 0.1f, 0.15f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  app_check("setup");

  points();
  lines();
  line_strip();
  line_loop();
  app_check("points-lines");
  triangles();
  triangle_strip();
  triangle_fan();
  quads();
  quad_strip();
  polygon();
  app_check("triangles");
  rects();
  array_elements();
  app_check("rects-arrays");

  {
    const GLfloat light_pos[4] = {0.3f, 0.5f, 1.0f, 0.0f};
    const GLfloat diffuse[4] = {0.9f, 0.7f, 0.3f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
    lit_quads();
    lit_textured();
    glDisable(GL_NORMALIZE);
    glDisable(GL_LIGHT0);
    glDisable(GL_LIGHTING);
  }
  app_check("lit");

  app_finish_frame();
  app_check("end");
  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc;
}
