/* restyle-demo: the bundled demo program. A small GL 1.x scene rendered
 * through OSMesa (no display needed), drawn with every geometry path the
 * layer knows:
 *   - a torus in immediate mode (GL_QUAD_STRIP per ring),
 *   - a cube from a display list (GL_QUADS with face normals),
 *   - a sphere from client vertex arrays (glDrawElements, GL_UNSIGNED_INT),
 *   - a cone from buffer objects (vertex + index VBO, glDrawElements),
 *   - a ground grid of GL_LINES (unlit).
 * Fixed-function lighting with two lights and glColorMaterial, a
 * perspective camera. Each frame turns the objects a little (by frame
 * number, not by clock: the output is deterministic) and ends with
 * glFinish; the last frame is written as PNG.
 *
 * usage: restyle-demo [--size WxH] [--frames N] [--out FILE]
 *   defaults: --size 640x480 --frames 3 --out demo.png
 */
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#define PI_F 3.14159265358979323846f

typedef struct Options {
  int w, h, frames;
  const char* out;
} Options;

static void usage(FILE* f) {
  fprintf(f,
          "usage: restyle-demo [--size WxH] [--frames N] [--out FILE]\n"
          "  --size WxH   image size (default 640x480)\n"
          "  --frames N   frames to draw; the last one is written (default 3)\n"
          "  --out FILE   PNG to write (default demo.png)\n");
}

static int parse_options(int argc, char** argv, Options* o) {
  o->w = 640;
  o->h = 480;
  o->frames = 3;
  o->out = "demo.png";
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* val = NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      usage(stdout);
      exit(0);
    }
    if (!strcmp(a, "--size") || !strcmp(a, "--frames") || !strcmp(a, "--out")) {
      if (i + 1 >= argc) {
        fprintf(stderr, "restyle-demo: %s needs a value\n", a);
        return 0;
      }
      val = argv[++i];
    } else if (!strncmp(a, "--size=", 7)) {
      val = a + 7;
      a = "--size";
    } else if (!strncmp(a, "--frames=", 9)) {
      val = a + 9;
      a = "--frames";
    } else if (!strncmp(a, "--out=", 6)) {
      val = a + 6;
      a = "--out";
    } else {
      fprintf(stderr, "restyle-demo: unknown argument '%s'\n", a);
      return 0;
    }
    if (!strcmp(a, "--size")) {
      int w = 0, h = 0;
      char x = 0, extra = 0;
      if (sscanf(val, "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
          w > 8192 || h > 8192) {
        fprintf(stderr, "restyle-demo: bad --size '%s' (want WxH, 16..8192)\n", val);
        return 0;
      }
      o->w = w;
      o->h = h;
    } else if (!strcmp(a, "--frames")) {
      char* end = NULL;
      long n = strtol(val, &end, 10);
      if (!*val || *end || n < 1 || n > 100000) {
        fprintf(stderr, "restyle-demo: bad --frames '%s' (want 1..100000)\n", val);
        return 0;
      }
      o->frames = (int)n;
    } else {
      if (!*val) {
        fprintf(stderr, "restyle-demo: empty --out\n");
        return 0;
      }
      o->out = val;
    }
  }
  return 1;
}

/* ------------------------------------------------------------ geometry */

/* Torus in immediate mode: one GL_QUAD_STRIP per ring. */
static void draw_torus(float R, float r, int rings, int sides) {
  for (int i = 0; i < rings; ++i) {
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= sides; ++j) {
      for (int k = 0; k <= 1; ++k) {  /* (i, j), (i + 1, j), ...: counter-clockwise from outside */
        const float u = (float)((i + k) % rings) / (float)rings * 2.0f * PI_F;
        const float v = (float)(j % sides) / (float)sides * 2.0f * PI_F;
        const float cu = cosf(u), su = sinf(u), cv = cosf(v), sv = sinf(v);
        glNormal3f(cv * cu, cv * su, sv);
        glVertex3f((R + r * cv) * cu, (R + r * cv) * su, r * sv);
      }
    }
    glEnd();
  }
}

/* Cube display list: 6 GL_QUADS faces with their normals, CCW from outside. */
static GLuint make_cube_list(float s) {
  static const float n[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  static const float v[6][4][3] = {
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},       /* +z */
      {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},   /* -z */
      {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},       /* +x */
      {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},   /* -x */
      {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}},       /* +y */
      {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},   /* -y */
  };
  static const float c[6][3] = {{0.95f, 0.60f, 0.22f}, {0.95f, 0.60f, 0.22f}, {0.92f, 0.48f, 0.20f},
                                {0.92f, 0.48f, 0.20f}, {1.00f, 0.74f, 0.30f}, {1.00f, 0.74f, 0.30f}};
  GLuint list = glGenLists(1);
  glNewList(list, GL_COMPILE);
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glColor3fv(c[f]);
    glNormal3fv(n[f]);
    for (int q = 0; q < 4; ++q) glVertex3f(s * v[f][q][0], s * v[f][q][1], s * v[f][q][2]);
  }
  glEnd();
  glEndList();
  return list;
}

