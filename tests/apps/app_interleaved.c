/* app_interleaved: glInterleavedArrays with many formats, drawn with
 * glDrawArrays and glDrawElements.
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview identity.
 * Cell (c, r) of a 4x4 grid has its origin at (32c + 4, 74 - 24r).
 *
 * ONE frame (glFinish); every part is source "client_array".
 *   part  format               draw                               segs tris verts
 *   I1    GL_V2F               DrawArrays TRIANGLES 3               -    1    3
 *   I2    GL_V3F               DrawArrays QUADS 4                   -    2    4
 *   I3    GL_C4UB_V2F          DrawArrays LINE_LOOP 4               4    -    4
 *   I4    GL_C4UB_V3F          DrawArrays TRIANGLE_STRIP 4          -    2    4
 *   I5    GL_C3F_V3F           DrawArrays TRIANGLE_FAN 4            -    2    4
 *   I6    GL_N3F_V3F (lit)     DrawArrays TRIANGLES 6               -    2    6
 *   I7    GL_C4F_N3F_V3F (lit, glColorMaterial)
 *                              DrawArrays TRIANGLES 3               -    1    3
 *   I8    GL_T2F_V3F           DrawElements TRIANGLES 6 ubyte
 *                              {0,1,2, 2,1,3}                       -    2    4
 *   I9    GL_T2F_C4UB_V3F      DrawArrays TRIANGLE_STRIP 4          -    2    4
 *   I10   GL_T2F_C3F_V3F       DrawArrays LINES 4                   2    -    4
 *   I11   GL_T2F_N3F_V3F (lit) DrawArrays QUADS 4                   -    2    4
 *   I12   GL_T2F_C4F_N3F_V3F   DrawElements TRIANGLE_FAN 5 ushort
 *         (lit, colour mat.)   {4,0,1,2,3}                          -    3    5
 *   I13   GL_T4F_C4F_N3F_V4F   DrawArrays TRIANGLES 3 (w = 2)       -    1    3
 *   I14   GL_C3F_V3F with an explicit stride of 32 bytes (padding)
 *                              DrawArrays TRIANGLE_STRIP 4          -    2    4
 *   ---------------------------------------------------------------------
 *   frame 0 total: 0 points, 6 segments, 22 triangles, 56 vertices
 *
 * Lighting is on for I6, I7, I11 and I12 (GL_COLOR_MATERIAL for I7, I12).
 * Concrete values:
 *   - I1 first vertex (4, 74, 0, 1)
 *   - I4 first vertex (36, 50, 0, 1), colour ubyte (255, 51, 0, 255) = (1, 0.2, 0, 1)
 *   - I12 centre vertex (48, 36, 0, 1): texcoord (0.5, 0.5, 0, 1),
 *     colour (1, 1, 1, 1), normal (0, 0, 1)
 *   - I13 first vertex position (136, 4, 0, 2), texcoord (0.1, 0.2, 0.3, 0.4)
 * Checkpoints: "setup", "plain", "lit", "textured", "end"; all 0x0000.
 */
#include "common.h"

#include <stdio.h>

#define CX(c) ((c) * 32 + 4)
#define CY(r) ((3 - (r)) * 24 + 2)

typedef struct { GLubyte c[4]; GLfloat v[2]; } C4UB_V2F;
typedef struct { GLubyte c[4]; GLfloat v[3]; } C4UB_V3F;
typedef struct { GLfloat c[3]; GLfloat v[3]; } C3F_V3F;
typedef struct { GLfloat n[3]; GLfloat v[3]; } N3F_V3F;
typedef struct { GLfloat c[4]; GLfloat n[3]; GLfloat v[3]; } C4F_N3F_V3F;
typedef struct { GLfloat t[2]; GLfloat v[3]; } T2F_V3F;
typedef struct { GLfloat t[2]; GLubyte c[4]; GLfloat v[3]; } T2F_C4UB_V3F;
typedef struct { GLfloat t[2]; GLfloat c[3]; GLfloat v[3]; } T2F_C3F_V3F;
typedef struct { GLfloat t[2]; GLfloat n[3]; GLfloat v[3]; } T2F_N3F_V3F;
typedef struct { GLfloat t[2]; GLfloat c[4]; GLfloat n[3]; GLfloat v[3]; } T2F_C4F_N3F_V3F;
typedef struct { GLfloat t[4]; GLfloat c[4]; GLfloat n[3]; GLfloat v[4]; } T4F_C4F_N3F_V4F;
typedef struct { GLfloat c[3]; GLfloat v[3]; GLfloat pad[2]; } C3F_V3F_PADDED; /* 32 bytes */

