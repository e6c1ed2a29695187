/* app_lists: display lists. glGenLists, glNewList with GL_COMPILE and
 * GL_COMPILE_AND_EXECUTE, nested lists, lists holding matrix operations,
 * glEnable/glDisable and glMaterialfv, glCallLists with glListBase and many
 * index types, glDeleteLists, and a list recompiled between two frames.
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview starts
 * as the identity. GL_LIGHT0 is enabled at setup; lighting itself is only
 * switched on inside list B.
 *
 * Lists (base = glGenLists(6)); "T(x,y)" is the modelview translation
 * (column 3 of the matrix) in force when a list's geometry is drawn:
 *   A = base+0  v1 (frame 0): glColor3ub(255, 80, 80), GL_QUADS 4 vertices
 *               (0,0) (16,0) (16,16) (0,16)            -> 2 tris, 4 verts
 *               v2 (recompiled before frame 1): glColor3ub(80, 255, 80),
 *               GL_TRIANGLES (0,0) (16,0) (8,16)        -> 1 tri, 3 verts
 *   B = base+1  glPushMatrix, glTranslatef(20,0,0), glRotatef(90,0,0,1),
 *               glMaterialfv(FRONT_AND_BACK, DIFFUSE, 0.2 0.8 0.3 1),
 *               glEnable(GL_LIGHTING), glNormal3f(0,0,1), GL_TRIANGLES
 *               (0,0) (12,0) (6,12), glDisable(GL_LIGHTING), glPopMatrix
 *                                                        -> 1 lit tri, 3 verts
 *   C = base+2  glCallList(A), glPushMatrix, glTranslatef(0,20,0),
 *               glCallList(B), glPopMatrix, glColor3ub(255,255,0),
 *               GL_LINE_STRIP 3 vertices                -> A + B + 2 segs, 3 verts
 *   D = base+3  GL_COMPILE_AND_EXECUTE in frame 0: glColor3ub(80,160,255),
 *               GL_TRIANGLE_FAN 5 vertices              -> 3 tris, 5 verts
 *   E = base+4  glColor3ub(255,255,255), GL_POINTS 2 vertices,
 *               then glTranslatef(8,0,0) (no push: calls march right)
 *                                                        -> 2 points, 2 verts
 *   F = base+5  GL_TRIANGLES 3 vertices, called once in frame 0, then
 *               deleted with glDeleteLists; later calls draw nothing.
 *
 * Frame 0 (glFinish):                                 points segs tris verts  source
 *   border: GL_LINE_LOOP 4 vertices, immediate             -    4    -    4   immediate
 *   T(10,60): glCallList(A v1)                             -    -    2    4   display_list
 *   T(40,40): glCallList(C) = A v1 + B at T(60,60)
 *             (rotated 90 degrees) + strip                 -    2    3   10   display_list
 *   T(90,60): glNewList(D, GL_COMPILE_AND_EXECUTE)         -    -    3    5   display_list
 *   T(4,10):  glCallLists, glListBase(base), 10 calls of E
 *             (GL_UNSIGNED_BYTE x2, GL_SHORT, GL_INT,
 *             GL_2_BYTES, GL_FLOAT, GL_UNSIGNED_SHORT,
 *             GL_3_BYTES, GL_4_BYTES, GL_UNSIGNED_INT)    20    -    -   20   display_list
 *   T(92,14): glCallLists(2, GL_BYTE, {0, 1}) = A v1 and
 *             B (at T(112,14))                             -    -    3    7   display_list
 *   T(0,0):   glCallList(F), glDeleteLists(F), glCallList(F) -  -    1    3   display_list
 *   total                                                 20    6   12   53
 *
 * Frame 1 (glFinish), after A is recompiled:
 *   border (immediate)                                     -    4    -    4   immediate
 *   T(10,60): glCallList(A v2)                             -    -    1    3   display_list
 *   T(40,40): glCallList(C) = A v2 + B at T(60,60) + strip -    2    2    9   display_list
 *   T(90,60): glCallList(D)                                -    -    3    5   display_list
 *   T(4,10):  glCallLists(3, GL_UNSIGNED_BYTE, {4,4,4})    6    -    -    6   display_list
 *   glCallList(F) (deleted: nothing)                       -    -    -    -
 *   total                                                  6    6    6   27
 *
 * Every batch drawn by B has lighting on, material front diffuse
 * (0.2, 0.8, 0.3, 1) and a modelview rotated by 90 degrees about z
 * (m[0] = m[5] = 0, m[1] = 1, m[4] = -1); no other batch has lighting on.
 * Checkpoints: "setup", "compiled", "frame0", "recompiled", "frame1"; all 0x0000.
 */
#include "common.h"

#include <stdio.h>

static GLuint base;
#define LIST_A (base + 0)
#define LIST_B (base + 1)
#define LIST_C (base + 2)
#define LIST_D (base + 3)
#define LIST_E (base + 4)
#define LIST_F (base + 5)

static void compile_a(int version) {
  glNewList(LIST_A, GL_COMPILE);
  if (version == 1) {
    glColor3ub(255, 80, 80);
    glBegin(GL_QUADS);
    glVertex2f(0, 0);
    glVertex2f(16, 0);
    glVertex2f(16, 16);
    glVertex2f(0, 16);
    glEnd();
  } else {
    glColor3ub(80, 255, 80);
    glBegin(GL_TRIANGLES);
    glVertex2f(0, 0);
    glVertex2f(16, 0);
    glVertex2f(8, 16);
    glEnd();
  }
  glEndList();
}

