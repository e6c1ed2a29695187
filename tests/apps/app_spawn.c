/* app_spawn: a program that starts other programs, for --follow-children.
 *
 * Every process reports one line on stdout:
 *   "<role> pid <P> layer <yes|no> preload <LD_PRELOAD or -> present <RESTYLE_PRESENT or -> socket <yes|no>"
 * layer: whether librestyle is mapped into it (/proc/self/maps); socket:
 * whether $XDG_RUNTIME_DIR/restyle/<P>.sock (its own control socket) exists,
 * read after it has drawn its frames.
 *
 * app_spawn parent DIR: draws 3 frames (OSMesa 128x96, a cube, glFinish),
 * reports as "parent", then starts `app_spawn child DIR/child-K.ppm` three
 * ways, one after the other, each reaped ("child K exited S"):
 *   1: fork + execv (the environment is environ)
 *   2: fork + execve with the environment the process started with, read
 *      from /proc/self/environ (so LD_PRELOAD and RESTYLE_* as given to it)
 *   3: posix_spawn with that same environment
 * then forks a child that does not exec and leaves through exit() after
 * reporting as "forked" ("forked exited S"), draws 3 more frames, reports
 * as "parent" again and writes DIR/parent.ppm.
 *
 * app_spawn child OUT.ppm: draws 3 frames, reports as "child", writes OUT.ppm.
 */
#define _GNU_SOURCE
#include "common.h"

#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

static void cube(float angle) {
  glClearColor(0.1f, 0.1f, 0.2f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  app_frustum(APP_W, APP_H);
  glTranslatef(0, 0, -6);
  glRotatef(angle, 0.3f, 1.0f, 0.1f);
  glColor3f(0.9f, 0.3f, 0.2f);
  glBegin(GL_QUADS);
  glVertex3f(-1, -1, 1), glVertex3f(1, -1, 1), glVertex3f(1, 1, 1), glVertex3f(-1, 1, 1);
  glVertex3f(-1, -1, -1), glVertex3f(-1, 1, -1), glVertex3f(1, 1, -1), glVertex3f(1, -1, -1);
  glVertex3f(1, -1, -1), glVertex3f(1, 1, -1), glVertex3f(1, 1, 1), glVertex3f(1, -1, 1);
  glEnd();
  app_finish_frame();
}

static int layerMapped(void) {
  FILE* f = fopen("/proc/self/maps", "r");
  if (!f) return 0;
  char line[4096];
  int found = 0;
  while (!found && fgets(line, sizeof line, f)) found = strstr(line, "librestyle") != NULL;
  fclose(f);
  return found;
}

static void report(const char* role) {
  const char* preload = getenv("LD_PRELOAD");
  const char* present = getenv("RESTYLE_PRESENT");
  const char* run = getenv("XDG_RUNTIME_DIR");
  char sock[4096];
  struct stat st;
  snprintf(sock, sizeof sock, "%s/restyle/%d.sock", run ? run : "/nonexistent", (int)getpid());
  printf("%s pid %d layer %s preload %s present %s socket %s\n", role, (int)getpid(), layerMapped() ? "yes" : "no",
         preload && *preload ? preload : "-", present && *present ? present : "-",
         stat(sock, &st) == 0 ? "yes" : "no");
  fflush(stdout);
}

/* The environment the process was started with: /proc/self/environ. */
static char** startEnvironment(void) {
  static char data[1 << 16];
  static char* vars[512];
  FILE* f = fopen("/proc/self/environ", "r");
  size_t n = f ? fread(data, 1, sizeof data - 1, f) : 0;
  if (f) fclose(f);
  data[n] = 0;
  size_t count = 0;
  for (size_t i = 0; i < n && count < 511; i += strlen(data + i) + 1) vars[count++] = data + i;
  vars[count] = NULL;
  return vars;
}

static int draw(AppContext* app, int from) {
  for (int i = 0; i < 3; ++i) cube(10.0f * (float)(from + i));
  (void)app;
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: app_spawn parent DIR | app_spawn child OUT.ppm\n");
    return 2;
  }
  AppContext app;
  app_create(&app, APP_W, APP_H, NULL);
  glEnable(GL_DEPTH_TEST);
  if (strcmp(argv[1], "child") == 0) {
    draw(&app, 0);
    report("child");
    const int rc = app_write_buffer(&app, argv[2]);
    app_destroy(&app);
    return rc == 0 ? 0 : 1;
  }
  draw(&app, 0);
  report("parent");
  char** start_env = startEnvironment();
  for (int k = 1; k <= 3; ++k) {
    char out[4096];
    snprintf(out, sizeof out, "%s/child-%d.ppm", argv[2], k);
    char* child_argv[] = {argv[0], (char*)"child", out, NULL};
    pid_t pid = -1;
    if (k == 3) {
      if (posix_spawn(&pid, argv[0], NULL, NULL, child_argv, start_env) != 0) pid = -1;
    } else {
      pid = fork();
      if (pid == 0) {
        if (k == 1) execv(argv[0], child_argv);
        else execve(argv[0], child_argv, start_env);
        _exit(127);
      }
    }
    int status = -1;
    if (pid > 0) waitpid(pid, &status, 0);
    printf("child %d exited %d\n", k, status);
    fflush(stdout);
  }
  const pid_t forked = fork();
  if (forked == 0) {
    report("forked");
    exit(0); /* the atexit handlers and destructors it inherited run */
  }
  int status = -1;
  if (forked > 0) waitpid(forked, &status, 0);
  printf("forked exited %d\n", status);
  fflush(stdout);
  draw(&app, 3);
  report("parent");
  char out[4096];
  snprintf(out, sizeof out, "%s/parent.ppm", argv[2]);
  const int rc = app_write_buffer(&app, out);
  app_destroy(&app);
  return rc == 0 ? 0 : 1;
}
