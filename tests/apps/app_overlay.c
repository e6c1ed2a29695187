/* app_overlay: a GLX program for the overlay tests, with a window whose
 * place the test changes. An Xlib window named "app_overlay" at (50, 60),
 * 300x200 (no window manager under Xvfb: the place is kept as asked), a
 * double-buffered RGBA visual with depth; every frame clears to the dark
 * blue (0.1, 0.15, 0.35) and draws a cube of six flat-coloured faces (red,
 * green, blue, yellow, magenta, cyan), turning 2 degrees a frame, in a
 * perspective view of the whole window; about 100 frames a second at most.
 *
 * argv[1] is a directory the test writes files into; each frame the program
 * looks for the next one of:
 *   step1  XMoveResizeWindow to (400, 300) 300x200   (a move)
 *   step2  XMoveResizeWindow to (120, 100) 420x320   (a move and a resize)
 *   step3  XUnmapWindow                              (hidden; frames go on)
 *   step4  XMapWindow                                (shown again)
 *   quit   exit 0
 * and writes argv[1]/at-N (N = the step) once it has made the request and
 * drawn a frame after it. It exits by itself after 60 s.
 *
 * With a second argument "two": a second window "app_overlay 2" at (500, 60),
 * 200x150, drawn with the same context after the first each frame
 * (glXMakeCurrent on each window, one glXSwapBuffers each); the steps move
 * only the first.
 */
#include <GL/gl.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int exists(const char* dir, const char* name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return access(path, F_OK) == 0;
}

static void touch(const char* dir, const char* name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE* f = fopen(path, "w");
  if (f) fclose(f);
}

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void cube(void) {
  static const float v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  static const int f[6][4] = {{4, 5, 6, 7}, {1, 0, 3, 2}, {5, 1, 2, 6}, {0, 4, 7, 3}, {7, 6, 2, 3}, {0, 1, 5, 4}};
  static const float n[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  static const float c[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
  glBegin(GL_QUADS);
  for (int i = 0; i < 6; ++i) {
    glColor3fv(c[i]);
    glNormal3fv(n[i]);
    for (int k = 0; k < 4; ++k) glVertex3fv(v[f[i][k]]);
  }
  glEnd();
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: app_overlay DIR\n");
    return 2;
  }
  const char* dir = argv[1];
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_overlay: cannot open display %s\n", getenv("DISPLAY") ? getenv("DISPLAY") : "(unset)");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                   GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_overlay: no double-buffered RGBA visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask;
  const int count = argc > 2 && strcmp(argv[2], "two") == 0 ? 2 : 1;
  int ws[2] = {300, 200}, hs[2] = {200, 150};
  Window wins[2];
  for (int i = 0; i < count; ++i) {
    wins[i] = XCreateWindow(dpy, root, i ? 500 : 50, 60, (unsigned)ws[i], (unsigned)hs[i], 0, vi->depth, InputOutput,
                            vi->visual, CWBorderPixel | CWColormap | CWEventMask, &swa);
    XStoreName(dpy, wins[i], i ? "app_overlay 2" : "app_overlay");
    XMapWindow(dpy, wins[i]);
  }
  const Window win = wins[0];
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "app_overlay: cannot create or bind a GLX context\n");
    return 1;
  }
  glEnable(GL_DEPTH_TEST);
  glClearColor(0.1f, 0.15f, 0.35f, 1.0f);

  static const char* steps[] = {"step1", "step2", "step3", "step4"};
  int step = 0, announce = 0;
  const double start = now();
  for (int frame = 0; now() - start < 60.0; ++frame) {
    while (XPending(dpy)) {
      XEvent ev;
      XNextEvent(dpy, &ev);
      for (int i = 0; i < count; ++i)
        if (ev.type == ConfigureNotify && ev.xconfigure.window == wins[i]) {
          ws[i] = ev.xconfigure.width;
          hs[i] = ev.xconfigure.height;
        }
    }
    if (exists(dir, "quit")) break;
    if (step < 4 && exists(dir, steps[step])) {
      if (step == 0) XMoveResizeWindow(dpy, win, 400, 300, 300, 200);
      if (step == 1) XMoveResizeWindow(dpy, win, 120, 100, 420, 320);
      if (step == 2) XUnmapWindow(dpy, win);
      if (step == 3) XMapWindow(dpy, win);
      XSync(dpy, False);
      ++step;
      announce = step;
    }
    for (int i = 0; i < count; ++i) {
      if (count > 1) glXMakeCurrent(dpy, wins[i], ctx);
      glViewport(0, 0, ws[i], hs[i]);
      glMatrixMode(GL_PROJECTION);
      glLoadIdentity();
      const double aspect = (double)ws[i] / (double)(hs[i] > 0 ? hs[i] : 1);
      glFrustum(-aspect, aspect, -1, 1, 2, 20);
      glMatrixMode(GL_MODELVIEW);
      glLoadIdentity();
      glTranslatef(0, 0, -5.5f);
      glRotatef(25, 1, 0, 0);
      glRotatef(2.0f * (float)frame, 0, 1, 0);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      cube();
      glXSwapBuffers(dpy, wins[i]);
    }
    if (announce) {
      char name[16];
      snprintf(name, sizeof name, "at-%d", announce);
      touch(dir, name);
      announce = 0;
    }
    usleep(10000);
  }
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  for (int i = 0; i < count; ++i) XDestroyWindow(dpy, wins[i]);
  XFree(vi);
  XCloseDisplay(dpy);
  return 0;
}
