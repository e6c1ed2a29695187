/* app_arrays: client-side vertex arrays of every type and stride, drawn with
 * glDrawArrays, glDrawElements (ubyte, ushort, uint indices),
 * glDrawRangeElements, glMultiDrawArrays, glMultiDrawElements, inside
 * glLockArraysEXT/glUnlockArraysEXT, with glClientActiveTexture for two
 * texture units and glEnableClientState/glDisableClientState.
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview identity.
 * Parts draw in the cells of a 4x4 grid (cell (c, r) has its origin at
 * (32c + 4, 74 - 24r)); array entries that no draw references ("sentinels")
 * sit at x <= -500, so no recorded vertex may have x < -100.
 *
 * ONE frame (glFinish); every part is source "client_array".
 *   part                                              points segs tris verts
 *   A1  V float3 tight, C ubyte4: DrawArrays TRIANGLES 0,6     -    -    2    6
 *   A2  V short2 stride 8, C float3: DrawArrays
 *       TRIANGLE_STRIP first 1 count 4 (entry 0 sentinel)      -    -    2    4
 *   A3  lit, V int2, N byte3: DrawElements TRIANGLES
 *       6 ubyte indices {0,1,2, 2,1,3}                         -    -    2    4
 *   A4  lit, V double3 + N float3 interleaved (stride 32):
 *       DrawElements TRIANGLE_FAN 5 ushort {4,0,1,2,3}         -    -    3    5
 *   A5  V float2, C float4: DrawElements LINES 6 uint
 *       {0,1, 1,2, 2,3}                                        -    3    -    4
 *   A6  DrawRangeElements TRIANGLES start 2 end 5, 6 ushort
 *       {2,3,4, 4,3,5} (entries 0, 1 sentinels)                -    -    2    4
 *   A7  MultiDrawArrays LINE_STRIP first {0,4} count {3,3}
 *       (entry 3 sentinel)                                     -    4    -    6
 *   A8  MultiDrawElements TRIANGLES counts {3,6} ubyte
 *       {0,1,2} {3,4,5, 5,4,6} (disjoint index sets)           -    -    3    7
 *   A9  T0 float2 (unit 0) + T1 double4 (unit 1 via
 *       glClientActiveTexture), C ubyte3: DrawArrays POINTS 4  4    -    -    4
 *   A10 LockArraysEXT(0, 8): DrawArrays QUADS 0,8             -    -    4    8
 *       DrawElements LINE_LOOP 4 ushort {0,1,2,3}, Unlock      -    4    -    4
 *   A11 colour array enabled then disabled again: V float2
 *       DrawArrays TRIANGLE_FAN 0,4                            -    -    2    4
 *   ---------------------------------------------------------------------
 *   frame 0 total                                              4   11   20   60
 *
 * Lighting (GL_LIGHT0) is on for A3 and A4 only.
 * Concrete values:
 *   - A1 first vertex (4, 74, 0, 1), colour ubyte (255, 0, 0, 255) = (1, 0, 0, 1)
 *   - A2 first vertex drawn is entry 1: (36, 74, 0, 1), colour (0.25, 0.5, 0.75, 1)
 *   - A3 vertex (68, 74, 0, 1) has normal byte (0, 0, 127) = (1/255, 1/255, 1)
 *   - A4 vertex (112, 84, 0, 1) (double) has normal (0, 0, 1)
 *   - A9 vertex (8, 36, 0, 1): texcoord unit 0 (0.25, 0.5, 0, 1),
 *     unit 1 (1, 2, 3, 4)
 * Checkpoints: "setup", "typed", "elements", "multi", "locked", "end"; all 0x0000.
 */
#define GL_GLEXT_PROTOTYPES
#include "common.h"

#include <GL/glext.h>
#include <stddef.h>
#include <stdio.h>

#define CX(c) ((c) * 32 + 4)
#define CY(r) ((3 - (r)) * 24 + 2)

static void a1(void) {
  static const GLfloat v[6][3] = {
      {CX(0), CY(0), 0},      {CX(0) + 11, CY(0), 0},      {CX(0), CY(0) + 20, 0},
      {CX(0) + 24, CY(0), 0}, {CX(0) + 24, CY(0) + 20, 0}, {CX(0) + 13, CY(0) + 20, 0},
  };
  static const GLubyte c[6][4] = {
      {255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255},
      {255, 255, 0, 255}, {0, 255, 255, 255}, {255, 0, 255, 255},
  };
  glVertexPointer(3, GL_FLOAT, 0, v);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, c);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glDrawArrays(GL_TRIANGLES, 0, 6);
}

