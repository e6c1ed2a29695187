/* Shared helpers for the GL test programs in tests/apps/.
 *
 * Every program renders through OSMesa (no display needed; app_glx is the
 * exception and uses only the PPM and error helpers, built with
 * APP_NO_OSMESA), ends each frame with app_finish_frame() (glFinish, the
 * frame boundary of a single-buffered program), prints
 * "glGetError <checkpoint>: 0x%04x" lines to stdout and finally writes its
 * colour buffer as a binary PPM to the path given as argv[1]. The colour
 * buffer is read from the OSMesa buffer in memory, never with glReadPixels,
 * so writing the image adds no GL call and no frame boundary.
 *
 * Everything here is deterministic: fixed sizes, fixed geometry, no clock.
 */
#ifndef RESTYLE_TEST_APPS_COMMON_H
#define RESTYLE_TEST_APPS_COMMON_H

#ifndef APP_NO_OSMESA
#include <GL/osmesa.h>
#endif
#include <GL/gl.h>

#define APP_W 128
#define APP_H 96

/* Returns argv[1], or prints usage to stderr and exits with status 2. */
const char* app_output_path(int argc, char** argv);

/* Prints "glGetError <checkpoint>: 0x%04x" (one glGetError() call) and
 * returns the error. Never call it between glBegin and glEnd. */
GLenum app_check(const char* checkpoint);

/* Writes a w x h image of RGBA bytes (4 per pixel, rows bottom to top as GL
 * stores them) as a binary P6 PPM, rows flipped so that it is upright.
 * stride is the byte distance between rows (w*4 for a tight buffer; w*3 with
 * rgb != 0 for a tight RGB buffer). Returns 0 on success. */
int app_write_ppm(const char* path, const unsigned char* pixels, int w, int h, int stride, int rgb);

/* glFinish(): the end of one frame. */
void app_finish_frame(void);

/* Projections. app_ortho_pixels: glOrtho(0, w, 0, h, -100, 100), so object
 * coordinates are pixels with (0, 0) at the bottom left. app_frustum:
 * glFrustum(-0.1*aspect, 0.1*aspect, -0.1, 0.1, 0.2, 50). Both load the
 * identity into the modelview matrix, set the viewport to the whole buffer
 * and leave GL_MODELVIEW as the matrix mode. */
void app_ortho_pixels(int w, int h);
void app_frustum(int w, int h);

#ifndef APP_NO_OSMESA
typedef struct AppContext {
  OSMesaContext ctx;
  unsigned char* buffer; /* w*h*4 bytes, RGBA, bottom row first */
  int w, h;
} AppContext;

/* Creates an OSMesa RGBA context with a 24-bit depth buffer sharing display
 * lists with share (may be NULL), allocates its w x h colour buffer (cleared
 * to zero) and makes it current. Exits with status 1 on failure. */
void app_create(AppContext* app, int w, int h, OSMesaContext share);
/* Makes the context current on its own buffer. Exits with status 1 on failure. */
void app_make_current(AppContext* app);
/* Writes the context's colour buffer to path as PPM. Returns 0 on success. */
int app_write_buffer(const AppContext* app, const char* path);
/* Destroys the context and frees the buffer. */
void app_destroy(AppContext* app);
#endif

#endif
