/* app_multi: GLX programs of the kinds the layer must live with.
 *
 *   app_multi threads DIR    two windows, "app_multi 1" at (40, 40) 240x180
 *                            and "app_multi 2" at (340, 40) 200x150, each
 *                            drawn by its own thread with its own context
 *                            (XInitThreads; each thread opens its display,
 *                            creates and makes current its context, draws
 *                            and swaps): window 1 a cube of six coloured
 *                            faces on dark blue, window 2 a large yellow
 *                            triangle on dark green.
 *   app_multi glxwindow DIR  window 1 only, through glXChooseFBConfig,
 *                            glXCreateWindow and glXMakeContextCurrent, drawn
 *                            into the GLXWindow.
 *   app_multi nodestroy DIR  window 1, and after the frames it returns from
 *                            main with the context current and never
 *                            destroyed, the display never closed.
 *
 * Each draws until DIR/quit exists or FRAMES frames (argv[3], default: until
 * quit, at most 60 s), about 100 frames a second at most, then prints
 * "window K frames N glGetError 0x...." per window (the error after its last
 * frame) and exits 0. While it runs, the geometry of every frame is the same
 * as the frame before (nothing turns): screenshots are stable.
 */
#define _GNU_SOURCE
#include <GL/gl.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char* g_dir;
static long g_frames;

