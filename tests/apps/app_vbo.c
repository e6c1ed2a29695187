/* app_vbo: buffer objects. glGenBuffers/glBindBuffer/glBufferData/
 * glBufferSubData, glMapBuffer and glMapBufferRange (write), an element
 * array buffer, pointers that are offsets into the bound buffer, and mixed
 * sources both ways (vertices in a VBO with colours in client memory, and
 * vertices in client memory with colours in a VBO).
 *
 * 128x96 OSMesa RGBA, glOrtho(0, 128, 0, 96, -100, 100), modelview identity.
 * Cell (c, r) of a 4x4 grid has its origin at (32c + 4, 74 - 24r).
 *
 * Buffers, all filled before frame 0:
 *   POS   float2 x 10: 6 triangle vertices then 4 point vertices (glBufferData)
 *   INTER {float pos[3], normal[3]} x 4 (glBufferData NULL + glBufferSubData)
 *   IDX   GL_ELEMENT_ARRAY_BUFFER, ushort {9, 9, 0,1,2, 2,1,3}: the draw
 *         starts at byte offset 4
 *   MAPPED float2 x 5 written through glMapBuffer(GL_WRITE_ONLY)
 *   RANGE float3 x 16 allocated; entries 8..11 written through
 *         glMapBufferRange(GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_RANGE_BIT)
 *   COLORS ubyte4 x 4 (colours for the client-memory vertices of V6)
 * Between frame 0 and frame 1 only POS changes (glBufferSubData moves the 6
 * triangle vertices 2 pixels down), so POS's source version changes and the
 * others keep theirs.
 *
 * Frames 0 and 1 (glFinish each) draw the same parts:
 *   part                                                points segs tris verts source
 *   V1 POS offset 0, colours client ubyte4: DrawArrays
 *      TRIANGLES 0,6                                         -    -    2    6  buffer_object
 *   V2 POS offset 48 bytes: DrawArrays POINTS 0,4            4    -    -    4  buffer_object
 *   V3 lit, INTER (stride 24, normal at offset 12) with IDX:
 *      DrawElements TRIANGLES 6 ushort at offset 4           -    -    2    4  buffer_object
 *   V4 MAPPED: DrawArrays LINE_STRIP 0,5                     -    4    -    5  buffer_object
 *   V5 RANGE offset 96 bytes (entry 8), client ubyte
 *      indices {0,1,2,3}: DrawElements TRIANGLE_FAN 4        -    -    2    4  buffer_object
 *   V6 vertices client float2, colours from COLORS:
 *      DrawArrays TRIANGLE_STRIP 0,4                         -    -    2    4  client_array
 *   total per frame                                          4    4    8   27
 *
 * Concrete values:
 *   - V1 first vertex: frame 0 (4, 74, 0, 1), frame 1 (4, 72, 0, 1);
 *     colour client ubyte (255, 0, 0, 255) = (1, 0, 0, 1)
 *   - V2 first vertex (40, 84, 0, 1)
 *   - V3 vertex (100, 74, 0, 1) has normal (-0.4, -0.4, 0.8)
 *   - V5 vertex (48, 36, 0, 1) (the fan centre, written through glMapBufferRange)
 *   - V6 first vertex (68, 26, 0, 1), colour from the VBO (0, 255, 128, 255)
 * buffer_object batches have a non-zero source id (the vertex buffer);
 * client_array batches have id 0.
 * Checkpoints: "buffers", "frame0", "subdata", "frame1"; all 0x0000.
 */
#define GL_GLEXT_PROTOTYPES
#include "common.h"

#include <GL/glext.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define CX(c) ((c) * 32 + 4)
#define CY(r) ((3 - (r)) * 24 + 2)
#define OFFSET(n) ((const GLvoid*)(uintptr_t)(n))

enum { POS, INTER, IDX, MAPPED, RANGE, COLORS, NBUF };
static GLuint buf[NBUF];