static void a2(void) {
  struct V { GLshort x, y, pad[2]; };
  static const struct V v[5] = {
      {-500, -500, {0, 0}}, /* sentinel: first = 1 skips it */
      {CX(1), CY(0), {0, 0}},      {CX(1), CY(0) + 20, {0, 0}},
      {CX(1) + 24, CY(0), {0, 0}}, {CX(1) + 24, CY(0) + 20, {0, 0}},
  };
  static const GLfloat c[5][3] = {
      {1, 1, 1}, {0.25f, 0.5f, 0.75f}, {1.0f, 0.5f, 0.0f}, {0.0f, 1.0f, 0.5f}, {0.5f, 0.0f, 1.0f},
  };
  glVertexPointer(2, GL_SHORT, sizeof(struct V), v);
  glColorPointer(3, GL_FLOAT, 0, c);
  glDrawArrays(GL_TRIANGLE_STRIP, 1, 4);
  glDisableClientState(GL_COLOR_ARRAY);
}

static void a3(void) {
  static const GLint v[4][2] = {
      {CX(2), CY(0)}, {CX(2) + 24, CY(0)}, {CX(2), CY(0) + 20}, {CX(2) + 24, CY(0) + 20},
  };
  static const GLbyte n[4][3] = {{0, 0, 127}, {60, 0, 100}, {0, 60, 100}, {60, 60, 100}};
  static const GLubyte idx[6] = {0, 1, 2, 2, 1, 3};
  glVertexPointer(2, GL_INT, 0, v);
  glNormalPointer(GL_BYTE, 0, n);
  glEnableClientState(GL_NORMAL_ARRAY);
  glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_BYTE, idx);
}

static void a4(void) {
  struct V { GLdouble p[3]; GLfloat n[3]; GLfloat pad; };
  static const struct V v[5] = {
      {{CX(3), CY(0) + 10, 0}, {-0.6f, 0.0f, 0.8f}, 0},
      {{CX(3) + 12, CY(0), 0}, {0.0f, -0.6f, 0.8f}, 0},
      {{CX(3) + 24, CY(0) + 10, 0}, {0.6f, 0.0f, 0.8f}, 0},
      {{CX(3) + 12, CY(0) + 20, 0}, {0.0f, 0.6f, 0.8f}, 0},
      {{CX(3) + 12, CY(0) + 10, 0}, {0.0f, 0.0f, 1.0f}, 0}, /* fan centre (112, 84) */
  };
  static const GLushort idx[5] = {4, 0, 1, 2, 3};
  glVertexPointer(3, GL_DOUBLE, sizeof(struct V), &v[0].p[0]);
  glNormalPointer(GL_FLOAT, sizeof(struct V), &v[0].n[0]);
  glDrawElements(GL_TRIANGLE_FAN, 5, GL_UNSIGNED_SHORT, idx);
  glDisableClientState(GL_NORMAL_ARRAY);
}

static void a5(void) {
  static const GLfloat v[4][2] = {
      {CX(0), CY(1)}, {CX(0) + 24, CY(1) + 4}, {CX(0), CY(1) + 12}, {CX(0) + 24, CY(1) + 20},
  };
  static const GLfloat c[4][4] = {{1, 1, 1, 1}, {1, 0.5f, 0, 1}, {0, 1, 0.5f, 1}, {0.5f, 0.5f, 1, 1}};
  static const GLuint idx[6] = {0, 1, 1, 2, 2, 3};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_FLOAT, 0, c);
  glEnableClientState(GL_COLOR_ARRAY);
  glDrawElements(GL_LINES, 6, GL_UNSIGNED_INT, idx);
}

static void a6(void) {
  static const GLfloat v[6][2] = {
      {-600, -600}, {-601, -600}, /* sentinels */
      {CX(1), CY(1)}, {CX(1) + 24, CY(1)}, {CX(1), CY(1) + 20}, {CX(1) + 24, CY(1) + 20},
  };
  static const GLfloat c[6][4] = {{1, 1, 1, 1}, {1, 1, 1, 1}, {1, 0.3f, 0.3f, 1},
                                  {0.3f, 1, 0.3f, 1}, {0.3f, 0.3f, 1, 1}, {1, 1, 0.3f, 1}};
  static const GLushort idx[6] = {2, 3, 4, 4, 3, 5};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_FLOAT, 0, c);
  glDrawRangeElements(GL_TRIANGLES, 2, 5, 6, GL_UNSIGNED_SHORT, idx);
}

static void a7(void) {
  static const GLfloat v[7][2] = {
      {CX(2), CY(1)}, {CX(2) + 12, CY(1) + 8}, {CX(2) + 24, CY(1)},
      {-700, -700}, /* sentinel */
      {CX(2), CY(1) + 12}, {CX(2) + 12, CY(1) + 20}, {CX(2) + 24, CY(1) + 12},
  };
  static const GLfloat c[7][4] = {{1, 0, 0, 1}, {1, 1, 0, 1}, {0, 1, 0, 1}, {1, 1, 1, 1},
                                  {0, 1, 1, 1}, {0, 0, 1, 1}, {1, 0, 1, 1}};
  static const GLint first[2] = {0, 4};
  static const GLsizei count[2] = {3, 3};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_FLOAT, 0, c);
  glMultiDrawArrays(GL_LINE_STRIP, first, count, 2);
}

