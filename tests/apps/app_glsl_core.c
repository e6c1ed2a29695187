/* app_glsl_core: an OpenGL 3.3 core-profile program (glXCreateContextAttribsARB)
 * for the tests of the capture after the vertex stage
 * (tests/e2e/glsl_e2e_test.cpp). An Xlib window "app_glsl_core" of 200x150.
 *
 * One program; its matrices in a uniform block (std140: projection, then
 * model-view), a per-instance offset from gl_InstanceID. Every frame, into
 * a vertex array object with an element buffer:
 *   1. a cube, glDrawElements (unsigned short indices): 12 triangles;
 *   2. two more cubes, glDrawElementsInstancedBaseVertex (a second copy of
 *      the vertices after the first, base vertex 8), instances 0 and 1
 *      moved by +3 and +6 along x: 24 triangles;
 *   3. two quads as one triangle strip with a primitive restart between
 *      them (index 0xffff): 4 triangles;
 *   4. one triangle, glDrawArrays, while a GL_PRIMITIVES_GENERATED query
 *      counts it (restyle leaves such draws uncaptured: its own draw would
 *      count);
 *   5. where the context is OpenGL 4.2 or later (Mesa gives 4.5 for the
 *      3.3 asked), the cube's second copy again, glDrawElementsIndirect from
 *      a GL_DRAW_INDIRECT_BUFFER (36 indices, one instance, base vertex 8,
 *      base instance 1): instance 0, moved by +3: 12 triangles;
 * the program's own transform feedback captures draw 1's gl_Position into
 * its buffer. After the
 * frame it prints "frame F feedback H primitives N" (H: FNV-1a of its
 * feedback buffer, read with glGetBufferSubData), and at the end
 * "indirect: yes|no" (whether draw 5 was made) and "glGetError: 0x%04x".
 * The camera turns 3 degrees a frame.
 *
 * usage: app_glsl_core FRAMES
 */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>
#include <GL/glxext.h>
#include <X11/Xlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIN_W 200
#define WIN_H 150

static const char* kVertex =
    "#version 330 core\n"
    "layout(std140) uniform Camera { mat4 projection; mat4 modelview; };\n"
    "layout(location = 0) in vec3 position;\n"
    "out vec3 v_colour;\n"
    "void main() {\n"
    "  vec3 p = position + vec3(3.0 * float(gl_InstanceID + (gl_VertexID >= 8 ? 1 : 0)), 0.0, 0.0);\n"
    "  v_colour = position * 0.5 + 0.5;\n"
    "  gl_Position = projection * (modelview * vec4(p, 1.0));\n"
    "}\n";
static const char* kFragment =
    "#version 330 core\n"
    "in vec3 v_colour;\n"
    "out vec4 colour;\n"
    "void main() { colour = vec4(v_colour, 1.0); }\n";

static GLuint compile(GLenum kind, const char* source) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, NULL);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, NULL, log);
    fprintf(stderr, "app_glsl_core: shader: %s\n", log);
    exit(1);
  }
  return s;
}

/* The camera of frame f: a perspective projection and a model-view (column-major). */
static void camera(int f, float* out) {
  const float n = 1, far = 50, aspect = (float)WIN_W / (float)WIN_H, t = 1.0f / tanf(0.5f * 50.0f * 3.14159265f / 180.0f);
  float* p = out;
  memset(p, 0, 16 * sizeof(float));
  p[0] = t / aspect;
  p[5] = t;
  p[10] = -(far + n) / (far - n);
  p[11] = -1;
  p[14] = -2 * far * n / (far - n);
  float* mv = out + 16;
  const float a = 3.0f * (float)f * 3.14159265f / 180.0f, c = cosf(a), s = sinf(a);
  memset(mv, 0, 16 * sizeof(float));
  mv[0] = c;
  mv[2] = -s;
  mv[5] = 1;
  mv[8] = s;
  mv[10] = c;
  mv[12] = -1.5f;
  mv[13] = -0.5f;
  mv[14] = -14;
  mv[15] = 1;
}

