/* app_fork_loop: draws frames until it is killed (or argv[2] frames), and
 * after frame 5 forks a child that exits at once through exit(), running
 * the atexit handlers it inherited, as programs that fork helpers do.
 * (Under Mesa 22's llvmpipe the child then dies of SIGSEGV inside Mesa's
 * own exit handler, which joins threads a forked child does not have; this
 * happens without restyle too, and the handlers registered after Mesa's,
 * restyle's among them, have run by then.)
 *
 * 128x96 OSMesa RGBA, a lit cube turning by 3 degrees per frame, each frame
 * ended by glFinish, then 10 ms of sleep. Prints "forked <pid>" after the
 * fork and "child exited <status>" once it has reaped the child (stdout,
 * flushed). At the end (argv[2] frames) it writes its image to argv[1].
 */
#define _DEFAULT_SOURCE
#include "common.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static void cube(void) {
  static const float n[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  static const float v[6][4][3] = {
      {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},     {{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}},
      {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}},     {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},
      {{-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}},     {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}};
  glBegin(GL_QUADS);
  for (int f = 0; f < 6; ++f) {
    glNormal3fv(n[f]);
    for (int k = 0; k < 4; ++k) glVertex3fv(v[f][k]);
  }
  glEnd();
}

int main(int argc, char** argv) {
  const char* out = app_output_path(argc, argv);
  const long frames = argc > 2 ? atol(argv[2]) : 0;
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_COLOR_MATERIAL);
  pid_t child = -1;
  for (long i = 0; frames == 0 || i < frames; ++i) {
    glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    app_frustum(APP_W, APP_H);
    glTranslatef(0, 0, -6);
    glRotatef(3.0f * (float)i, 0.3f, 1.0f, 0.1f);
    glColor3f(0.9f, 0.3f, 0.2f);
    cube();
    app_finish_frame();
    if (i == 5) {
      child = fork();
      if (child == 0) exit(0); /* atexit handlers run in the child */
      printf("forked %d\n", (int)child);
      fflush(stdout);
    }
    if (child > 0) {
      int status = 0;
      if (waitpid(child, &status, WNOHANG) == child) {
        printf("child exited %d\n", status);
        fflush(stdout);
        child = -1;
      }
    }
    const struct timespec ts = {0, 10 * 1000 * 1000};
    nanosleep(&ts, NULL);
  }
  app_check("end");
  const int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc == 0 ? 0 : 1;
}
