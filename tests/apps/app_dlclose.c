/* app_dlclose: a GLX program that loads libGL itself, twice.
 *
 * Not linked with libGL: each of two rounds dlopens libGL.so.1, looks every
 * function up with dlsym (the first round) or glXGetProcAddressARB (the
 * second), opens the display, creates a 200x150 window "app_dlclose" at (60, 60) and a context,
 * draws FRAMES (argv[1], default 20) frames of a yellow triangle on dark
 * green, swaps each, destroys the context and the window, closes the
 * display and dlcloses libGL. Prints "round K frames N glGetError 0x...." per round and exits 0.
 */
#define _GNU_SOURCE
#include <GL/gl.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

typedef XVisualInfo* (*ChooseVisualFn)(Display*, int, int*);
typedef GLXContext (*CreateContextFn)(Display*, XVisualInfo*, GLXContext, Bool);
typedef Bool (*MakeCurrentFn)(Display*, GLXDrawable, GLXContext);
typedef void (*DestroyContextFn)(Display*, GLXContext);
typedef void (*SwapBuffersFn)(Display*, GLXDrawable);
typedef void* (*GetProcFn)(const GLubyte*);
typedef void (*Fn0)(void);
typedef void (*FnE)(GLenum);
typedef void (*FnClearColor)(GLfloat, GLfloat, GLfloat, GLfloat);
typedef void (*FnClear)(GLbitfield);
typedef void (*FnViewport)(GLint, GLint, GLsizei, GLsizei);
typedef void (*Fn3f)(GLfloat, GLfloat, GLfloat);
typedef GLenum (*FnGetError)(void);

static int round_(int k, long frames) {
  /* A display of its own per round, closed before libGL goes: the GL
   * library hooks the display's closing, and that hook goes with it. */
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_dlclose: cannot open the display\n");
    return 1;
  }
  void* gl = dlopen("libGL.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!gl) {
    fprintf(stderr, "app_dlclose: %s\n", dlerror());
    return 1;
  }
  GetProcFn gpa = (GetProcFn)dlsym(gl, "glXGetProcAddressARB");
#define LOOK(type, name) \
  type name = k == 1 ? (type)dlsym(gl, #name) : (type)(gpa ? gpa((const GLubyte*)#name) : NULL)
  LOOK(ChooseVisualFn, glXChooseVisual);
  LOOK(CreateContextFn, glXCreateContext);
  LOOK(MakeCurrentFn, glXMakeCurrent);
  LOOK(DestroyContextFn, glXDestroyContext);
  LOOK(SwapBuffersFn, glXSwapBuffers);
  LOOK(FnClearColor, glClearColor);
  LOOK(FnClear, glClear);
  LOOK(FnViewport, glViewport);
  LOOK(FnE, glBegin);
  LOOK(Fn0, glEnd);
  LOOK(Fn3f, glColor3f);
  LOOK(Fn3f, glVertex3f);
  LOOK(FnGetError, glGetError);
#undef LOOK
  if (!glXChooseVisual || !glXCreateContext || !glXMakeCurrent || !glXDestroyContext || !glXSwapBuffers ||
      !glClearColor || !glClear || !glViewport || !glBegin || !glEnd || !glColor3f || !glVertex3f || !glGetError) {
    fprintf(stderr, "app_dlclose: a function is missing from libGL\n");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_dlclose: round %d: no visual\n", k);
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  Window w = XCreateWindow(dpy, root, 60, 60, 200, 150, 0, vi->depth, InputOutput, vi->visual,
                           CWBorderPixel | CWColormap, &swa);
  XStoreName(dpy, w, "app_dlclose");
  XMapWindow(dpy, w);
  XSync(dpy, False);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, w, ctx)) {
    fprintf(stderr, "app_dlclose: round %d: %s\n", k, ctx ? "glXMakeCurrent failed" : "no context");
    return 1;
  }
  for (long i = 0; i < frames; ++i) {
    glViewport(0, 0, 200, 150);
    glClearColor(0.1f, 0.3f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(1, 1, 0);
    glBegin(GL_TRIANGLES);
    glVertex3f(-0.8f, -0.8f, 0), glVertex3f(0.8f, -0.8f, 0), glVertex3f(0, 0.8f, 0);
    glEnd();
    glXSwapBuffers(dpy, w);
    usleep(5000);
  }
  const GLenum error = glGetError();
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, w);
  XFreeColormap(dpy, swa.colormap);
  XFree(vi);
  XCloseDisplay(dpy);
  dlclose(gl);
  printf("round %d frames %ld glGetError 0x%04x\n", k, frames, error);
  fflush(stdout);
  return 0;
}

int main(int argc, char** argv) {
  const long frames = argc > 1 ? atol(argv[1]) : 20;
  for (int k = 1; k <= 2; ++k)
    if (round_(k, frames) != 0) return 1;
  return 0;
}