/* Sphere in client memory: positions, normals and colours, uint indices. */
typedef struct Sphere {
  GLfloat* pos;
  GLfloat* nrm;
  GLubyte* col;
  GLuint* idx;
  int nverts, nidx;
} Sphere;

static void make_sphere(Sphere* s, float radius, int stacks, int slices) {
  s->nverts = (stacks + 1) * (slices + 1);
  s->nidx = stacks * slices * 6;
  s->pos = malloc(sizeof(GLfloat) * 3 * (size_t)s->nverts);
  s->nrm = malloc(sizeof(GLfloat) * 3 * (size_t)s->nverts);
  s->col = malloc(4 * (size_t)s->nverts);
  s->idx = malloc(sizeof(GLuint) * (size_t)s->nidx);
  if (!s->pos || !s->nrm || !s->col || !s->idx) {
    fprintf(stderr, "restyle-demo: out of memory\n");
    exit(1);
  }
  int v = 0;
  for (int i = 0; i <= stacks; ++i) {
    const float phi = (float)i / (float)stacks * PI_F;
    for (int j = 0; j <= slices; ++j, ++v) {
      const float th = (float)j / (float)slices * 2.0f * PI_F;
      const float x = sinf(phi) * cosf(th), y = cosf(phi), z = sinf(phi) * sinf(th);
      s->nrm[3 * v + 0] = x;
      s->nrm[3 * v + 1] = y;
      s->nrm[3 * v + 2] = z;
      s->pos[3 * v + 0] = radius * x;
      s->pos[3 * v + 1] = radius * y;
      s->pos[3 * v + 2] = radius * z;
      /* Two-tone bands from the north pole down. */
      const int band = (i * 6 / stacks) & 1;
      s->col[4 * v + 0] = band ? 70 : 60;
      s->col[4 * v + 1] = band ? 150 : 120;
      s->col[4 * v + 2] = band ? 230 : 210;
      s->col[4 * v + 3] = 255;
    }
  }
  int k = 0;
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const GLuint a = (GLuint)(i * (slices + 1) + j), b = a + (GLuint)(slices + 1);
      /* CCW seen from outside. */
      s->idx[k++] = a;
      s->idx[k++] = a + 1;
      s->idx[k++] = b;
      s->idx[k++] = b;
      s->idx[k++] = a + 1;
      s->idx[k++] = b + 1;
    }
}