static void fill_pos(float dy) {
  const GLfloat tri[6][2] = {
      {CX(0), CY(0) + dy},      {CX(0) + 11, CY(0) + dy},      {CX(0), CY(0) + 20 + dy},
      {CX(0) + 24, CY(0) + dy}, {CX(0) + 24, CY(0) + 20 + dy}, {CX(0) + 13, CY(0) + 20 + dy},
  };
  glBindBuffer(GL_ARRAY_BUFFER, buf[POS]);
  glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof tri, tri);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

static void make_buffers(void) {
  glGenBuffers(NBUF, buf);

  /* POS: 6 triangle vertices (filled by fill_pos) and 4 points. */
  {
    GLfloat all[10][2];
    memset(all, 0, sizeof all);
    for (int i = 0; i < 4; ++i) {
      all[6 + i][0] = (GLfloat)(CX(1) + 4 + 5 * i);
      all[6 + i][1] = (GLfloat)(CY(0) + 10);
    }
    glBindBuffer(GL_ARRAY_BUFFER, buf[POS]);
    glBufferData(GL_ARRAY_BUFFER, sizeof all, all, GL_STATIC_DRAW);
    fill_pos(0);
  }
  /* INTER: position + normal, filled with glBufferSubData. */
  {
    const GLfloat v[4][6] = {
        {CX(3), CY(0), 0, -0.4f, -0.4f, 0.8f},      {CX(3) + 24, CY(0), 0, 0.4f, -0.4f, 0.8f},
        {CX(3), CY(0) + 20, 0, -0.4f, 0.4f, 0.8f}, {CX(3) + 24, CY(0) + 20, 0, 0, 0, 1},
    };
    glBindBuffer(GL_ARRAY_BUFFER, buf[INTER]);
    glBufferData(GL_ARRAY_BUFFER, sizeof v, NULL, GL_STATIC_DRAW);
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof v / 2, v);
    glBufferSubData(GL_ARRAY_BUFFER, sizeof v / 2, sizeof v / 2, &v[2][0]);
  }
  /* IDX: two unused indices, then the quad. */
  {
    const GLushort idx[8] = {9, 9, 0, 1, 2, 2, 1, 3};
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buf[IDX]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof idx, idx, GL_STATIC_DRAW);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  }
  /* MAPPED: written through glMapBuffer. */
  {
    glBindBuffer(GL_ARRAY_BUFFER, buf[MAPPED]);
    glBufferData(GL_ARRAY_BUFFER, 5 * 2 * sizeof(GLfloat), NULL, GL_DYNAMIC_DRAW);
    GLfloat* p = glMapBuffer(GL_ARRAY_BUFFER, GL_WRITE_ONLY);
    if (p) {
      for (int i = 0; i < 5; ++i) {
        p[2 * i + 0] = (GLfloat)(CX(0) + 6 * i);
        p[2 * i + 1] = (GLfloat)(CY(1) + ((i & 1) ? 18 : 2));
      }
      glUnmapBuffer(GL_ARRAY_BUFFER);
    }
  }
  /* RANGE: 16 entries, 8..11 written through glMapBufferRange. */
  {
    glBindBuffer(GL_ARRAY_BUFFER, buf[RANGE]);
    glBufferData(GL_ARRAY_BUFFER, 16 * 3 * sizeof(GLfloat), NULL, GL_DYNAMIC_DRAW);
    GLfloat* p = glMapBufferRange(GL_ARRAY_BUFFER, 8 * 3 * sizeof(GLfloat), 4 * 3 * sizeof(GLfloat),
                                  GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_RANGE_BIT);
    if (p) {
      const GLfloat v[4][3] = {
          {CX(1) + 12, CY(2) + 10, 0}, {CX(1) + 24, CY(2), 0}, {CX(1) + 24, CY(2) + 20, 0}, {CX(1), CY(2) + 20, 0},
      };
      memcpy(p, v, sizeof v);
      glUnmapBuffer(GL_ARRAY_BUFFER);
    }
  }
  /* COLORS: colours for V6. */
  {
    const GLubyte c[4][4] = {{0, 255, 128, 255}, {255, 255, 0, 255}, {255, 0, 128, 255}, {0, 128, 255, 255}};
    glBindBuffer(GL_ARRAY_BUFFER, buf[COLORS]);
    glBufferData(GL_ARRAY_BUFFER, sizeof c, c, GL_STATIC_DRAW);
  }
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

