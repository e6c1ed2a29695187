/* app_gles: an OpenGL ES 2.0 program through EGL on X11, for the tests of
 * the capture after the vertex stage (tests/e2e/glsl_e2e_test.cpp).
 *
 * An Xlib window "app_gles" of 160x120, eglGetDisplay on the Xlib Display,
 * a window surface, an ES 2 context. Every frame clears and draws a cube
 * with a "#version 100" program: positions and colours from a buffer
 * object, the projection and the model-view as two uniforms, the indices
 * from client memory (glDrawElements with no element buffer bound), then
 * eglSwapBuffers. The cube turns 4 degrees a frame. At the end it prints
 * "glGetError: 0x%04x".
 *
 * usage: app_gles FRAMES
 */
#include <EGL/egl.h>
#include <GLES2/gl2.h>
#include <X11/Xlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIN_W 160
#define WIN_H 120

static const char* kVertex =
    "#version 100\n"
    "attribute vec3 position;\n"
    "attribute vec3 color;\n"
    "uniform mat4 projection;\n"
    "uniform mat4 modelview;\n"
    "varying vec3 v_color;\n"
    "void main() { v_color = color; gl_Position = projection * modelview * vec4(position, 1.0); }\n";
static const char* kFragment =
    "#version 100\n"
    "precision mediump float;\n"
    "varying vec3 v_color;\n"
    "void main() { gl_FragColor = vec4(v_color, 1.0); }\n";

static GLuint compile(GLenum kind, const char* source) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, NULL);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "app_gles: a shader does not compile\n");
    exit(1);
  }
  return s;
}

/* app_gles's camera of frame f: projection and model-view, column-major. */
static void camera(int f, float* p, float* mv) {
  const float n = 1, far = 20, aspect = (float)WIN_W / (float)WIN_H, t = 1.0f / tanf(0.5f * 45.0f * 3.14159265f / 180.0f);
  memset(p, 0, 16 * sizeof(float));
  p[0] = t / aspect;
  p[5] = t;
  p[10] = -(far + n) / (far - n);
  p[11] = -1;
  p[14] = -2 * far * n / (far - n);
  const float a = 4.0f * (float)f * 3.14159265f / 180.0f, c = cosf(a), s = sinf(a);
  memset(mv, 0, 16 * sizeof(float));
  mv[0] = c;
  mv[2] = -s;
  mv[5] = 1;
  mv[8] = s;
  mv[10] = c;
  mv[14] = -6;
  mv[15] = 1;
}

int main(int argc, char** argv) {
  const int frames = argc > 1 ? atoi(argv[1]) : 5;
  Display* x = XOpenDisplay(NULL);
  if (!x) {
    fprintf(stderr, "app_gles: cannot open display\n");
    return 1;
  }
  EGLDisplay dpy = eglGetDisplay((EGLNativeDisplayType)x);
  EGLint major = 0, minor = 0;
  if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) {
    fprintf(stderr, "app_gles: no EGL display\n");
    return 1;
  }
  static const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_WINDOW_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                          EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 16, EGL_RENDERABLE_TYPE,
                                          EGL_OPENGL_ES2_BIT, EGL_NONE};
  EGLConfig config;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, config_attribs, &config, 1, &n) || n == 0) {
    fprintf(stderr, "app_gles: no EGL configuration\n");
    return 1;
  }
  Window win = XCreateSimpleWindow(x, DefaultRootWindow(x), 60, 60, WIN_W, WIN_H, 0, 0, 0);
  XStoreName(x, win, "app_gles");
  XMapWindow(x, win);
  XSync(x, False);
  EGLSurface surface = eglCreateWindowSurface(dpy, config, (EGLNativeWindowType)win, NULL);
  static const EGLint context_attribs[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
  eglBindAPI(EGL_OPENGL_ES_API);
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
  if (surface == EGL_NO_SURFACE || ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, surface, surface, ctx)) {
    fprintf(stderr, "app_gles: cannot make an ES 2 context current\n");
    return 1;
  }
  GLuint prog = glCreateProgram();
  glAttachShader(prog, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(prog, compile(GL_FRAGMENT_SHADER, kFragment));
  glBindAttribLocation(prog, 0, "position");
  glBindAttribLocation(prog, 1, "color");
  glLinkProgram(prog);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "app_gles: the program does not link\n");
    return 1;
  }
  /* The cube's 8 corners: position, then colour (the corner's octant). */
  float v[8 * 6];
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) {
      v[6 * i + k] = (i >> k & 1) ? 1.0f : -1.0f;
      v[6 * i + 3 + k] = (i >> k & 1) ? 1.0f : 0.2f;
    }
  }
  static const GLushort indices[36] = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                                       2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  GLuint vbo;
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)(3 * sizeof(float)));
  glEnable(GL_DEPTH_TEST);
  glClearColor(0.1f, 0.15f, 0.35f, 1.0f);
  glViewport(0, 0, WIN_W, WIN_H);
  glUseProgram(prog);
  for (int f = 0; f < frames; ++f) {
    float p[16], mv[16];
    camera(f, p, mv);
    glUniformMatrix4fv(glGetUniformLocation(prog, "projection"), 1, GL_FALSE, p);
    glUniformMatrix4fv(glGetUniformLocation(prog, "modelview"), 1, GL_FALSE, mv);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, 36, GL_UNSIGNED_SHORT, indices);
    eglSwapBuffers(dpy, surface);
  }
  printf("glGetError: 0x%04x\n", glGetError());
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, ctx);
  eglDestroySurface(dpy, surface);
  eglTerminate(dpy);
  XDestroyWindow(x, win);
  XCloseDisplay(x);
  return 0;
}
