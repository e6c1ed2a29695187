#include "common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char* app_output_path(int argc, char** argv) {
  if (argc < 2 || !argv[1][0]) {
    fprintf(stderr, "usage: %s OUT.ppm\n", argc > 0 ? argv[0] : "app");
    exit(2);
  }
  return argv[1];
}

GLenum app_check(const char* checkpoint) {
  GLenum e = glGetError();
  printf("glGetError %s: 0x%04x\n", checkpoint, (unsigned)e);
  fflush(stdout);
  return e;
}

int app_write_ppm(const char* path, const unsigned char* pixels, int w, int h, int stride, int rgb) {
  FILE* f = fopen(path, "wb");
  if (!f) {
    perror(path);
    return 1;
  }
  fprintf(f, "P6\n%d %d\n255\n", w, h);
  unsigned char* row = malloc((size_t)w * 3);
  if (!row) {
    fclose(f);
    return 1;
  }
  int ok = 1;
  for (int y = h - 1; y >= 0 && ok; --y) {
    const unsigned char* src = pixels + (size_t)y * (size_t)stride;
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = src + (size_t)x * (rgb ? 3 : 4);
      row[x * 3 + 0] = p[0];
      row[x * 3 + 1] = p[1];
      row[x * 3 + 2] = p[2];
    }
    ok = fwrite(row, 3, (size_t)w, f) == (size_t)w;
  }
  free(row);
  if (fclose(f) != 0) ok = 0;
  if (!ok) fprintf(stderr, "%s: write error\n", path);
  return ok ? 0 : 1;
}

void app_finish_frame(void) { glFinish(); }

void app_ortho_pixels(int w, int h) {
  glViewport(0, 0, w, h);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, w, 0, h, -100, 100);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
}

void app_frustum(int w, int h) {
  const double aspect = (double)w / (double)h;
  glViewport(0, 0, w, h);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-0.1 * aspect, 0.1 * aspect, -0.1, 0.1, 0.2, 50);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
}

#ifndef APP_NO_OSMESA
void app_create(AppContext* app, int w, int h, OSMesaContext share) {
  memset(app, 0, sizeof *app);
  app->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, share);
  if (!app->ctx) {
    fprintf(stderr, "OSMesaCreateContextExt failed\n");
    exit(1);
  }
  app->w = w;
  app->h = h;
  app->buffer = calloc((size_t)w * (size_t)h, 4);
  if (!app->buffer) {
    fprintf(stderr, "out of memory\n");
    exit(1);
  }
  app_make_current(app);
}

void app_make_current(AppContext* app) {
  if (!OSMesaMakeCurrent(app->ctx, app->buffer, GL_UNSIGNED_BYTE, app->w, app->h)) {
    fprintf(stderr, "OSMesaMakeCurrent failed\n");
    exit(1);
  }
}

int app_write_buffer(const AppContext* app, const char* path) {
  return app_write_ppm(path, app->buffer, app->w, app->h, app->w * 4, 0);
}

void app_destroy(AppContext* app) {
  if (app->ctx) OSMesaDestroyContext(app->ctx);
  free(app->buffer);
  memset(app, 0, sizeof *app);
}
#endif