static void draw_sphere(const Sphere* s) {
  glVertexPointer(3, GL_FLOAT, 0, s->pos);
  glNormalPointer(GL_FLOAT, 0, s->nrm);
  glColorPointer(4, GL_UNSIGNED_BYTE, 0, s->col);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glDrawElements(GL_TRIANGLES, s->nidx, GL_UNSIGNED_INT, s->idx);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

/* Cone in buffer objects: interleaved position + normal, ushort indices.
 * Side: one ring of apex vertices (one per slice, for smooth normals) and a
 * ring of rim vertices; base: a centre and its own rim (flat normal). */
typedef struct Cone {
  GLuint vbo, ibo;
  int nidx;
} Cone;

static void make_cone(Cone* c, float radius, float height, int slices) {
  const int nv = 2 * (slices + 1) + 1 + (slices + 1);
  GLfloat* v = malloc(sizeof(GLfloat) * 6 * (size_t)nv);
  GLushort* ix = malloc(sizeof(GLushort) * (size_t)(slices * 6));
  if (!v || !ix) {
    fprintf(stderr, "restyle-demo: out of memory\n");
    exit(1);
  }
  const float slope = radius / height, nlen = sqrtf(1.0f + slope * slope);
  int n = 0;
  for (int j = 0; j <= slices; ++j) { /* apex copies, normals at mid-slice */
    const float th = ((float)j + 0.5f) / (float)slices * 2.0f * PI_F;
    const float vals[6] = {0, height, 0, cosf(th) / nlen, slope / nlen, sinf(th) / nlen};
    memcpy(v + 6 * n++, vals, sizeof vals);
  }
  for (int j = 0; j <= slices; ++j) { /* side rim */
    const float th = (float)j / (float)slices * 2.0f * PI_F;
    const float vals[6] = {radius * cosf(th), 0, radius * sinf(th), cosf(th) / nlen, slope / nlen, sinf(th) / nlen};
    memcpy(v + 6 * n++, vals, sizeof vals);
  }
  const int centre = n;
  {
    const float vals[6] = {0, 0, 0, 0, -1, 0};
    memcpy(v + 6 * n++, vals, sizeof vals);
  }
  const int base_rim = n;
  for (int j = 0; j <= slices; ++j) {
    const float th = (float)j / (float)slices * 2.0f * PI_F;
    const float vals[6] = {radius * cosf(th), 0, radius * sinf(th), 0, -1, 0};
    memcpy(v + 6 * n++, vals, sizeof vals);
  }
  int k = 0;
  for (int j = 0; j < slices; ++j) { /* side: apex, next rim, rim (CCW from outside) */
    ix[k++] = (GLushort)j;
    ix[k++] = (GLushort)(slices + 1 + j + 1);
    ix[k++] = (GLushort)(slices + 1 + j);
  }
  for (int j = 0; j < slices; ++j) { /* base, seen from below */
    ix[k++] = (GLushort)centre;
    ix[k++] = (GLushort)(base_rim + j);
    ix[k++] = (GLushort)(base_rim + j + 1);
  }
  c->nidx = k;
  glGenBuffers(1, &c->vbo);
  glBindBuffer(GL_ARRAY_BUFFER, c->vbo);
  glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(GLfloat) * 6 * (size_t)n), v, GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glGenBuffers(1, &c->ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, c->ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(sizeof(GLushort) * (size_t)k), ix, GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  free(v);
  free(ix);
}

static void draw_cone(const Cone* c) {
  glColor3f(0.45f, 0.80f, 0.40f);
  glBindBuffer(GL_ARRAY_BUFFER, c->vbo);
  glVertexPointer(3, GL_FLOAT, 6 * sizeof(GLfloat), (const GLvoid*)(uintptr_t)0);
  glNormalPointer(GL_FLOAT, 6 * sizeof(GLfloat), (const GLvoid*)(uintptr_t)(3 * sizeof(GLfloat)));
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, c->ibo);
  glDrawElements(GL_TRIANGLES, c->nidx, GL_UNSIGNED_SHORT, (const GLvoid*)(uintptr_t)0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

/* Ground grid of GL_LINES, unlit. */
static void draw_grid(float half, float step, float y) {
  const int n = (int)(2.0f * half / step + 0.5f);
  glDisable(GL_LIGHTING);
  glLineWidth(1.0f);
  glBegin(GL_LINES);
  for (int i = 0; i <= n; ++i) {
    const float t = -half + step * (float)i;
    const int major = (i % 4) == 0;
    const float g = major ? 0.52f : 0.66f;
    glColor3f(g, g, g + 0.03f);
    glVertex3f(t, y, -half);
    glVertex3f(t, y, half);
    glVertex3f(-half, y, t);
    glVertex3f(half, y, t);
  }
  glEnd();
  glEnable(GL_LIGHTING);
}

/* ------------------------------------------------------------ the scene */

static void setup_lights(void) {
  const GLfloat l0_pos[4] = {-0.45f, 0.8f, 0.55f, 0.0f}; /* warm key, directional */
  const GLfloat l0_dif[4] = {1.00f, 0.95f, 0.85f, 1.0f};
  const GLfloat l0_spe[4] = {0.9f, 0.9f, 0.85f, 1.0f};
  const GLfloat l1_pos[4] = {4.0f, 1.5f, 3.0f, 1.0f}; /* cool fill, positional (eye space) */
  const GLfloat l1_dif[4] = {0.42f, 0.50f, 0.64f, 1.0f};
  const GLfloat l1_spe[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  const GLfloat ambient[4] = {0.34f, 0.34f, 0.38f, 1.0f};
  const GLfloat mat_spe[4] = {0.45f, 0.45f, 0.45f, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightfv(GL_LIGHT0, GL_POSITION, l0_pos);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, l0_dif);
  glLightfv(GL_LIGHT0, GL_SPECULAR, l0_spe);
  glLightfv(GL_LIGHT1, GL_POSITION, l1_pos);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, l1_dif);
  glLightfv(GL_LIGHT1, GL_SPECULAR, l1_spe);
  glLightf(GL_LIGHT1, GL_LINEAR_ATTENUATION, 0.05f);
  glEnable(GL_LIGHT0);
  glEnable(GL_LIGHT1);
  glEnable(GL_LIGHTING);
  glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glMaterialfv(GL_FRONT, GL_SPECULAR, mat_spe);
  glMaterialf(GL_FRONT, GL_SHININESS, 40.0f);
  glEnable(GL_NORMALIZE);
}

static void draw_frame(int frame, int w, int h, GLuint cube, const Sphere* sphere, const Cone* cone) {
  const float spin = 12.0f * (float)frame;
  glViewport(0, 0, w, h);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  {
    const double aspect = (double)w / (double)h, near_z = 0.5, top = near_z * tan(0.5 * 40.0 * 3.14159265358979 / 180.0);
    glFrustum(-top * aspect, top * aspect, -top, top, near_z, 60.0);
  }
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  setup_lights(); /* light positions in eye space: before the camera */

  /* camera */
  glTranslatef(0.0f, 0.45f, -9.5f);
  glRotatef(22.0f, 1, 0, 0);
  glRotatef(-18.0f, 0, 1, 0);

  draw_grid(6.0f, 0.5f, -1.0f);

  /* torus (immediate mode), left */
  glPushMatrix();
  glTranslatef(-2.5f, 0.2f, 0.3f);
  glRotatef(30.0f + spin, 0, 1, 0);
  glRotatef(-12.0f, 1, 0, 0);
  glColor3f(0.85f, 0.25f, 0.35f);
  draw_torus(0.78f, 0.3f, 40, 20);
  glPopMatrix();

  /* cube (display list), right */
  glPushMatrix();
  glTranslatef(2.4f, -0.3f, 0.2f);
  glRotatef(25.0f + spin, 0, 1, 0);
  glCallList(cube);
  glPopMatrix();

  /* sphere (client arrays), front centre */
  glPushMatrix();
  glTranslatef(0.1f, -0.15f, 1.9f);
  glRotatef(spin * 0.5f, 0, 1, 0);
  draw_sphere(sphere);
  glPopMatrix();

  /* cone (buffer objects), back centre */
  glPushMatrix();
  glTranslatef(0.2f, -1.0f, -1.6f);
  glRotatef(-spin, 0, 1, 0);
  draw_cone(cone);
  glPopMatrix();

  glFinish();
}

static int write_png(const char* path, const unsigned char* rgba, int w, int h) {
  unsigned char* rgb = malloc((size_t)w * (size_t)h * 3);
  if (!rgb) return 0;
  for (int y = 0; y < h; ++y) { /* GL rows run bottom to top */
    const unsigned char* src = rgba + (size_t)(h - 1 - y) * (size_t)w * 4;
    unsigned char* dst = rgb + (size_t)y * (size_t)w * 3;
    for (int x = 0; x < w; ++x) {
      dst[3 * x + 0] = src[4 * x + 0];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  const int ok = stbi_write_png(path, w, h, 3, rgb, w * 3);
  free(rgb);
  return ok;
}

int main(int argc, char** argv) {
  Options o;
  if (!parse_options(argc, argv, &o)) {
    usage(stderr);
    return 2;
  }
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
  if (!ctx) {
    fprintf(stderr, "restyle-demo: OSMesaCreateContextExt failed\n");
    return 1;
  }
  unsigned char* buffer = calloc((size_t)o.w * (size_t)o.h, 4);
  if (!buffer) {
    fprintf(stderr, "restyle-demo: out of memory\n");
    return 1;
  }
  if (!OSMesaMakeCurrent(ctx, buffer, GL_UNSIGNED_BYTE, o.w, o.h)) {
    fprintf(stderr, "restyle-demo: OSMesaMakeCurrent failed\n");
    return 1;
  }
  glClearColor(0.86f, 0.89f, 0.93f, 1.0f);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glShadeModel(GL_SMOOTH);

  const GLuint cube = make_cube_list(0.62f);
  Sphere sphere;
  make_sphere(&sphere, 0.85f, 24, 36);
  Cone cone;
  make_cone(&cone, 0.7f, 1.7f, 36);

  for (int f = 0; f < o.frames; ++f) draw_frame(f, o.w, o.h, cube, &sphere, &cone);

  int rc = 0;
  if (!write_png(o.out, buffer, o.w, o.h)) {
    fprintf(stderr, "restyle-demo: cannot write %s\n", o.out);
    rc = 1;
  }
  glDeleteBuffers(1, &cone.vbo);
  glDeleteBuffers(1, &cone.ibo);
  glDeleteLists(cube, 1);
  free(sphere.pos);
  free(sphere.nrm);
  free(sphere.col);
  free(sphere.idx);
  OSMesaDestroyContext(ctx);
  free(buffer);
  return rc;
}
