/* A fake libGL.so.1 that records every call it receives, so the layer's
 * dispatch can be tested without a GL implementation (after libepoxy's
 * test/dlwrap.c). It exports a handful of GL and GLX entry points with the
 * real prototypes' ABI, plus fakegl_log() to read the record. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#define EXPORT __attribute__((visibility("default")))

static char g_log[1 << 16];
static size_t g_len;

static void record(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(g_log + g_len, sizeof g_log - g_len, fmt, ap);
  va_end(ap);
  if (n > 0 && g_len + (size_t)n + 1 < sizeof g_log) {
    g_len += (size_t)n;
    g_log[g_len++] = '\n';
    g_log[g_len] = 0;
  }
}

EXPORT const char* fakegl_log(void) { return g_log; }
EXPORT void fakegl_clear(void) { g_len = 0; g_log[0] = 0; }

EXPORT void glBegin(unsigned mode) { record("glBegin %u", mode); }
EXPORT void glEnd(void) { record("glEnd"); }
EXPORT void glVertex3f(float x, float y, float z) { record("glVertex3f %g %g %g", x, y, z); }
EXPORT void glColor4ub(unsigned char r, unsigned char g, unsigned char b, unsigned char a) {
  record("glColor4ub %u %u %u %u", r, g, b, a);
}
EXPORT void glClear(unsigned mask) { record("glClear 0x%x", mask); }
EXPORT void glFlush(void) { record("glFlush"); }
EXPORT void glActiveTexture(unsigned t) { record("glActiveTexture 0x%x", t); }
EXPORT void glActiveTextureARB(unsigned t) { record("glActiveTextureARB 0x%x", t); }
EXPORT void glFinish(void) { record("glFinish"); }
EXPORT unsigned glGetError(void) { record("glGetError"); return 0x0502; }
EXPORT void glGetIntegerv(unsigned pname, int* v) {
  record("glGetIntegerv 0x%x", pname);
  if (pname == 0x0BA2) { v[0] = 0; v[1] = 0; v[2] = 320; v[3] = 200; }
}
EXPORT void glGetBooleanv(unsigned pname, unsigned char* v) { record("glGetBooleanv 0x%x", pname); *v = 1; }
/* Not in the registry: lookups must hand back this very pointer. */
EXPORT void glRestyleFakeOnly(int x) { record("glRestyleFakeOnly %d", x); }

typedef void (*Proc)(void);
EXPORT int glXMakeCurrent(void* dpy, unsigned long drawable, void* ctx) {
  record("glXMakeCurrent %lu %p", drawable, ctx);
  return 1;
}
EXPORT void glXSwapBuffers(void* dpy, unsigned long drawable) { record("glXSwapBuffers %lu", drawable); }
EXPORT Proc glXGetProcAddressARB(const unsigned char* name) {
  record("glXGetProcAddressARB %s", (const char*)name);
  static const struct { const char* name; Proc fn; } kTable[] = {
      {"glBegin", (Proc)glBegin}, {"glEnd", (Proc)glEnd}, {"glVertex3f", (Proc)glVertex3f},
      {"glClear", (Proc)glClear}, {"glFlush", (Proc)glFlush}, {"glRestyleFakeOnly", (Proc)glRestyleFakeOnly},
      {"glXSwapBuffers", (Proc)glXSwapBuffers}, {"glActiveTextureARB", (Proc)glActiveTextureARB},
  };
  for (size_t i = 0; i < sizeof kTable / sizeof kTable[0]; ++i)
    if (strcmp(kTable[i].name, (const char*)name) == 0) return kTable[i].fn;
  return NULL;
}
EXPORT Proc glXGetProcAddress(const unsigned char* name) { return glXGetProcAddressARB(name); }