static void compile_lists(void) {
  const GLfloat green[4] = {0.2f, 0.8f, 0.3f, 1.0f};
  compile_a(1);

  glNewList(LIST_B, GL_COMPILE);
  glPushMatrix();
  glTranslatef(20, 0, 0);
  glRotatef(90, 0, 0, 1);
  glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, green);
  glEnable(GL_LIGHTING);
  glNormal3f(0, 0, 1);
  glBegin(GL_TRIANGLES);
  glVertex2f(0, 0);
  glVertex2f(12, 0);
  glVertex2f(6, 12);
  glEnd();
  glDisable(GL_LIGHTING);
  glPopMatrix();
  glEndList();

  glNewList(LIST_C, GL_COMPILE);
  glCallList(LIST_A);
  glPushMatrix();
  glTranslatef(0, 20, 0);
  glCallList(LIST_B);
  glPopMatrix();
  glColor3ub(255, 255, 0);
  glBegin(GL_LINE_STRIP);
  glVertex2f(-4, 40);
  glVertex2f(10, 46);
  glVertex2f(24, 40);
  glEnd();
  glEndList();

  glNewList(LIST_E, GL_COMPILE);
  glColor3ub(255, 255, 255);
  glBegin(GL_POINTS);
  glVertex2f(0, 0);
  glVertex2f(0, 4);
  glEnd();
  glTranslatef(8, 0, 0);
  glEndList();

  glNewList(LIST_F, GL_COMPILE);
  glColor3ub(200, 120, 255);
  glBegin(GL_TRIANGLES);
  glVertex2f(60, 2);
  glVertex2f(76, 2);
  glVertex2f(68, 14);
  glEnd();
  glEndList();
}

static void border(void) {
  glColor3ub(120, 120, 140);
  glBegin(GL_LINE_LOOP);
  glVertex2f(1.5f, 1.5f);
  glVertex2f(126.5f, 1.5f);
  glVertex2f(126.5f, 94.5f);
  glVertex2f(1.5f, 94.5f);
  glEnd();
}

static void call_at(float x, float y, GLuint list) {
  glPushMatrix();
  glTranslatef(x, y, 0);
  glCallList(list);
  glPopMatrix();
}

static void fan_d(void) {
  glColor3ub(80, 160, 255);
  glBegin(GL_TRIANGLE_FAN);
  glVertex2f(0, 0);
  glVertex2f(14, 0);
  glVertex2f(10, 10);
  glVertex2f(0, 14);
  glVertex2f(-10, 10);
  glEnd();
}

static void frame0(void) {
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  border();
  call_at(10, 60, LIST_A);
  call_at(40, 40, LIST_C);

  glPushMatrix();
  glTranslatef(90, 60, 0);
  glNewList(LIST_D, GL_COMPILE_AND_EXECUTE);
  fan_d();
  glEndList();
  glPopMatrix();

  glPushMatrix();
  glTranslatef(4, 10, 0);
  glListBase(base);
  {
    const GLubyte ub[2] = {4, 4};
    const GLshort s[1] = {4};
    const GLint i[1] = {4};
    const GLubyte b2[2] = {0, 4};
    const GLfloat f[1] = {4.0f};
    const GLushort us[1] = {4};
    const GLubyte b3[3] = {0, 0, 4};
    const GLubyte b4[4] = {0, 0, 0, 4};
    const GLuint ui[1] = {4};
    glCallLists(2, GL_UNSIGNED_BYTE, ub);
    glCallLists(1, GL_SHORT, s);
    glCallLists(1, GL_INT, i);
    glCallLists(1, GL_2_BYTES, b2);
    glCallLists(1, GL_FLOAT, f);
    glCallLists(1, GL_UNSIGNED_SHORT, us);
    glCallLists(1, GL_3_BYTES, b3);
    glCallLists(1, GL_4_BYTES, b4);
    glCallLists(1, GL_UNSIGNED_INT, ui);
  }
  glPopMatrix();

  glPushMatrix();
  glTranslatef(92, 14, 0);
  {
    const GLbyte ab[2] = {0, 1};
    glCallLists(2, GL_BYTE, ab);
  }
  glPopMatrix();
  glListBase(0);

  glCallList(LIST_F);
  glDeleteLists(LIST_F, 1);
  glCallList(LIST_F);
}

static void frame1(void) {
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  border();
  call_at(10, 60, LIST_A);
  call_at(40, 40, LIST_C);
  call_at(90, 60, LIST_D);
  glPushMatrix();
  glTranslatef(4, 10, 0);
  glListBase(base);
  {
    const GLubyte ub[3] = {4, 4, 4};
    glCallLists(3, GL_UNSIGNED_BYTE, ub);
  }
  glListBase(0);
  glPopMatrix();
  glCallList(LIST_F);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.08f, 0.08f, 0.1f, 1.0f);
  glPointSize(2);
  {
    const GLfloat light_pos[4] = {0.0f, 0.0f, 1.0f, 0.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glEnable(GL_LIGHT0);
  }
  base = glGenLists(6);
  app_check("setup");
  compile_lists();
  app_check("compiled");

  frame0();
  app_check("frame0");
  app_finish_frame();

  compile_a(2);
  app_check("recompiled");

  frame1();
  app_check("frame1");
  app_finish_frame();

  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc;
}