int main(int argc, char** argv) {
  const int frames = argc > 1 ? atoi(argv[1]) : 5;
  Display* dpy = XOpenDisplay(NULL);
  if (!dpy) {
    fprintf(stderr, "app_glsl_core: cannot open display\n");
    return 1;
  }
  static const int fb_attribs[] = {GLX_X_RENDERABLE, True, GLX_DRAWABLE_TYPE, GLX_WINDOW_BIT, GLX_RENDER_TYPE,
                                   GLX_RGBA_BIT, GLX_DOUBLEBUFFER, True, GLX_DEPTH_SIZE, 16, None};
  int n = 0;
  GLXFBConfig* configs = glXChooseFBConfig(dpy, DefaultScreen(dpy), fb_attribs, &n);
  if (!configs || n == 0) {
    fprintf(stderr, "app_glsl_core: no framebuffer configuration\n");
    return 1;
  }
  XVisualInfo* vi = glXGetVisualFromFBConfig(dpy, configs[0]);
  Window root = RootWindow(dpy, vi->screen);
  XSetWindowAttributes swa;
  swa.colormap = XCreateColormap(dpy, root, vi->visual, AllocNone);
  swa.border_pixel = 0;
  swa.event_mask = StructureNotifyMask;
  Window win = XCreateWindow(dpy, root, 40, 40, WIN_W, WIN_H, 0, vi->depth, InputOutput, vi->visual,
                             CWBorderPixel | CWColormap | CWEventMask, &swa);
  XStoreName(dpy, win, "app_glsl_core");
  XMapWindow(dpy, win);
  PFNGLXCREATECONTEXTATTRIBSARBPROC create =
      (PFNGLXCREATECONTEXTATTRIBSARBPROC)glXGetProcAddressARB((const GLubyte*)"glXCreateContextAttribsARB");
  static const int ctx_attribs[] = {GLX_CONTEXT_MAJOR_VERSION_ARB, 3, GLX_CONTEXT_MINOR_VERSION_ARB, 3,
                                    GLX_CONTEXT_PROFILE_MASK_ARB, GLX_CONTEXT_CORE_PROFILE_BIT_ARB, None};
  GLXContext ctx = create ? create(dpy, configs[0], NULL, True, ctx_attribs) : NULL;
  if (!ctx || !glXMakeCurrent(dpy, win, ctx)) {
    fprintf(stderr, "app_glsl_core: cannot create a 3.3 core context\n");
    return 1;
  }

  GLuint prog = glCreateProgram();
  glAttachShader(prog, compile(GL_VERTEX_SHADER, kVertex));
  glAttachShader(prog, compile(GL_FRAGMENT_SHADER, kFragment));
  const char* varyings[] = {"gl_Position"};
  glTransformFeedbackVaryings(prog, 1, varyings, GL_INTERLEAVED_ATTRIBS);
  glLinkProgram(prog);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    fprintf(stderr, "app_glsl_core: the program does not link\n");
    return 1;
  }
  glUniformBlockBinding(prog, glGetUniformBlockIndex(prog, "Camera"), 2);

  /* Vertices: the cube's 8 corners, again (for base vertex 8), then two quads (16..23). */
  float v[24 * 3];
  for (int i = 0; i < 8; ++i) {
    v[3 * i] = (i & 1) ? 1.0f : -1.0f;
    v[3 * i + 1] = (i & 2) ? 1.0f : -1.0f;
    v[3 * i + 2] = (i & 4) ? 1.0f : -1.0f;
  }
  memcpy(v + 24, v, 24 * sizeof(float));
  for (int q = 0; q < 2; ++q)
    for (int k = 0; k < 4; ++k) {
      float* p = v + 3 * (16 + 4 * q + k);
      p[0] = -4.0f + (float)(k & 1);
      p[1] = (float)(k >> 1) + 1.5f * (float)q;
      p[2] = 0;
    }
  static const GLushort cube[36] = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                                    2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  static const GLushort strips[9] = {16, 17, 18, 19, 0xffff, 20, 21, 22, 23};
  GLushort indices[45];
  memcpy(indices, cube, sizeof cube);
  memcpy(indices + 36, strips, sizeof strips);
  GLuint vao, vbo, ebo, ubo, feedback_buffer, query;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof v, v, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, 0);
  glGenBuffers(1, &ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof indices, indices, GL_STATIC_DRAW);
  glGenBuffers(1, &ubo);
  glBindBufferBase(GL_UNIFORM_BUFFER, 2, ubo);
  glGenBuffers(1, &feedback_buffer);
  glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, feedback_buffer);
  glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, 36 * 16, NULL, GL_STREAM_READ);
  glGenQueries(1, &query);
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  const int indirect = major > 4 || (major == 4 && minor >= 2);
  GLuint command_buffer = 0;
  if (indirect) {
    const GLuint command[5] = {36, 1, 0, 8, 1};  /* count, instances, first index, base vertex, base instance */
    glGenBuffers(1, &command_buffer);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, command_buffer);
    glBufferData(GL_DRAW_INDIRECT_BUFFER, sizeof command, command, GL_STATIC_DRAW);
  }
  glEnable(GL_DEPTH_TEST);
  glClearColor(0.1f, 0.15f, 0.35f, 1.0f);
  glViewport(0, 0, WIN_W, WIN_H);

  for (int f = 0; f < frames; ++f) {
    while (XPending(dpy)) {
      XEvent ev;
      XNextEvent(dpy, &ev);
    }
    float cam[32];
    camera(f, cam);
    glBindBuffer(GL_UNIFORM_BUFFER, ubo);
    glBufferData(GL_UNIFORM_BUFFER, sizeof cam, cam, GL_DYNAMIC_DRAW);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(prog);
    glBeginTransformFeedback(GL_TRIANGLES);
    glDrawElements(GL_TRIANGLES, 36, GL_UNSIGNED_SHORT, 0);
    glEndTransformFeedback();
    glDrawElementsInstancedBaseVertex(GL_TRIANGLES, 36, GL_UNSIGNED_SHORT, 0, 2, 8);
    glEnable(GL_PRIMITIVE_RESTART);
    glPrimitiveRestartIndex(0xffff);
    glDrawElements(GL_TRIANGLE_STRIP, 9, GL_UNSIGNED_SHORT, (const void*)(36 * sizeof(GLushort)));
    glDisable(GL_PRIMITIVE_RESTART);
    glBeginQuery(GL_PRIMITIVES_GENERATED, query);
    glDrawArrays(GL_TRIANGLES, 16, 3);
    glEndQuery(GL_PRIMITIVES_GENERATED);
    if (indirect) glDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_SHORT, 0);
    GLuint primitives = 0;
    glGetQueryObjectuiv(query, GL_QUERY_RESULT, &primitives);
    float out[36 * 4];
    glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, feedback_buffer);
    glGetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, sizeof out, out);
    unsigned long long h = 1469598103934665603ull;
    const unsigned char* b = (const unsigned char*)out;
    for (size_t i = 0; i < sizeof out; ++i) h = (h ^ b[i]) * 1099511628211ull;
    printf("frame %d feedback %016llx primitives %u\n", f, h, primitives);
    glXSwapBuffers(dpy, win);
  }
  printf("indirect: %s\n", indirect ? "yes" : "no");
  printf("glGetError: 0x%04x\n", glGetError());
  glXMakeCurrent(dpy, None, NULL);
  glXDestroyContext(dpy, ctx);
  XDestroyWindow(dpy, win);
  XFree(vi);
  XFree(configs);
  XCloseDisplay(dpy);
  return 0;
}
