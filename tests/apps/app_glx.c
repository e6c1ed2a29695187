/* app_glx: a GLX program. An Xlib window of 200x150, a double-buffered
 * RGBA visual with a depth buffer (glXChooseVisual), glXCreateContext
 * (direct), glXMakeCurrent, three frames ended by glXSwapBuffers. The final
 * frame is read back with glReadPixels from GL_BACK before its swap and
 * written to argv[1] as PPM. Needs an X server (the tests start Xvfb and
 * set DISPLAY).
 *
 * glOrtho(0, 200, 0, 150, -100, 100), viewport 0 0 200 150.
 * Setup (not a frame): list L = glGenLists(1), GL_COMPILE: two GL_QUADS
 * (8 vertices) at (120..190, 10..40) and (120..190, 50..80), colours
 * glColor3ub(255, 160, 0) and glColor3ub(0, 160, 255).
 *
 * Frames f = 0, 1, 2:
 *   part                                                   tris verts source
 *   glPushMatrix, glTranslatef(60, 75, 0), glRotatef(30 f, 0, 0, 1);
 *   glBegin(GL_TRIANGLES) 6 vertices: (0,0) (50,0) (0,50) red and
 *   (0,0) (-40,0) (0,-40) green; glPopMatrix                 2     6  immediate
 *   glCallList(L) (modelview identity)                       4     8  display_list
 *   total per frame: 0 points, 0 segments, 6 triangles, 14 vertices,
 *   two distinct modelviews (T(60,75)R(30 f) and identity)
 * Frames 0 and 1 end with glXSwapBuffers. Frame 2 calls glReadPixels (a
 * frame boundary too) and then glXSwapBuffers with nothing drawn between.
 * The first immediate vertex of each frame is (0, 0, 0, 1), colour (1, 0, 0, 1).
 * Checkpoints: "setup", "frame0", "frame1", "frame2", "readpixels"; all 0x0000.
 */
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <stdio.h>
#include <stdlib.h>

#include "common.h"

#define WIN_W 200
#define WIN_H 150

static Bool is_map_notify(Display* dpy, XEvent* ev, XPointer arg) {
  (void)dpy;
  return ev->type == MapNotify && ev->xmap.window == *(Window*)arg;
}

static void draw_frame(int f, GLuint list) {
  char name[16];
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glPushMatrix();
  glTranslatef(60, 75, 0);
  glRotatef(30.0f * (float)f, 0, 0, 1);
  glBegin(GL_TRIANGLES);
  glColor3f(1, 0, 0);
  glVertex2f(0, 0);
  glVertex2f(50, 0);
  glVertex2f(0, 50);
  glColor3f(0, 1, 0);
  glVertex2f(0, 0);
  glVertex2f(-40, 0);
  glVertex2f(0, -40);
  glEnd();
  glPopMatrix();
  glCallList(list);
  snprintf(name, sizeof name, "frame%d", f);
  app_check(name);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_glx: cannot open display %s\n", getenv("DISPLAY") ? getenv("DISPLAY") : "(unset)");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                   GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_glx: no double-buffered RGBA visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask | ExposureMask;
  Window win = XCreateWindow(dpy, root, 0, 0, WIN_W, WIN_H, 0, vi->depth, InputOutput, vi->visual,
                             CWBorderPixel | CWColormap | CWEventMask, &swa);
  XStoreName(dpy, win, "app_glx");
  XMapWindow(dpy, win);
  XEvent ev;
  XIfEvent(dpy, &ev, is_map_notify, (XPointer)&win);

  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "app_glx: cannot create or bind a GLX context\n");
    return 1;
  }
  app_ortho_pixels(WIN_W, WIN_H);
  glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);

  GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  glBegin(GL_QUADS);
  glColor3ub(255, 160, 0);
  glVertex2f(120, 10);
  glVertex2f(190, 10);
  glVertex2f(190, 40);
  glVertex2f(120, 40);
  glColor3ub(0, 160, 255);
  glVertex2f(120, 50);
  glVertex2f(190, 50);
  glVertex2f(190, 80);
  glVertex2f(120, 80);
  glEnd();
  glEndList();
  app_check("setup");

  static unsigned char pixels[WIN_W * WIN_H * 3];
  for (int f = 0; f < 3; ++f) {
    draw_frame(f, list);
    if (f == 2) {
      glReadBuffer(GL_BACK);
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glReadPixels(0, 0, WIN_W, WIN_H, GL_RGB, GL_UNSIGNED_BYTE, pixels);
      app_check("readpixels");
    }
    glXSwapBuffers(dpy, win);
  }
  int rc = app_write_ppm(out, pixels, WIN_W, WIN_H, WIN_W * 3, 1);

  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, win);
  XFree(vi);
  XCloseDisplay(dpy);
  return rc;
}
