/* app_glsl: a GLX program that draws with a GLSL program, for the tests of
 * the capture after the vertex stage and of frames restyle cannot capture (tests/e2e/glsl_e2e_test.cpp).
 *
 * An Xlib window named "app_glsl" at (50, 60), 300x200, double-buffered
 * RGBA with depth, a compatibility context (glXCreateContext). Every frame
 * clears to dark blue (0.1, 0.15, 0.35) and draws, as the mode says:
 *   glsl   a cube of six flat-coloured faces (red, green, blue, yellow,
 *          magenta, cyan) through a GLSL program: positions and colours as
 *          generic vertex attributes from a buffer object, the
 *          model-view-projection matrix as a uniform, glDrawArrays;
 *   split  the same, the projection and the model-view as two uniforms;
 *   three  the same, the projection, the view and the model as three uniforms;
 *   gs     the same through a program with a pass-through geometry shader
 *          (GLSL 1.50);
 *   binary the glsl program loaded again from its own binary
 *          (glGetProgramBinary, then glProgramBinary into a new program;
 *          exits with status 3 where GL offers no binary format);
 *   pipeline  the same cube through a program pipeline of two separable
 *          programs (glCreateShaderProgramv), which restyle does not capture;
 *   ff     the same cube with glBegin/glEnd and the fixed-function pipeline;
 *   mixed  the fixed-function cube, and a small GLSL quad in the lower left.
 * The cube turns 2 degrees a frame, so every run draws the same frames.
 * In the GLSL modes without a frame count, the cube is drawn the
 * fixed-function way while DIR/to-ff exists and DIR/to-glsl does not (the
 * test's switch).
 *
 * usage: app_glsl DIR glsl|split|three|gs|binary|pipeline|ff|mixed [FRAMES [READ]]
 * Ends after FRAMES frames (0 or none: when DIR/quit exists, or after 60 s).
 * With READ = K it reads its window back from the X server after the swap
 * of frame K (XGetImage: what the window shows, inplace's image too; no GL
 * call, so no frame boundary) and prints "frame K hash H" (FNV-1a of the
 * pixels); at the end it prints "glGetError: 0x%04x".
 */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define WIN_W 300
#define WIN_H 200

static const float kCorners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                     {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
static const int kFaces[6][4] = {{4, 5, 6, 7}, {1, 0, 3, 2}, {5, 1, 2, 6}, {0, 4, 7, 3}, {7, 6, 2, 3}, {0, 1, 5, 4}};
static const float kColours[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};

static const char* kVertex =
    "#version 120\n"
    "attribute vec3 position;\n"
    "attribute vec3 colour;\n"
    "uniform mat4 mvp;\n"
    "varying vec3 v_colour;\n"
    "void main() { v_colour = colour; gl_Position = mvp * vec4(position, 1.0); }\n";
static const char* kVertexSplit =
    "#version 120\n"
    "attribute vec3 position;\n"
    "attribute vec3 colour;\n"
    "uniform mat4 projection;\n"
    "uniform mat4 modelview;\n"
    "varying vec3 v_colour;\n"
    "void main() { v_colour = colour; gl_Position = projection * (modelview * vec4(position, 1.0)); }\n";
static const char* kVertexThree =
    "#version 120\n"
    "attribute vec3 position;\n"
    "attribute vec3 colour;\n"
    "uniform mat4 projection;\n"
    "uniform mat4 view;\n"
    "uniform mat4 model;\n"
    "varying vec3 v_colour;\n"
    "void main() { v_colour = colour; gl_Position = projection * view * model * vec4(position, 1.0); }\n";
static const char* kFragment =
    "#version 120\n"
    "varying vec3 v_colour;\n"
    "void main() { gl_FragColor = vec4(v_colour, 1.0); }\n";

static const char* kVertex150 =
    "#version 150\n"
    "in vec3 position;\n"
    "in vec3 colour;\n"
    "uniform mat4 mvp;\n"
    "out vec3 g_colour;\n"
    "void main() { g_colour = colour; gl_Position = mvp * vec4(position, 1.0); }\n";
static const char* kGeometry =
    "#version 150\n"
    "layout(triangles) in;\n"
    "layout(triangle_strip, max_vertices = 3) out;\n"
    "in vec3 g_colour[];\n"
    "out vec3 v_colour;\n"
    "void main() {\n"
    "  for (int i = 0; i < 3; ++i) { v_colour = g_colour[i]; gl_Position = gl_in[i].gl_Position; EmitVertex(); }\n"
    "  EndPrimitive();\n"
    "}\n";
static const char* kFragment150 =
    "#version 150\n"
    "in vec3 v_colour;\n"
    "out vec4 colour_out;\n"
    "void main() { colour_out = vec4(v_colour, 1.0); }\n";

static const char* kVertexSeparable =
    "#version 410\n"
    "layout(location = 0) in vec3 position;\n"
    "layout(location = 1) in vec3 colour;\n"
    "uniform mat4 mvp;\n"
    "out gl_PerVertex { vec4 gl_Position; };\n"
    "layout(location = 0) out vec3 v_colour;\n"
    "void main() { v_colour = colour; gl_Position = mvp * vec4(position, 1.0); }\n";
static const char* kFragmentSeparable =
    "#version 410\n"
    "layout(location = 0) in vec3 v_colour;\n"
    "layout(location = 0) out vec4 colour_out;\n"
    "void main() { colour_out = vec4(v_colour, 1.0); }\n";

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int exists(const char* dir, const char* name) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return access(path, F_OK) == 0;
}

