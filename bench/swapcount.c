/* swapcount.so: the frame counter of bench/overhead.py, preloaded into the
 * program measured (natively and under restyle alike, so both pay the same
 * few nanoseconds a frame).
 *
 * It wraps glXSwapBuffers, eglSwapBuffers and (SWAPCOUNT_FINISH=1, for
 * OSMesa programs, whose frames end with glFinish) glFinish. From the first
 * frame it waits SWAPCOUNT_WARMUP seconds (start-up, the presenter's Vulkan
 * set-up and first frames), then counts frames for SWAPCOUNT_SECONDS and
 * writes one line to SWAPCOUNT_OUT:
 *   frames seconds cpu_seconds styled_frames
 * cpu_seconds is the process's user + system time over the window (every
 * thread: the program's, llvmpipe's, lavapipe's and restyle's);
 * styled_frames is how many lines the file SWAPCOUNT_STATS (restyle's
 * --stats file, one line per styled
 * frame restyle drew) gained over the window, -1 without it. The program
 * goes on running; the benchmark ends it.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double cpu(void) {
  struct rusage r;
  getrusage(RUSAGE_SELF, &r);
  return (double)r.ru_utime.tv_sec + 1e-6 * (double)r.ru_utime.tv_usec + (double)r.ru_stime.tv_sec +
         1e-6 * (double)r.ru_stime.tv_usec;
}

static long statsLines(void) {
  /* SWAPCOUNT_STATS: the layer takes the RESTYLE_* variables out of the
   * environment when it loads (so that children do not inherit them). */
  const char* path = getenv("SWAPCOUNT_STATS");
  if (!path || !*path) return -1;
  FILE* f = fopen(path, "r");
  if (!f) return 0;
  long n = 0;
  int c;
  while ((c = getc_unlocked(f)) != EOF) n += c == '\n';
  fclose(f);
  return n;
}

/* The real dlsym of libc: the layer interposes dlsym and would hand back its
 * own hooks (which call us again). Called from here, RTLD_NEXT means the
 * object after this one. */
static void* next(const char* name) {
  static void* (*real_dlsym)(void*, const char*);
  if (!real_dlsym) {
    *(void**)&real_dlsym = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.34");
    if (!real_dlsym) *(void**)&real_dlsym = dlvsym(RTLD_NEXT, "dlsym", "GLIBC_2.2.5");
  }
  return real_dlsym ? real_dlsym(RTLD_NEXT, name) : NULL;
}

static int state = 0; /* 0 before the first frame, 1 warming up, 2 counting, 3 done */
static double t_first, t_start, cpu_start;
static long frames, frames_start, styled_start;

static void frame(void) {
  const double t = now();
  ++frames;
  if (state == 0) {
    t_first = t;
    state = 1;
  } else if (state == 1 && t - t_first >= atof(getenv("SWAPCOUNT_WARMUP") ? getenv("SWAPCOUNT_WARMUP") : "1")) {
    t_start = t;
    cpu_start = cpu();
    frames_start = frames;
    styled_start = statsLines();
    state = 2;
  } else if (state == 2 && t - t_start >= atof(getenv("SWAPCOUNT_SECONDS") ? getenv("SWAPCOUNT_SECONDS") : "3")) {
    const double c = cpu() - cpu_start;
    const long styled = styled_start < 0 ? -1 : statsLines() - styled_start;
    state = 3;
    const char* out = getenv("SWAPCOUNT_OUT");
    FILE* f = out ? fopen(out, "w") : NULL;
    if (f) {
      fprintf(f, "%ld %.6f %.6f %ld\n", frames - frames_start, t - t_start, c, styled);
      fclose(f);
    }
  }
}

void glXSwapBuffers(void* dpy, unsigned long drawable) {
  static void (*real)(void*, unsigned long);
  if (!real) *(void**)&real = next("glXSwapBuffers");
  if (real) real(dpy, drawable);
  frame();
}

unsigned eglSwapBuffers(void* dpy, void* surface) {
  static unsigned (*real)(void*, void*);
  if (!real) *(void**)&real = next("eglSwapBuffers");
  const unsigned ok = real ? real(dpy, surface) : 0;
  frame();
  return ok;
}

void glFinish(void) {
  static void (*real)(void);
  if (!real) *(void**)&real = next("glFinish");
  if (real) real();
  if (getenv("SWAPCOUNT_FINISH")) frame();
}
