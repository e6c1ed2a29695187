/* app_glx_loop: a GLX program that reads its window back after the swap.
 * An Xlib window of 240x180, a double-buffered RGBA visual with a depth
 * buffer, a perspective camera (app_frustum) and a cube of six coloured
 * GL_QUADS faces turned a little every frame, on a dark blue clear colour.
 * Each frame ends with glXSwapBuffers. After the last swap the program
 * reads its window back from the X server (XGetImage: what the screen
 * shows; no GL call, so no frame boundary) and writes it to argv[1] as PPM.
 *
 * usage: app_glx_loop OUT.ppm [FRAMES]   (default 4 frames)
 */
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <stdio.h>
#include <stdlib.h>

#include "common.h"

#define WIN_W 240
#define WIN_H 180

static Bool is_map_notify(Display* dpy, XEvent* ev, XPointer arg) {
  (void)dpy;
  return ev->type == MapNotify && ev->xmap.window == *(Window*)arg;
}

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

static void draw_cube(void) {
  static const float v[6][4][3] = {
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},     {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},
      {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},     {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},
      {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}},     {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
  };
  static const float n[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  static const float c[6][3] = {{0.9f, 0.2f, 0.2f}, {0.2f, 0.9f, 0.2f}, {0.2f, 0.3f, 0.9f},
                                {0.9f, 0.9f, 0.2f}, {0.9f, 0.3f, 0.9f}, {0.2f, 0.9f, 0.9f}};
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glColor3fv(c[f]);
    glNormal3fv(n[f]);
    for (int k = 0; k < 4; ++k) glVertex3fv(v[f][k]);
  }
  glEnd();
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  const int frames = argc > 2 ? atoi(argv[2]) : 4;
  if (frames < 1 || frames > 100000) {
    fprintf(stderr, "app_glx_loop: bad frame count\n");
    return 2;
  }
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_glx_loop: cannot open display %s\n", getenv("DISPLAY") ? getenv("DISPLAY") : "(unset)");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                   GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_glx_loop: no double-buffered RGBA visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask | ExposureMask;
  Window win = XCreateWindow(dpy, root, 0, 0, WIN_W, WIN_H, 0, vi->depth, InputOutput, vi->visual,
                             CWBorderPixel | CWColormap | CWEventMask, &swa);
  XStoreName(dpy, win, "app_glx_loop");
  XMapWindow(dpy, win);
  XEvent ev;
  XIfEvent(dpy, &ev, is_map_notify, (XPointer)&win);

  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "app_glx_loop: cannot create or bind a GLX context\n");
    return 1;
  }
  app_frustum(WIN_W, WIN_H);
  glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);

  for (int f = 0; f < frames; ++f) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLoadIdentity();
    glTranslatef(0, 0, -5);
    glRotatef(25.0f + 7.0f * (float)f, 1, 0, 0);
    glRotatef(35.0f + 11.0f * (float)f, 0, 1, 0);
    draw_cube();
    glXSwapBuffers(dpy, win);
  }
  app_check("frames");

  glFinish();
  int rc = write_window_ppm(dpy, win, WIN_W, WIN_H, out);

  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, win);
  XFree(vi);
  XCloseDisplay(dpy);
  return rc;
}