static void plain(void) {
  static const GLfloat i1[3][2] = {{CX(0), CY(0)}, {CX(0) + 24, CY(0)}, {CX(0) + 12, CY(0) + 20}};
  glColor3f(0.9f, 0.9f, 0.9f);
  glInterleavedArrays(GL_V2F, 0, i1);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  static const GLfloat i2[4][3] = {{CX(1), CY(0), 0}, {CX(1) + 24, CY(0), 0},
                                   {CX(1) + 20, CY(0) + 20, 0}, {CX(1) + 4, CY(0) + 20, 0}};
  glColor3f(0.3f, 0.6f, 0.9f);
  glInterleavedArrays(GL_V3F, 0, i2);
  glDrawArrays(GL_QUADS, 0, 4);

  static const C4UB_V2F i3[4] = {
      {{255, 0, 0, 255}, {CX(2), CY(0)}},       {{0, 255, 0, 255}, {CX(2) + 24, CY(0)}},
      {{0, 0, 255, 255}, {CX(2) + 24, CY(0) + 20}}, {{255, 255, 0, 255}, {CX(2), CY(0) + 20}},
  };
  glInterleavedArrays(GL_C4UB_V2F, 0, i3);
  glDrawArrays(GL_LINE_LOOP, 0, 4);

  static const C4UB_V3F i4[4] = {
      {{255, 51, 0, 255}, {CX(1), CY(1), 0}},        {{255, 200, 0, 255}, {CX(1), CY(1) + 20, 0}},
      {{0, 200, 255, 255}, {CX(1) + 24, CY(1), 0}}, {{0, 51, 255, 255}, {CX(1) + 24, CY(1) + 20, 0}},
  };
  /* I4 goes to cell (1, 1) and I3 to (2, 0); I5 to (3, 0). */
  glInterleavedArrays(GL_C4UB_V3F, 0, i4);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);

  static const C3F_V3F i5[4] = {
      {{1, 1, 1}, {CX(3) + 12, CY(0) + 10, 0}}, {{1, 0, 0.5f}, {CX(3) + 24, CY(0), 0}},
      {{0.5f, 1, 0}, {CX(3) + 12, CY(0) + 20, 0}}, {{0, 0.5f, 1}, {CX(3), CY(0) + 4, 0}},
  };
  glInterleavedArrays(GL_C3F_V3F, 0, i5);
  glDrawArrays(GL_TRIANGLE_FAN, 0, 4);

  static const C3F_V3F_PADDED i14[4] = {
      {{0.9f, 0.3f, 0.3f}, {CX(0), CY(1), 0}, {0, 0}},      {{0.9f, 0.9f, 0.3f}, {CX(0), CY(1) + 20, 0}, {0, 0}},
      {{0.3f, 0.9f, 0.3f}, {CX(0) + 24, CY(1), 0}, {0, 0}}, {{0.3f, 0.3f, 0.9f}, {CX(0) + 24, CY(1) + 20, 0}, {0, 0}},
  };
  glInterleavedArrays(GL_C3F_V3F, sizeof(C3F_V3F_PADDED), i14);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

static void lit(void) {
  static const N3F_V3F i6[6] = {
      {{0, 0, 1}, {CX(2), CY(1), 0}},         {{0.5f, 0, 0.8f}, {CX(2) + 11, CY(1), 0}},
      {{0, 0.5f, 0.8f}, {CX(2), CY(1) + 20, 0}}, {{-0.5f, 0, 0.8f}, {CX(2) + 24, CY(1), 0}},
      {{0, -0.5f, 0.8f}, {CX(2) + 24, CY(1) + 20, 0}}, {{0, 0, 1}, {CX(2) + 13, CY(1) + 20, 0}},
  };
  glEnable(GL_LIGHTING);
  glInterleavedArrays(GL_N3F_V3F, 0, i6);
  glDrawArrays(GL_TRIANGLES, 0, 6);

  static const C4F_N3F_V3F i7[3] = {
      {{1, 0.2f, 0.2f, 1}, {0, 0, 1}, {CX(3), CY(1), 0}},
      {{0.2f, 1, 0.2f, 1}, {0, 0, 1}, {CX(3) + 24, CY(1), 0}},
      {{0.2f, 0.2f, 1, 1}, {0, 0, 1}, {CX(3) + 12, CY(1) + 20, 0}},
  };
  glEnable(GL_COLOR_MATERIAL);
  glInterleavedArrays(GL_C4F_N3F_V3F, 0, i7);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_COLOR_MATERIAL);

  static const T2F_N3F_V3F i11[4] = {
      {{0, 0}, {-0.4f, -0.4f, 0.8f}, {CX(2), CY(2), 0}},      {{1, 0}, {0.4f, -0.4f, 0.8f}, {CX(2) + 24, CY(2), 0}},
      {{1, 1}, {0.4f, 0.4f, 0.8f}, {CX(2) + 24, CY(2) + 20, 0}}, {{0, 1}, {-0.4f, 0.4f, 0.8f}, {CX(2), CY(2) + 20, 0}},
  };
  glInterleavedArrays(GL_T2F_N3F_V3F, 0, i11);
  glDrawArrays(GL_QUADS, 0, 4);

  static const T2F_C4F_N3F_V3F i12[5] = {
      {{0, 0.5f}, {1, 0.5f, 0, 1}, {-0.5f, 0, 0.8f}, {CX(1), CY(2) + 10, 0}},
      {{0.5f, 0}, {0, 1, 0.5f, 1}, {0, -0.5f, 0.8f}, {CX(1) + 12, CY(2), 0}},
      {{1, 0.5f}, {0.5f, 0, 1, 1}, {0.5f, 0, 0.8f}, {CX(1) + 24, CY(2) + 10, 0}},
      {{0.5f, 1}, {1, 1, 0, 1}, {0, 0.5f, 0.8f}, {CX(1) + 12, CY(2) + 20, 0}},
      {{0.5f, 0.5f}, {1, 1, 1, 1}, {0, 0, 1}, {CX(1) + 12, CY(2) + 10, 0}}, /* centre (48, 36) */
  };
  static const GLushort fan[5] = {4, 0, 1, 2, 3};
  glEnable(GL_COLOR_MATERIAL);
  glInterleavedArrays(GL_T2F_C4F_N3F_V3F, 0, i12);
  glDrawElements(GL_TRIANGLE_FAN, 5, GL_UNSIGNED_SHORT, fan);
  glDisable(GL_COLOR_MATERIAL);
  glDisable(GL_LIGHTING);
}