static int quitAsked(void) {
  char path[4096];
  snprintf(path, sizeof path, "%s/quit", g_dir);
  return access(path, F_OK) == 0;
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
  static const float c[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
  glBegin(GL_QUADS);
  for (int i = 0; i < 6; ++i) {
    glColor3fv(c[i]);
    for (int k = 0; k < 4; ++k) glVertex3fv(v[f[i][k]]);
  }
  glEnd();
}

/* One frame of window k (0 or 1) of size w x h. */
static void drawFrame(int k, int w, int h) {
  glViewport(0, 0, w, h);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double aspect = (double)w / (double)(h > 0 ? h : 1);
  glFrustum(-aspect, aspect, -1, 1, 2, 20);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslatef(0, 0, -5.5f);
  glEnable(GL_DEPTH_TEST);
  if (k == 0) {
    glClearColor(0.1f, 0.15f, 0.35f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glRotatef(25, 1, 0, 0);
    glRotatef(30, 0, 1, 0);
    cube();
  } else {
    glClearColor(0.1f, 0.3f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glColor3f(1, 1, 0);
    glBegin(GL_TRIANGLES);
    glVertex3f(-2, -1.5f, 0), glVertex3f(2, -1.5f, 0), glVertex3f(0, 1.8f, 0);
    glEnd();
  }
}

static const int kX[2] = {40, 340}, kW[2] = {240, 200}, kH[2] = {180, 150};

static Window makeWindow(Display* dpy, XVisualInfo* vi, int k) {
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = 0;
  Window w = XCreateWindow(dpy, root, kX[k], 40, (unsigned)kW[k], (unsigned)kH[k], 0, vi->depth, InputOutput,
                           vi->visual, CWBorderPixel | CWColormap | CWEventMask, &swa);
  XStoreName(dpy, w, k ? "app_multi 2" : "app_multi 1");
  XMapWindow(dpy, w);
  XSync(dpy, False);
  return w;
}

struct Result {
  long frames;
  GLenum error;
  int failed;
};

/* Draws window k until quit; the context is current on this thread. */
static void loop(Display* dpy, GLXDrawable d, int k, struct Result* r) {
  const double start = now();
  while ((g_frames == 0 || r->frames < g_frames) && !quitAsked() && now() - start < 60.0) {
    drawFrame(k, kW[k], kH[k]);
    glXSwapBuffers(dpy, d);
    r->frames++;
    usleep(10000);
  }
  r->error = glGetError();
}

static int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                        GLX_DEPTH_SIZE, 16, None};

struct Thread {
  pthread_t id;
  int k;
  struct Result r;
};

static void* threadMain(void* arg) {
  struct Thread* t = arg;
  Display* dpy = XOpenDisplay(NULL);
  XVisualInfo* vi = dpy ? glXChooseVisual(dpy, DefaultScreen(dpy), attribs) : NULL;
  if (!vi) {
    t->r.failed = 1;
    return NULL;
  }
  Window w = makeWindow(dpy, vi, t->k);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, w, ctx)) {
    t->r.failed = 1;
    return NULL;
  }
  loop(dpy, w, t->k, &t->r);
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, w);
  XFree(vi);
  XCloseDisplay(dpy);
  return NULL;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: app_multi threads|glxwindow|nodestroy DIR [FRAMES]\n");
    return 2;
  }
  const char* mode = argv[1];
  g_dir = argv[2];
  g_frames = argc > 3 ? atol(argv[3]) : 0;
  if (strcmp(mode, "threads") == 0) {
    if (!XInitThreads()) return 1;
    struct Thread t[2];
    memset(t, 0, sizeof t);
    for (int k = 0; k < 2; ++k) {
      t[k].k = k;
      if (pthread_create(&t[k].id, NULL, threadMain, &t[k]) != 0) return 1;
    }
    int failed = 0;
    for (int k = 0; k < 2; ++k) {
      pthread_join(t[k].id, NULL);
      failed |= t[k].r.failed;
    }
    for (int k = 0; k < 2; ++k) printf("window %d frames %s glGetError 0x%04x\n", k + 1, t[k].r.frames > 0 ? "some" : "none", t[k].r.error);
    if (failed) fprintf(stderr, "app_multi: a thread could not open its display or context\n");
    return failed;
  }
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_multi: cannot open the display\n");
    return 1;
  }
  struct Result r = {0, 0, 0};
  if (strcmp(mode, "glxwindow") == 0) {
    static const int fb_attribs[] = {GLX_X_RENDERABLE, True, GLX_DRAWABLE_TYPE, GLX_WINDOW_BIT, GLX_RENDER_TYPE,
                                     GLX_RGBA_BIT, GLX_DOUBLEBUFFER, True, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8,
                                     GLX_BLUE_SIZE, 8, GLX_DEPTH_SIZE, 16, None};
    int n = 0;
    GLXFBConfig* configs = glXChooseFBConfig(dpy, DefaultScreen(dpy), fb_attribs, &n);
    XVisualInfo* vi = configs && n > 0 ? glXGetVisualFromFBConfig(dpy, configs[0]) : NULL;
    if (!vi) {
      fprintf(stderr, "app_multi: no double-buffered RGBA FBConfig with a visual\n");
      return 1;
    }
    Window w = makeWindow(dpy, vi, 0);
    GLXWindow gw = glXCreateWindow(dpy, configs[0], w, NULL);
    GLXContext ctx = glXCreateNewContext(dpy, configs[0], GLX_RGBA_TYPE, NULL, True);
    if (!gw || !ctx || !glXMakeContextCurrent(dpy, gw, gw, ctx)) {
      fprintf(stderr, "app_multi: cannot create or bind the GLXWindow and context\n");
      return 1;
    }
    loop(dpy, gw, 0, &r);
    glXMakeContextCurrent(dpy, None, None, NULL);
    glXDestroyContext(dpy, ctx);
    glXDestroyWindow(dpy, gw);
    XDestroyWindow(dpy, w);
    XFree(vi);
    XFree(configs);
    XCloseDisplay(dpy);
  } else if (strcmp(mode, "nodestroy") == 0) {
    XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
    if (!vi) return 1;
    Window w = makeWindow(dpy, vi, 0);
    GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
    if (!ctx || !glXMakeCurrent(dpy, w, ctx)) return 1;
    loop(dpy, w, 0, &r);
    /* Geometry after the last swap: the layer's exit path gets a last frame. */
    drawFrame(0, kW[0], kH[0]);
    printf("window 1 frames %s glGetError 0x%04x\n", r.frames > 0 ? "some" : "none", r.error);
    return 0; /* context current, never destroyed; display open */
  } else {
    fprintf(stderr, "app_multi: unknown mode %s\n", mode);
    return 2;
  }
  printf("window 1 frames %s glGetError 0x%04x\n", r.frames > 0 ? "some" : "none", r.error);
  return 0;
}
