/* app_textured: textured fixed-function drawing, for the texture mirror
 * (intercept/textures.h) and passthrough's texture environments.
 *
 * 128x96 OSMesa RGBA, glFrustum (app_frustum), depth test on. Textures:
 *   T1 = 5x3 GL_RGB checker, uploaded with GL_UNPACK_ALIGNMENT 1 and
 *        GL_UNPACK_ROW_LENGTH 7 from a wider image (columns 0..4 of rows
 *        0..2), GL_NEAREST, GL_CLAMP_TO_EDGE; texel (s, t) is
 *        ((s + t) % 2 ? (230, 40, 40) : (40, 40, 230)) in frame 0; before
 *        frame 1, glTexSubImage2D sets texel (2, 1) to (40, 230, 40).
 *   T2 = 4x4 GL_LUMINANCE ramp (texel (s, t) = 40 + 50 * s + 5 * t), GL_NEAREST, GL_REPEAT.
 *   T3 = 4x4 GL_RGBA with alpha 255 where (s + t) is even, else 0, colour (250, 250, 60).
 * Frame (drawn twice, glFinish after each):
 *   quad A at z = -2, x in [-1.1, -0.1], y in [-0.5, 0.5], T1, GL_MODULATE,
 *          colour (1, 0.8, 0.6);
 *   quad B at z = -2, x in [0.1, 1.1], T2, GL_REPLACE, colour (0.2, 0.2, 0.2)
 *          (ignored by REPLACE for the colour);
 *   quad C at z = -1.5, x in [-0.3, 0.3], y in [-0.9, -0.3], T3, GL_MODULATE,
 *          alpha test GL_GREATER 0.5 (holes where alpha is 0);
 *   quad D at z = -2.5 behind them all, untextured grey (0.5, 0.5, 0.5);
 *   quad E at z = -2, x in [-1.2, -0.6], y in [0.55, 0.95], T1 with texel
 *          coordinates (0..5, 0..3) scaled by the texture matrix;
 *   quad F at z = -1.9 over B, green at alpha 0.5, blended with
 *          glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA).
 * Checkpoints: "setup", "frame0", "subimage", "frame1"; all 0x0000.
 */
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <stdio.h>
#include <string.h>

#include "common.h"

static void quad(float x0, float x1, float y0, float y1, float z) {
  glBegin(GL_QUADS);
  glTexCoord2f(0, 0); glVertex3f(x0, y0, z);
  glTexCoord2f(1, 0); glVertex3f(x1, y0, z);
  glTexCoord2f(1, 1); glVertex3f(x1, y1, z);
  glTexCoord2f(0, 1); glVertex3f(x0, y1, z);
  glEnd();
}

static void parameters(GLint wrap) {
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
}

static void textures(GLuint t[3]) {
  unsigned char checker[3 * 7 * 3]; /* rows of 7 texels, 5 used */
  unsigned char ramp[16], spots[16 * 4];
  int s, r;
  memset(checker, 0, sizeof checker);
  for (r = 0; r < 3; ++r)
    for (s = 0; s < 5; ++s) {
      unsigned char* p = checker + (r * 7 + s) * 3;
      const int red = (s + r) % 2;
      p[0] = red ? 230 : 40;
      p[1] = 40;
      p[2] = red ? 40 : 230;
    }
  for (r = 0; r < 4; ++r)
    for (s = 0; s < 4; ++s) {
      ramp[r * 4 + s] = (unsigned char)(40 + 50 * s + 5 * r);
      spots[(r * 4 + s) * 4 + 0] = 250;
      spots[(r * 4 + s) * 4 + 1] = 250;
      spots[(r * 4 + s) * 4 + 2] = 60;
      spots[(r * 4 + s) * 4 + 3] = (s + r) % 2 ? 0 : 255;
    }
  glGenTextures(3, t);
  glBindTexture(GL_TEXTURE_2D, t[0]);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 7);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, 5, 3, 0, GL_RGB, GL_UNSIGNED_BYTE, checker);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  parameters(GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, t[1]);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_LUMINANCE, 4, 4, 0, GL_LUMINANCE, GL_UNSIGNED_BYTE, ramp);
  parameters(GL_REPEAT);
  glBindTexture(GL_TEXTURE_2D, t[2]);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 4, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, spots);
  parameters(GL_REPEAT);
  glBindTexture(GL_TEXTURE_2D, 0);
}

static void frame(const GLuint t[3]) {
  glClearColor(0.1f, 0.1f, 0.15f, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glColor3f(0.5f, 0.5f, 0.5f);
  quad(-2, 2, -1.5f, 1.5f, -2.5f);
  glEnable(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, t[0]);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glColor3f(1, 0.8f, 0.6f);
  quad(-1.1f, -0.1f, -0.5f, 0.5f, -2);
  glBindTexture(GL_TEXTURE_2D, t[1]);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  glColor3f(0.2f, 0.2f, 0.2f);
  quad(0.1f, 1.1f, -0.5f, 0.5f, -2);
  glBindTexture(GL_TEXTURE_2D, t[2]);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glEnable(GL_ALPHA_TEST);
  glAlphaFunc(GL_GREATER, 0.5f);
  glColor3f(1, 1, 1);
  quad(-0.3f, 0.3f, -0.9f, -0.3f, -1.5f);
  glDisable(GL_ALPHA_TEST);
  /* E: the checker with texel coordinates through the texture matrix. */
  glBindTexture(GL_TEXTURE_2D, t[0]);
  glMatrixMode(GL_TEXTURE);
  glScalef(1.0f / 5, 1.0f / 3, 1);
  glMatrixMode(GL_MODELVIEW);
  glBegin(GL_QUADS);
  glTexCoord2f(0, 0); glVertex3f(-1.2f, 0.55f, -2);
  glTexCoord2f(5, 0); glVertex3f(-0.6f, 0.55f, -2);
  glTexCoord2f(5, 3); glVertex3f(-0.6f, 0.95f, -2);
  glTexCoord2f(0, 3); glVertex3f(-1.2f, 0.95f, -2);
  glEnd();
  glMatrixMode(GL_TEXTURE);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glDisable(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, 0);
  /* F: half-transparent green over B, separate blend factors. */
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glColor4f(0.1f, 0.9f, 0.3f, 0.5f);
  quad(0.5f, 1.2f, -0.2f, 0.8f, -1.9f);
  glDisable(GL_BLEND);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  GLuint t[3];
  const unsigned char green[3] = {40, 230, 40};
  app_create(&app, APP_W, APP_H, NULL);
  app_frustum(APP_W, APP_H);
  glEnable(GL_DEPTH_TEST);
  textures(t);
  app_check("setup");
  frame(t);
  app_check("frame0");
  app_finish_frame();
  glBindTexture(GL_TEXTURE_2D, t[0]);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 2, 1, 1, 1, GL_RGB, GL_UNSIGNED_BYTE, green);
  glBindTexture(GL_TEXTURE_2D, 0);
  app_check("subimage");
  frame(t);
  app_check("frame1");
  app_finish_frame();
  return app_write_ppm(out, app.buffer, APP_W, APP_H, APP_W * 4, 0) != 0;
}