/* Column-major 4x4 products and the matrices the fixed-function path builds. */
static void mul(float* out, const float* a, const float* b) {
  float r[16];
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  memcpy(out, r, sizeof r);
}

static void frustum(float* m, float l, float r, float b, float t, float n, float f) {
  memset(m, 0, 16 * sizeof(float));
  m[0] = 2 * n / (r - l);
  m[5] = 2 * n / (t - b);
  m[8] = (r + l) / (r - l);
  m[9] = (t + b) / (t - b);
  m[10] = -(f + n) / (f - n);
  m[11] = -1;
  m[14] = -2 * f * n / (f - n);
}

static void rotation(float* m, float degrees, float x, float y, float z) {
  const float a = degrees * 3.14159265f / 180.0f, c = cosf(a), s = sinf(a);
  memset(m, 0, 16 * sizeof(float));
  m[0] = x * x * (1 - c) + c;     m[4] = x * y * (1 - c) - z * s; m[8] = x * z * (1 - c) + y * s;
  m[1] = y * x * (1 - c) + z * s; m[5] = y * y * (1 - c) + c;     m[9] = y * z * (1 - c) - x * s;
  m[2] = x * z * (1 - c) - y * s; m[6] = y * z * (1 - c) + x * s; m[10] = z * z * (1 - c) + c;
  m[15] = 1;
}

/* The frame's view (the camera: back 5.5, tilted 25 degrees) and model
 * (the cube's turn). */
static void cubeViewModel(float* view, float* model, int frame) {
  float t[16], rx[16];
  rotation(rx, 25, 1, 0, 0);
  rotation(model, 2.0f * (float)frame, 0, 1, 0);
  memset(t, 0, sizeof t);
  t[0] = t[5] = t[10] = t[15] = 1;
  t[14] = -5.5f;
  mul(view, t, rx);
}

/* The frame's projection and model-view: the same as the fixed-function path's. */
static void cubeMatrices(float* p, float* mv, int frame) {
  float view[16], model[16];
  const float aspect = (float)WIN_W / (float)WIN_H;
  frustum(p, -aspect, aspect, -1, 1, 2, 20);
  cubeViewModel(view, model, frame);
  mul(mv, view, model);
}

static GLuint compile(GLenum kind, const char* source) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, NULL);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, NULL, log);
    fprintf(stderr, "app_glsl: shader: %s\n", log);
    exit(1);
  }
  return s;
}

static GLuint program(int geometry, int split) {
  GLuint p = glCreateProgram();
  glAttachShader(p, compile(GL_VERTEX_SHADER, geometry     ? kVertex150
                                               : split == 2 ? kVertexThree
                                               : split      ? kVertexSplit
                                                            : kVertex));
  if (geometry) glAttachShader(p, compile(GL_GEOMETRY_SHADER, kGeometry));
  glAttachShader(p, compile(GL_FRAGMENT_SHADER, geometry ? kFragment150 : kFragment));
  glBindAttribLocation(p, 0, "position");
  glBindAttribLocation(p, 1, "colour");
  if (geometry) glBindFragDataLocation(p, 0, "colour_out");
  glProgramParameteri(p, GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "app_glsl: the program does not link\n");
    exit(1);
  }
  return p;
}

/* prog loaded again, from its binary, into a new program (prog deleted);
 * exits with status 3 where GL has no binary format. */
static GLuint fromBinary(GLuint prog) {
  GLint formats = 0, length = 0, ok = 0;
  glGetIntegerv(GL_NUM_PROGRAM_BINARY_FORMATS, &formats);
  glGetProgramiv(prog, GL_PROGRAM_BINARY_LENGTH, &length);
  if (formats <= 0 || length <= 0) {
    fprintf(stderr, "app_glsl: no program binary format\n");
    exit(3);
  }
  void* binary = malloc((size_t)length);
  GLenum format = 0;
  glGetProgramBinary(prog, length, NULL, &format, binary);
  const GLuint loaded = glCreateProgram();
  glProgramBinary(loaded, format, binary, length);
  free(binary);
  glGetProgramiv(loaded, GL_LINK_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "app_glsl: the program binary does not load\n");
    exit(1);
  }
  glDeleteProgram(prog);
  return loaded;
}

