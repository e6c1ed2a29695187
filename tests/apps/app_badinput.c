/* app_badinput: sends invalid GL input, checks the errors GL reports, then
 * checks that GL still works by drawing one valid triangle.
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview identity.
 * Nothing the bad calls send is drawn: no bad call reads client memory
 * beyond what it was given (Mesa does not bounds-check client arrays).
 *
 * The bad calls, in order, with the error printed after each (Mesa keeps
 * only the first error until glGetError reads it):
 *   begin-bad-mode      glBegin(0x1234)                       0x0500
 *   end-after-bad-begin 3 x glVertex2f, glEnd()               0x0502
 *   enable-bad          glEnable(0xFFFF)                      0x0500
 *   drawarrays-negative glDrawArrays(GL_TRIANGLES, 0, -3)     0x0501
 *   drawarrays-bad-mode glDrawArrays(0x1234, 0, 3)            0x0500
 *   end-without-begin   glEnd()                               0x0502
 *   vertexpointer-size7 glVertexPointer(7, GL_FLOAT, 0, v)    0x0501
 *   drawelements-bad-type glDrawElements(GL_TRIANGLES, 3, GL_FLOAT, idx)
 *                                                             0x0500
 *   drawrange-end-before-start glDrawRangeElements(GL_TRIANGLES, 2, 1, 3,
 *                       GL_UNSIGNED_BYTE, idx)                0x0501
 *   multidraw-negative  glMultiDrawArrays(GL_TRIANGLES, f, c, -1)
 *                                                             0x0501
 *   calllist-undefined  glCallList(999) (not an error)        0x0000
 *   calllists-bad-type  glCallLists(1, 0x1234, ...)           0x0500
 *   newlist-zero        glNewList(0, GL_COMPILE)              0x0501
 *   push-overflow       (max depth + 8) x (glPushMatrix,
 *                       glTranslatef(1, 0, 0))                0x0503
 *   pop-back            (max depth - 1) x glPopMatrix: back at depth 1,
 *                       the identity on top (a modelview stack without
 *                       a depth limit would be left at T(9, 0, 0) here
 *                       and at T(8, 0, 0) after the next pop)
 *                                                             0x0000
 *   pop-underflow       glPopMatrix() on the depth-1 stack    0x0504
 *   matrixmode-bad      glMatrixMode(0x1234)                  0x0500
 * The valid client arrays set up for the draw calls above are a 3-vertex
 * float2 array (the triangle (8,8) (40,8) (24,40)); GL_VERTEX_ARRAY is
 * disabled again before the valid triangle.
 *
 * ONE frame (glFinish):
 *   glBegin(GL_TRIANGLES), glColor3f(0, 1, 0), glVertex2f (44, 20)
 *   (84, 20) (64, 76), glEnd   -> 1 triangle, 3 vertices, source immediate,
 *   modelview = identity (translation 0), colour (0, 1, 0, 1)
 *   frame 0 total: 0 points, 0 segments, 1 triangle, 3 vertices
 * Checkpoints after the triangle: "valid-triangle" 0x0000, then
 * glEnable(0xFFFF) leaves GL_INVALID_ENUM pending while glFinish ends the
 * frame (what the layer does there, reading the frame's image under
 * `restyle capture --with-image` among it, must leave it): "end" 0x0500.
 */
#define GL_GLEXT_PROTOTYPES
#include "common.h"

#include <GL/glext.h>
#include <stdio.h>

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.2f, 0.05f, 0.05f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  app_check("setup");

  static const GLfloat v[3][2] = {{8, 8}, {40, 8}, {24, 40}};
  static const GLubyte idx[3] = {0, 1, 2};
  static const GLfloat fidx[3] = {0, 1, 2};
  static const GLint first[1] = {0};
  static const GLsizei count[1] = {3};

  glBegin(0x1234);
  app_check("begin-bad-mode");
  glVertex2f(8, 8);
  glVertex2f(40, 8);
  glVertex2f(24, 40);
  glEnd();
  app_check("end-after-bad-begin");

  glEnable(0xFFFF);
  app_check("enable-bad");

  glVertexPointer(2, GL_FLOAT, 0, v);
  glEnableClientState(GL_VERTEX_ARRAY);
  glDrawArrays(GL_TRIANGLES, 0, -3);
  app_check("drawarrays-negative");
  glDrawArrays(0x1234, 0, 3);
  app_check("drawarrays-bad-mode");

  glEnd();
  app_check("end-without-begin");

  glVertexPointer(7, GL_FLOAT, 0, v);
  app_check("vertexpointer-size7");

  glDrawElements(GL_TRIANGLES, 3, GL_FLOAT, fidx);
  app_check("drawelements-bad-type");
  glDrawRangeElements(GL_TRIANGLES, 2, 1, 3, GL_UNSIGNED_BYTE, idx);
  app_check("drawrange-end-before-start");
  glMultiDrawArrays(GL_TRIANGLES, first, count, -1);
  app_check("multidraw-negative");
  glDisableClientState(GL_VERTEX_ARRAY);

  glCallList(999);
  app_check("calllist-undefined");
  {
    const GLuint lists[1] = {999};
    glCallLists(1, 0x1234, lists);
  }
  app_check("calllists-bad-type");
  glNewList(0, GL_COMPILE);
  app_check("newlist-zero");

  {
    GLint depth = 0;
    glGetIntegerv(GL_MAX_MODELVIEW_STACK_DEPTH, &depth);
    for (GLint i = 0; i < depth + 8; ++i) {
      glPushMatrix();
      glTranslatef(1, 0, 0);
    }
    app_check("push-overflow");
    for (GLint i = 0; i < depth - 1; ++i) glPopMatrix();
    app_check("pop-back");
    glPopMatrix();
    app_check("pop-underflow");
  }
  glMatrixMode(0x1234);
  app_check("matrixmode-bad");

  glBegin(GL_TRIANGLES);
  glColor3f(0, 1, 0);
  glVertex2f(44, 20);
  glVertex2f(84, 20);
  glVertex2f(64, 76);
  glEnd();
  app_check("valid-triangle");

  glEnable(0xFFFF);  /* pending at the frame's end */
  app_finish_frame();
  app_check("end");
  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc;
}
