/* app_procaddress: draws only through function pointers.
 *
 * Frame 0 uses pointers from OSMesaGetProcAddress("gl..."); frame 1 uses
 * pointers from dlsym(dlopen("libOSMesa.so.8"), "gl..."). Every GL call of
 * the program, setup and glFinish included, goes through the pointer table
 * of its frame (app_check's glGetError is the only direct call).
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview identity.
 * Frame f (f = 0, 1) draws in the band y = 4 + 48f .. 44 + 48f:
 *   part                                               tris verts source
 *   glBegin(GL_TRIANGLES), glColor3f(1, 0.5, 0), 3 x glVertex3f
 *     (8, y0, 0) (40, y0, 0) (24, y0 + 36, 0)           1     3  immediate
 *   client float3 array: glDrawArrays TRIANGLE_STRIP 0,4
 *     (48..80 x y0..y0+36), colour (0.2, 0.8, 1)         2     4  client_array
 *   VBO (glGenBuffers/glBindBuffer/glBufferData) float3:
 *     glDrawArrays TRIANGLES 0,3 (88..120), colour
 *     (0.6, 1, 0.3)                                      1     3  buffer_object
 *   total per frame: 0 points, 0 segments, 4 triangles, 10 vertices
 * with y0 = 4 (frame 0) and y0 = 52 (frame 1). First vertex of each frame:
 * (8, y0, 0, 1) with colour (1, 0.5, 0, 1).
 * Checkpoints: "procaddress", "frame0", "dlsym", "frame1"; all 0x0000.
 * Exit status 1 if any pointer cannot be found.
 */
#define GL_GLEXT_PROTOTYPES
#include "common.h"

#include <GL/glext.h>
#include <dlfcn.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef struct GLTable {
  void (*Viewport)(GLint, GLint, GLsizei, GLsizei);
  void (*MatrixMode)(GLenum);
  void (*LoadIdentity)(void);
  void (*Ortho)(GLdouble, GLdouble, GLdouble, GLdouble, GLdouble, GLdouble);
  void (*ClearColor)(GLfloat, GLfloat, GLfloat, GLfloat);
  void (*Clear)(GLbitfield);
  void (*Begin)(GLenum);
  void (*Color3f)(GLfloat, GLfloat, GLfloat);
  void (*Vertex3f)(GLfloat, GLfloat, GLfloat);
  void (*End)(void);
  void (*VertexPointer)(GLint, GLenum, GLsizei, const GLvoid*);
  void (*EnableClientState)(GLenum);
  void (*DisableClientState)(GLenum);
  void (*DrawArrays)(GLenum, GLint, GLsizei);
  void (*GenBuffers)(GLsizei, GLuint*);
  void (*BindBuffer)(GLenum, GLuint);
  void (*BufferData)(GLenum, GLsizeiptr, const void*, GLenum);
  void (*Finish)(void);
} GLTable;

typedef void (*AnyProc)(void);

/* Fills the table from a lookup; returns the number of names not found. */
static int fill(GLTable* t, AnyProc (*lookup)(const char*, void*), void* arg) {
  int missing = 0;
#define LOAD(member)                                    \
  do {                                                  \
    AnyProc p_ = lookup("gl" #member, arg);             \
    if (!p_) {                                          \
      fprintf(stderr, "no gl%s\n", #member);           \
      missing++;                                        \
    }                                                   \
    memcpy(&t->member, &p_, sizeof p_);                 \
  } while (0)
  LOAD(Viewport);
  LOAD(MatrixMode);
  LOAD(LoadIdentity);
  LOAD(Ortho);
  LOAD(ClearColor);
  LOAD(Clear);
  LOAD(Begin);
  LOAD(Color3f);
  LOAD(Vertex3f);
  LOAD(End);
  LOAD(VertexPointer);
  LOAD(EnableClientState);
  LOAD(DisableClientState);
  LOAD(DrawArrays);
  LOAD(GenBuffers);
  LOAD(BindBuffer);
  LOAD(BufferData);
  LOAD(Finish);
#undef LOAD
  return missing;
}

static AnyProc by_osmesa(const char* name, void* arg) {
  (void)arg;
  return (AnyProc)OSMesaGetProcAddress(name);
}

static AnyProc by_dlsym(const char* name, void* handle) {
  AnyProc p;
  void* sym = dlsym(handle, name);
  /* POSIX guarantees that dlsym's object pointer converts to a function pointer. */
  memcpy(&p, &sym, sizeof p);
  return p;
}

static void draw(const GLTable* gl, float y0, GLuint* vbo) {
  gl->Begin(GL_TRIANGLES);
  gl->Color3f(1.0f, 0.5f, 0.0f);
  gl->Vertex3f(8, y0, 0);
  gl->Vertex3f(40, y0, 0);
  gl->Vertex3f(24, y0 + 36, 0);
  gl->End();

  const GLfloat strip[4][3] = {{48, y0, 0}, {48, y0 + 36, 0}, {80, y0, 0}, {80, y0 + 36, 0}};
  gl->Color3f(0.2f, 0.8f, 1.0f);
  gl->VertexPointer(3, GL_FLOAT, 0, strip);
  gl->EnableClientState(GL_VERTEX_ARRAY);
  gl->DrawArrays(GL_TRIANGLE_STRIP, 0, 4);

  const GLfloat tri[3][3] = {{88, y0, 0}, {120, y0, 0}, {104, y0 + 36, 0}};
  gl->GenBuffers(1, vbo);
  gl->BindBuffer(GL_ARRAY_BUFFER, *vbo);
  gl->BufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
  gl->VertexPointer(3, GL_FLOAT, 0, (const GLvoid*)(uintptr_t)0);
  gl->Color3f(0.6f, 1.0f, 0.3f);
  gl->DrawArrays(GL_TRIANGLES, 0, 3);
  gl->BindBuffer(GL_ARRAY_BUFFER, 0);
  gl->DisableClientState(GL_VERTEX_ARRAY);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);

  GLTable a, b;
  if (fill(&a, by_osmesa, NULL) != 0) return 1;
  app_check("procaddress");
  a.Viewport(0, 0, APP_W, APP_H);
  a.MatrixMode(GL_PROJECTION);
  a.LoadIdentity();
  a.Ortho(0, APP_W, 0, APP_H, -100, 100);
  a.MatrixMode(GL_MODELVIEW);
  a.LoadIdentity();
  a.ClearColor(0.1f, 0.1f, 0.1f, 1.0f);
  a.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  GLuint vbo0 = 0, vbo1 = 0;
  draw(&a, 4, &vbo0);
  app_check("frame0");
  a.Finish();

  void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    fprintf(stderr, "dlopen: %s\n", dlerror());
    return 1;
  }
  if (fill(&b, by_dlsym, lib) != 0) return 1;
  app_check("dlsym");
  draw(&b, 52, &vbo1);
  app_check("frame1");
  b.Finish();

  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  dlclose(lib);
  return rc;
}