/* A pipeline of a separable vertex and fragment program; *vertex: the first. */
static GLuint pipelineOf(GLuint* vertex) {
  GLuint pipeline = 0;
  *vertex = glCreateShaderProgramv(GL_VERTEX_SHADER, 1, &kVertexSeparable);
  const GLuint fragment = glCreateShaderProgramv(GL_FRAGMENT_SHADER, 1, &kFragmentSeparable);
  GLint ok_v = 0, ok_f = 0;
  glGetProgramiv(*vertex, GL_LINK_STATUS, &ok_v);
  glGetProgramiv(fragment, GL_LINK_STATUS, &ok_f);
  if (!ok_v || !ok_f) {
    fprintf(stderr, "app_glsl: a separable program does not link\n");
    exit(1);
  }
  glGenProgramPipelines(1, &pipeline);
  glUseProgramStages(pipeline, GL_VERTEX_SHADER_BIT, *vertex);
  glUseProgramStages(pipeline, GL_FRAGMENT_SHADER_BIT, fragment);
  return pipeline;
}

static void drawPipeline(GLuint pipeline, GLuint vertex, GLuint buffer, const float* p, const float* mv) {
  float mvp[16];
  mul(mvp, p, mv);
  glProgramUniformMatrix4fv(vertex, glGetUniformLocation(vertex, "mvp"), 1, GL_FALSE, mvp);
  glBindProgramPipeline(pipeline);
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)(3 * sizeof(float)));
  glDrawArrays(GL_TRIANGLES, 0, 36);
  glDisableVertexAttribArray(0);
  glDisableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindProgramPipeline(0);
}

/* 36 vertices (two triangles a face): position xyz, colour rgb. */
static GLuint cubeBuffer(void) {
  float data[36 * 6];
  int n = 0;
  static const int kTri[6] = {0, 1, 2, 0, 2, 3};
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < 6; ++k) {
      memcpy(&data[n * 6], kCorners[kFaces[f][kTri[k]]], 3 * sizeof(float));
      memcpy(&data[n * 6 + 3], kColours[f], 3 * sizeof(float));
      ++n;
    }
  GLuint b;
  glGenBuffers(1, &b);
  glBindBuffer(GL_ARRAY_BUFFER, b);
  glBufferData(GL_ARRAY_BUFFER, sizeof data, data, GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  return b;
}

/* With split, p and mv go to their own uniforms; with split 2, p and the
 * frame's view and model; else their product to mvp. */
static void drawGlsl(GLuint prog, GLuint buffer, const float* p, const float* mv, int split, int count, int frame) {
  glUseProgram(prog);
  if (split == 2) {
    float view[16], model[16];
    cubeViewModel(view, model, frame);
    glUniformMatrix4fv(glGetUniformLocation(prog, "projection"), 1, GL_FALSE, p);
    glUniformMatrix4fv(glGetUniformLocation(prog, "view"), 1, GL_FALSE, view);
    glUniformMatrix4fv(glGetUniformLocation(prog, "model"), 1, GL_FALSE, model);
  } else if (split) {
    glUniformMatrix4fv(glGetUniformLocation(prog, "projection"), 1, GL_FALSE, p);
    glUniformMatrix4fv(glGetUniformLocation(prog, "modelview"), 1, GL_FALSE, mv);
  } else {
    float mvp[16];
    mul(mvp, p, mv);
    glUniformMatrix4fv(glGetUniformLocation(prog, "mvp"), 1, GL_FALSE, mvp);
  }
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void*)(3 * sizeof(float)));
  glDrawArrays(GL_TRIANGLES, 0, count);
  glDisableVertexAttribArray(0);
  glDisableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glUseProgram(0);
}

static void drawFixed(int frame) {
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  const double aspect = (double)WIN_W / (double)WIN_H;
  glFrustum(-aspect, aspect, -1, 1, 2, 20);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glTranslatef(0, 0, -5.5f);
  glRotatef(25, 1, 0, 0);
  glRotatef(2.0f * (float)frame, 0, 1, 0);
  glBegin(GL_QUADS);
  for (int i = 0; i < 6; ++i) {
    glColor3fv(kColours[i]);
    for (int k = 0; k < 4; ++k) glVertex3fv(kCorners[kFaces[i][k]]);
  }
  glEnd();
}

