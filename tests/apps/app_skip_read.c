/* app_skip_read: a GLX program that reads its own framebuffer back, for the
 * --skip-app-draws tests (tests/e2e/skip_e2e_test.cpp).
 * An Xlib window of 96x80, double-buffered RGBA with depth. Every frame:
 * a clear, a display list (a lit quad, with a glMaterial and glShadeModel
 * inside), a glDrawArrays triangle fan from client arrays and a glBegin/
 * glEnd triangle, all turned by the frame number (so each frame is the same
 * in every run), then glXSwapBuffers. On the frames asked it reads the back
 * buffer after drawing, before the swap (glReadPixels) and prints
 * "frame F hash H" (FNV-1a of the pixels), and the current colour and
 * normal and the shade model the list left (to show that GL state is the
 * program's own whether or not the draws were rasterized).
 *
 * usage: app_skip_read FRAMES none|every|at:K[,K...]
 */
#include <GL/gl.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIN_W 96
#define WIN_H 80

static Bool is_map_notify(Display* dpy, XEvent* ev, XPointer arg) {
  (void)dpy;
  return ev->type == MapNotify && ev->xmap.window == *(Window*)arg;
}

static int wanted(const char* spec, int frame) {
  if (!strcmp(spec, "every")) return 1;
  if (strncmp(spec, "at:", 3) != 0) return 0;
  for (const char* p = spec + 3; *p;) {
    char* end;
    const long k = strtol(p, &end, 10);
    if (end == p) return 0;
    if (k == frame) return 1;
    p = *end == ',' ? end + 1 : end;
  }
  return 0;
}

static void draw(GLuint list, int f) {
  static const float fan[] = {0, 0, 0.6f, 0, 0.4f, 0.45f, 0, 0.6f, -0.4f, 0.45f};
  static const float fan_col[] = {1, 1, 0, 1, 0.5f, 0, 1, 0, 0, 1, 0.5f, 0, 1, 1, 0};
  glClearColor(0.1f, 0.15f, 0.3f, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslatef(0, 0, -3);
  glRotatef((float)(f * 7), 0.3f, 1, 0.2f);
  glEnable(GL_LIGHTING);
  glCallList(list);
  glDisable(GL_LIGHTING);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(2, GL_FLOAT, 0, fan);
  glColorPointer(3, GL_FLOAT, 0, fan_col);
  glDrawArrays(GL_TRIANGLE_FAN, 0, 5);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glBegin(GL_TRIANGLES);
  glColor3f(0.2f, 1, 0.3f);
  glVertex3f(-0.9f, -0.8f, 0.3f);
  glVertex3f(-0.2f, -0.8f, 0.3f);
  glColor3f(0.2f, 0.3f, 1);
  glVertex3f(-0.5f, -0.1f, 0.3f);
  glEnd();
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: app_skip_read FRAMES none|every|at:K[,K...]\n");
    return 2;
  }
  const int frames = atoi(argv[1]);
  const char* spec = argv[2];
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "cannot open display\n");
    return 1;
  }
  int attrs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                 GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attrs);
  if (!vi) {
    fprintf(stderr, "no visual\n");
    return 1;
  }
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, RootWindow(dpy, vi->screen), vi->visual, AllocNone);
  swa.event_mask = StructureNotifyMask;
  Window win = XCreateWindow(dpy, RootWindow(dpy, vi->screen), 10, 10, WIN_W, WIN_H, 0, vi->depth, InputOutput,
                             vi->visual, CWColormap | CWEventMask, &swa);
  XMapWindow(dpy, win);
  XEvent ev;
  XIfEvent(dpy, &ev, is_map_notify, (XPointer)&win);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "no GLX context\n");
    return 1;
  }
  glViewport(0, 0, WIN_W, WIN_H);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-0.5, 0.5, -0.4, 0.4, 1, 10);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_LIGHT0);
  const float red[4] = {0.9f, 0.2f, 0.2f, 1};
  GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, red);
  glShadeModel(GL_FLAT);
  glBegin(GL_QUADS);
  glNormal3f(0, 0, 1);
  glVertex3f(-0.8f, -0.6f, 0);
  glVertex3f(0.8f, -0.6f, 0);
  glVertex3f(0.8f, 0.6f, 0);
  glVertex3f(-0.8f, 0.6f, 0);
  glEnd();
  glShadeModel(GL_SMOOTH);
  glNormal3f(0.6f, 0, 0.8f);
  glEndList();

  static unsigned char px[WIN_W * WIN_H * 4];
  for (int f = 0; f < frames; ++f) {
    draw(list, f);
    if (wanted(spec, f)) {
      glReadPixels(0, 0, WIN_W, WIN_H, GL_RGBA, GL_UNSIGNED_BYTE, px);
      unsigned long long h = 1469598103934665603ull;
      for (size_t i = 0; i < sizeof px; ++i) h = (h ^ px[i]) * 1099511628211ull;
      float color[4], normal[3];
      GLint shade = 0;
      glGetFloatv(GL_CURRENT_COLOR, color);
      glGetFloatv(GL_CURRENT_NORMAL, normal);
      glGetIntegerv(GL_SHADE_MODEL, &shade);
      printf("frame %d hash %016llx color %.3f %.3f %.3f normal %.3f %.3f %.3f shade 0x%x error 0x%x\n", f, h,
             color[0], color[1], color[2], normal[0], normal[1], normal[2], (unsigned)shade,
             (unsigned)glGetError());
    }
    glXSwapBuffers(dpy, win);
  }
  printf("glGetError end: 0x%04x\n", (unsigned)glGetError());
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, win);
  XCloseDisplay(dpy);
  return 0;
}
