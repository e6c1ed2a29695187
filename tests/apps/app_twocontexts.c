/* app_twocontexts: two OSMesa contexts sharing display lists, drawing
 * interleaved on one thread.
 *
 * ctx1 = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL), created first
 * (Stream context 1); ctx2 = OSMesaCreateContextExt(..., ctx1), created
 * second (Stream context 2), sharing ctx1's lists. Each has its own 128x96
 * buffer, glOrtho(0, 128, 0, 96, -100, 100) and identity modelview.
 *
 * Order of calls:
 *   1. ctx1 current: compile list L (GL_COMPILE): glColor3ub(255, 200, 0),
 *      GL_TRIANGLE_STRIP of 4 vertices (70,10) (70,40) (110,10) (110,40)
 *      = 2 triangles; then draw in immediate mode a GL_TRIANGLES of 3
 *      vertices (10,10) (50,10) (30,40), colour glColor3ub(0, 200, 255).
 *      No glFinish yet: ctx1's frame stays open.
 *   2. ctx2 current: glCallList(L) under glTranslatef(0, 40, 0), then an
 *      immediate GL_LINES of 4 vertices (10,80) (118,80) (10,86) (118,86)
 *      = 2 segments; glFinish. This ends ctx2's frame only.
 *   3. ctx1 current again: glCallList(L) (no translation); glFinish.
 *
 * Frames, in the order they end:
 *   frame  context  points segs tris verts  sources
 *   0      2        -      2    2    8      display_list (L: 2 tris, 4 verts,
 *                                           modelview T(0,40)), immediate (lines)
 *   1      1        -      -    3    7      immediate (1 tri, 3 verts),
 *                                           display_list (L: 2 tris, 4 verts)
 * The immediate triangle drawn in ctx1 before the switch belongs to ctx1's
 * frame (frame 1), not to ctx2's. argv[1] gets ctx1's image.
 * Concrete values: frame 1's immediate triangle starts at (10, 10, 0, 1)
 * with colour (0, 200/255, 1, 1); L's first vertex is (70, 10, 0, 1) with
 * colour (1, 200/255, 0, 1) in both frames.
 * Checkpoints: "ctx1-first", "ctx2", "ctx1-second"; all 0x0000.
 */
#include "common.h"

#include <stdio.h>

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext a, b;
  app_create(&a, APP_W, APP_H, NULL);
  app_create(&b, APP_W, APP_H, a.ctx); /* leaves ctx2 current */

  /* 1. ctx1: compile L, draw a triangle, leave the frame open. */
  app_make_current(&a);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.1f, 0.1f, 0.3f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  glColor3ub(255, 200, 0);
  glBegin(GL_TRIANGLE_STRIP);
  glVertex2f(70, 10);
  glVertex2f(70, 40);
  glVertex2f(110, 10);
  glVertex2f(110, 40);
  glEnd();
  glEndList();
  glColor3ub(0, 200, 255);
  glBegin(GL_TRIANGLES);
  glVertex2f(10, 10);
  glVertex2f(50, 10);
  glVertex2f(30, 40);
  glEnd();
  app_check("ctx1-first");

  /* 2. ctx2: the shared list, some lines, end the frame. */
  app_make_current(&b);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.3f, 0.1f, 0.1f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glPushMatrix();
  glTranslatef(0, 40, 0);
  glCallList(list);
  glPopMatrix();
  glColor3ub(255, 255, 255);
  glBegin(GL_LINES);
  glVertex2f(10, 80);
  glVertex2f(118, 80);
  glVertex2f(10, 86);
  glVertex2f(118, 86);
  glEnd();
  app_check("ctx2");
  app_finish_frame();

  /* 3. ctx1 again: the list, end the frame. */
  app_make_current(&a);
  glCallList(list);
  app_check("ctx1-second");
  app_finish_frame();

  int rc = app_write_buffer(&a, out);
  app_destroy(&b);
  app_destroy(&a);
  return rc;
}