static unsigned long long hashWindow(Display* dpy, Window win) {
  XSync(dpy, False);
  XImage* img = XGetImage(dpy, win, 0, 0, WIN_W, WIN_H, AllPlanes, ZPixmap);
  unsigned long long h = 1469598103934665603ull;
  if (!img) return 0;
  for (int y = 0; y < WIN_H; ++y)
    for (int x = 0; x < WIN_W; ++x) {
      const unsigned long p = XGetPixel(img, x, y) & 0xffffffu;
      for (int k = 0; k < 3; ++k) h = (h ^ ((p >> (8 * k)) & 0xffu)) * 1099511628211ull;
    }
  XDestroyImage(img);
  return h;
}

static Bool isMapNotify(Display* dpy, XEvent* ev, XPointer arg) {
  (void)dpy;
  return ev->type == MapNotify && ev->xmap.window == *(Window*)arg;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: app_glsl DIR glsl|split|three|gs|binary|pipeline|ff|mixed [FRAMES [READ]]\n");
    return 2;
  }
  const char* dir = argv[1];
  const char* mode = argv[2];
  const int frames = argc > 3 ? atoi(argv[3]) : 0;
  const int read = argc > 4 ? atoi(argv[4]) : -1;
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_glsl: cannot open display\n");
    return 1;
  }
  int attribs[] = {GLX_RGBA, GLX_DOUBLEBUFFER, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8,
                   GLX_DEPTH_SIZE, 16, None};
  XVisualInfo* vi = glXChooseVisual(dpy, DefaultScreen(dpy), attribs);
  if (!vi) {
    fprintf(stderr, "app_glsl: no double-buffered RGBA visual\n");
    return 1;
  }
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask;
  Window win = XCreateWindow(dpy, root, 50, 60, WIN_W, WIN_H, 0, vi->depth, InputOutput, vi->visual,
                             CWBorderPixel | CWColormap | CWEventMask, &swa);
  XStoreName(dpy, win, "app_glsl");
  XMapWindow(dpy, win);
  XEvent mapped;
  XIfEvent(dpy, &mapped, isMapNotify, (XPointer)&win);
  GLXContext ctx = glXCreateContext(dpy, vi, NULL, True);
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "app_glsl: cannot create or bind a GLX context\n");
    return 1;
  }
  const int gs = !strcmp(mode, "gs"), binary = !strcmp(mode, "binary");
  const int split = !strcmp(mode, "split") ? 1 : !strcmp(mode, "three") ? 2 : 0;
  const int piped = !strcmp(mode, "pipeline");
  GLuint prog = program(gs, split);
  if (binary) prog = fromBinary(prog);
  GLuint vertex = 0, pipeline = piped ? pipelineOf(&vertex) : 0;
  const GLuint buffer = cubeBuffer();
  glEnable(GL_DEPTH_TEST);
  glClearColor(0.1f, 0.15f, 0.35f, 1.0f);
  glViewport(0, 0, WIN_W, WIN_H);
  const int glsl = !strcmp(mode, "glsl") || gs || split || binary || piped, mixed = !strcmp(mode, "mixed");
  const double start = now();
  for (int frame = 0; frames > 0 ? frame < frames : now() - start < 60.0; ++frame) {
    while (XPending(dpy)) {
      XEvent ev;
      XNextEvent(dpy, &ev);
    }
    if (frames <= 0 && exists(dir, "quit")) break;
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    float p[16], mv[16];
    cubeMatrices(p, mv, frame);
    const int use_glsl = glsl && !(frames <= 0 && exists(dir, "to-ff") && !exists(dir, "to-glsl"));
    if (use_glsl && piped) {
      drawPipeline(pipeline, vertex, buffer, p, mv);
    } else if (use_glsl) {
      drawGlsl(prog, buffer, p, mv, split, 36, frame);
    } else {
      drawFixed(frame);
      if (mixed) {
        /* A quad (the cube's first face, 6 vertices) scaled into the lower left. */
        const float small[16] = {0.15f, 0, 0, 0, 0, 0.15f, 0, 0, 0, 0, 0.15f, 0, -0.8f, -0.75f, 0, 1};
        const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        drawGlsl(prog, buffer, identity, small, 0, 6, frame);
      }
    }
    glXSwapBuffers(dpy, win);
    if (frame == read) {
      glFinish();
      printf("frame %d hash %016llx\n", frame, hashWindow(dpy, win));
    }
    if (frames <= 0) usleep(10000);
  }
  printf("glGetError: 0x%04x\n", glGetError());
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, win);
  XFree(vi);
  XCloseDisplay(dpy);
  return 0;
}