static void draw_frame(void) {
  static const GLubyte tri_colors[6][4] = {
      {255, 0, 0, 255}, {255, 128, 0, 255}, {255, 255, 0, 255},
      {0, 255, 0, 255}, {0, 128, 255, 255}, {128, 0, 255, 255},
  };
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnableClientState(GL_VERTEX_ARRAY);

  /* V1: vertices in POS, colours in client memory. */
  glBindBuffer(GL_ARRAY_BUFFER, buf[POS]);
  glVertexPointer(2, GL_FLOAT, 0, OFFSET(0));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, tri_colors);
  glEnableClientState(GL_COLOR_ARRAY);
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glDisableClientState(GL_COLOR_ARRAY);

  /* V2: the points further into POS. */
  glColor3f(1, 1, 1);
  glPointSize(3);
  glBindBuffer(GL_ARRAY_BUFFER, buf[POS]);
  glVertexPointer(2, GL_FLOAT, 0, OFFSET(6 * 2 * sizeof(GLfloat)));
  glDrawArrays(GL_POINTS, 0, 4);
  glPointSize(1);

  /* V3: interleaved INTER with the element array buffer, lit. */
  glEnable(GL_LIGHTING);
  glBindBuffer(GL_ARRAY_BUFFER, buf[INTER]);
  glVertexPointer(3, GL_FLOAT, 6 * sizeof(GLfloat), OFFSET(0));
  glNormalPointer(GL_FLOAT, 6 * sizeof(GLfloat), OFFSET(3 * sizeof(GLfloat)));
  glEnableClientState(GL_NORMAL_ARRAY);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buf[IDX]);
  glDrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_SHORT, OFFSET(2 * sizeof(GLushort)));
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisable(GL_LIGHTING);

  /* V4: MAPPED as a line strip. */
  glColor3f(1.0f, 0.9f, 0.3f);
  glBindBuffer(GL_ARRAY_BUFFER, buf[MAPPED]);
  glVertexPointer(2, GL_FLOAT, 0, OFFSET(0));
  glDrawArrays(GL_LINE_STRIP, 0, 5);

  /* V5: RANGE from entry 8, indices from client memory. */
  {
    static const GLubyte fan[4] = {0, 1, 2, 3};
    glColor3f(0.3f, 0.7f, 1.0f);
    glBindBuffer(GL_ARRAY_BUFFER, buf[RANGE]);
    glVertexPointer(3, GL_FLOAT, 0, OFFSET(8 * 3 * sizeof(GLfloat)));
    glDrawElements(GL_TRIANGLE_FAN, 4, GL_UNSIGNED_BYTE, fan);
  }

  /* V6: vertices in client memory, colours in COLORS. */
  {
    static const GLfloat v[4][2] = {
        {CX(2), CY(2)}, {CX(2), CY(2) + 20}, {CX(2) + 24, CY(2)}, {CX(2) + 24, CY(2) + 20},
    };
    glBindBuffer(GL_ARRAY_BUFFER, buf[COLORS]);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, OFFSET(0));
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glVertexPointer(2, GL_FLOAT, 0, v);
    glEnableClientState(GL_COLOR_ARRAY);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisableClientState(GL_COLOR_ARRAY);
  }
  glDisableClientState(GL_VERTEX_ARRAY);
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  app_ortho_pixels(APP_W, APP_H);
  glClearColor(0.1f, 0.1f, 0.12f, 1.0f);
  {
    const GLfloat light_pos[4] = {0.0f, 0.0f, 1.0f, 0.0f};
    const GLfloat diffuse[4] = {0.9f, 0.6f, 0.9f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_pos);
    glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, diffuse);
    glEnable(GL_LIGHT0);
  }
  make_buffers();
  app_check("buffers");
  draw_frame();
  app_check("frame0");
  app_finish_frame();

  fill_pos(-2);
  app_check("subdata");
  draw_frame();
  app_check("frame1");
  app_finish_frame();

  int rc = app_write_buffer(&app, out);
  glDeleteBuffers(NBUF, buf);
  app_destroy(&app);
  return rc;
}