static void textured(void) {
  static const T2F_V3F i8[4] = {
      {{0, 0}, {CX(0), CY(2), 0}}, {{1, 0}, {CX(0) + 24, CY(2), 0}},
      {{0, 1}, {CX(0), CY(2) + 20, 0}}, {{1, 1}, {CX(0) + 24, CY(2) + 20, 0}},
  };
  static const GLubyte quad[6] = {0, 1, 2, 2, 1, 3};
  glColor3f(0.8f, 0.5f, 0.8f);
  glInterleavedArrays(GL_T2F_V3F, 0, i8);
  glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_BYTE, quad);

  static const T2F_C4UB_V3F i9[4] = {
      {{0, 0}, {255, 128, 128, 255}, {CX(3), CY(2), 0}},      {{0, 1}, {128, 255, 128, 255}, {CX(3), CY(2) + 20, 0}},
      {{1, 0}, {128, 128, 255, 255}, {CX(3) + 24, CY(2), 0}}, {{1, 1}, {255, 255, 128, 255}, {CX(3) + 24, CY(2) + 20, 0}},
  };
  glInterleavedArrays(GL_T2F_C4UB_V3F, 0, i9);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);

  static const T2F_C3F_V3F i10[4] = {
      {{0, 0}, {1, 1, 1}, {CX(0), CY(3) + 2, 0}},  {{1, 0}, {1, 0.4f, 0.4f}, {CX(0) + 24, CY(3) + 18, 0}},
      {{0, 1}, {0.4f, 1, 0.4f}, {CX(0), CY(3) + 18, 0}}, {{1, 1}, {0.4f, 0.4f, 1}, {CX(0) + 24, CY(3) + 2, 0}},
  };
  glInterleavedArrays(GL_T2F_C3F_V3F, 0, i10);
  glDrawArrays(GL_LINES, 0, 4);

  static const T4F_C4F_N3F_V4F i13[3] = {
      {{0.1f, 0.2f, 0.3f, 0.4f}, {1, 0.6f, 0.2f, 1}, {0, 0, 1}, {2.0f * CX(2), 2.0f * CY(3), 0, 2}},
      {{0.5f, 0.6f, 0.7f, 0.8f}, {0.2f, 1, 0.6f, 1}, {0, 0, 1}, {2.0f * (CX(2) + 24), 2.0f * CY(3), 0, 2}},
      {{0.9f, 1.0f, 1.1f, 1.2f}, {0.6f, 0.2f, 1, 1}, {0, 0, 1}, {2.0f * (CX(2) + 12), 2.0f * (CY(3) + 20), 0, 2}},
  };
  glInterleavedArrays(GL_T4F_C4F_N3F_V4F, 0, i13);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.12f, 0.1f, 0.1f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  {
    const GLfloat light_pos[4] = {0.2f, 0.4f, 1.0f, 0.0f};
    const GLfloat diffuse[4] = {1.0f, 0.8f, 0.5f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  }
  app_check("setup");
  plain();
  app_check("plain");
  lit();
  app_check("lit");
  textured();
  app_check("textured");
  app_finish_frame();
  app_check("end");
  int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc;
}