static void a8(void) {
  static const GLfloat v[7][2] = {
      {CX(3), CY(1)}, {CX(3) + 10, CY(1)}, {CX(3) + 5, CY(1) + 20},
      {CX(3) + 12, CY(1)}, {CX(3) + 24, CY(1)}, {CX(3) + 12, CY(1) + 20}, {CX(3) + 24, CY(1) + 20},
  };
  static const GLfloat c[7][4] = {{1, 0.5f, 0, 1}, {1, 0.5f, 0, 1}, {1, 1, 0, 1}, {0, 0.5f, 1, 1},
                                  {0, 0.5f, 1, 1}, {0, 1, 1, 1},    {1, 1, 1, 1}};
  static const GLubyte i0[3] = {0, 1, 2};
  static const GLubyte i1[6] = {3, 4, 5, 5, 4, 6};
  const GLvoid* const ptrs[2] = {i0, i1};
  static const GLsizei counts[2] = {3, 6};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_FLOAT, 0, c);
  glMultiDrawElements(GL_TRIANGLES, counts, GL_UNSIGNED_BYTE, ptrs, 2);
  glDisableClientState(GL_COLOR_ARRAY);
}

static void a9(void) {
  static const GLfloat v[4][2] = {{CX(0) + 4, CY(2) + 10}, {CX(0) + 9, CY(2) + 10},
                                  {CX(0) + 14, CY(2) + 10}, {CX(0) + 19, CY(2) + 10}};
  static const GLfloat t0[4][2] = {{0.25f, 0.5f}, {0.5f, 0.5f}, {0.75f, 0.5f}, {1.0f, 0.5f}};
  static const GLdouble t1[4][4] = {{1, 2, 3, 4}, {5, 6, 7, 8}, {9, 10, 11, 12}, {13, 14, 15, 16}};
  static const GLubyte c[4][3] = {{255, 255, 255}, {255, 128, 0}, {0, 255, 128}, {128, 0, 255}};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(3, GL_UNSIGNED_BYTE, 0, c);
  glEnableClientState(GL_COLOR_ARRAY);
  glClientActiveTexture(GL_TEXTURE0);
  glTexCoordPointer(2, GL_FLOAT, 0, t0);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glClientActiveTexture(GL_TEXTURE1);
  glTexCoordPointer(4, GL_DOUBLE, 0, t1);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glPointSize(3);
  glDrawArrays(GL_POINTS, 0, 4);
  glPointSize(1);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glClientActiveTexture(GL_TEXTURE0);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
}

static void a10(void) {
  static const GLfloat v[8][2] = {
      {CX(1), CY(2)},      {CX(1) + 24, CY(2)},      {CX(1) + 24, CY(2) + 20},      {CX(1), CY(2) + 20},
      {CX(2) + 2, CY(2) + 2}, {CX(2) + 22, CY(2) + 2}, {CX(2) + 22, CY(2) + 18}, {CX(2) + 2, CY(2) + 18},
  };
  static const GLubyte c[8][4] = {
      {200, 60, 60, 255}, {200, 60, 60, 255}, {240, 120, 60, 255}, {240, 120, 60, 255},
      {60, 60, 200, 255}, {60, 120, 240, 255}, {60, 200, 240, 255}, {60, 60, 200, 255},
  };
  static const GLushort outline[4] = {0, 1, 2, 3};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, c);
  glEnableClientState(GL_COLOR_ARRAY);
  glLockArraysEXT(0, 8);
  glDrawArrays(GL_QUADS, 0, 8);
  glDisableClientState(GL_COLOR_ARRAY);
  glColor3f(1, 1, 1);
  glDrawElements(GL_LINE_LOOP, 4, GL_UNSIGNED_SHORT, outline);
  glUnlockArraysEXT();
}

static void a11(void) {
  static const GLfloat v[4][2] = {{CX(3), CY(2)}, {CX(3) + 24, CY(2)}, {CX(3) + 24, CY(2) + 20}, {CX(3), CY(2) + 20}};
  static const GLubyte c[4][4] = {{255, 0, 0, 255}, {255, 0, 0, 255}, {255, 0, 0, 255}, {255, 0, 0, 255}};
  glVertexPointer(2, GL_FLOAT, 0, v);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, c);
  glEnableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY); /* the fan takes the current colour */
  glColor3f(0.6f, 0.6f, 0.2f);
  glDrawArrays(GL_TRIANGLE_FAN, 0, 4);
  glDisableClientState(GL_VERTEX_ARRAY);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.1f, 0.12f, 0.1f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  {
    const GLfloat light_pos[4] = {0.2f, 0.3f, 1.0f, 0.0f};
    const GLfloat diffuse[4] = {0.4f, 0.7f, 1.0f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
  }
  app_check("setup");

  a1();
  a2();
  glEnable(GL_LIGHTING);
  a3();
  a4();
  glDisable(GL_LIGHTING);
  app_check("typed");
  a5();
  a6();
  app_check("elements");
  a7();
  a8();
  app_check("multi");
  a9();
  a10();
  app_check("locked");
  a11();

  app_finish_frame();
  app_check("end");
  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc;
}
