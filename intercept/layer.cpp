#include "intercept/layer.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "intercept/dispatch.h"
#include "intercept/log.h"
#include "scene/rsf.h"

namespace restyle::intercept {

namespace {

// Process-wide state lives on the heap and is never destroyed, so hooks
// called from other libraries' destructors at exit still find it intact.
struct Global {
  Config config;
  std::atomic<bool> recording{false};
  std::mutex mutex;  // contexts, shares, sink
  std::unordered_map<const void*, Context*> contexts;
  std::unordered_map<const void*, std::shared_ptr<ShareGroup>> shares;
  std::vector<Context*> all_contexts;
  uint32_t next_context = 1;
  uint64_t next_frame = 0;
  uint64_t written = 0;
  bool capture_done = false;
  bool forked_child = false;  // a fork() that did not exec: the capture is the parent's
  scene::CaptureWriter writer;
  int log_fd = 2;
};

std::once_flag g_once;
Global* g = nullptr;

thread_local Context* t_current = nullptr;
thread_local bool t_released = false;  // the thread made "no context" current
thread_local void* t_swap_display = nullptr;  // the glXSwapBuffers in progress on this thread
thread_local unsigned long t_swap_drawable = 0;

// Programs that only start other programs: the layer stays inert in them
// and leaves the RESTYLE_* variables for the program they start.
bool isWrapper(const char* name) {
  static constexpr const char* kWrappers[] = {
      "timeout", "env", "sh", "bash", "dash", "zsh", "ksh", "nice", "nohup", "stdbuf", "taskset", "setsid",
      "time", "xvfb-run", "xargs", "ionice", "chrt", "sudo", "su", "script", "strace", "ltrace", "gdb",
      "valgrind", "restyle", "make", "ctest", "cmake", "flock", "unbuffer"};
  for (const char* w : kWrappers)
    if (std::strcmp(name, w) == 0) return true;
  return false;
}

uint64_t envNumber(const char* name, uint64_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v, &end, 10);
  if (errno || *end) {
    log("%s=%s is not a number; using %llu", name, v, static_cast<unsigned long long>(fallback));
    return fallback;
  }
  return n;
}

void initialize() {
  g = new Global;
  Config& c = g->config;
  if (const char* path = std::getenv("RESTYLE_LOG"); path && *path) {
    const int fd = ::open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd >= 0) g->log_fd = fd;
  }
  const char* self = program_invocation_short_name ? program_invocation_short_name : "";
  const char* disable = std::getenv("RESTYLE_DISABLE");
  c.inert = isWrapper(self) || (disable && std::strcmp(disable, "1") == 0);
  if (c.inert) return;

  if (const char* v = std::getenv("RESTYLE_CAPTURE"); v && *v) c.capture = v;
  c.frames = envNumber("RESTYLE_FRAMES", 0);
  c.skip = envNumber("RESTYLE_SKIP", 0);
  c.max_frame_vertices = envNumber("RESTYLE_MAX_VERTICES", c.max_frame_vertices);
  c.notify_fd = int(envNumber("RESTYLE_NOTIFY_FD", uint64_t(-1)));
  if (c.notify_fd >= 0) {
    // The program's own children must not inherit the notification pipe.
    if (::fcntl(c.notify_fd, F_SETFD, FD_CLOEXEC) != 0) c.notify_fd = -1;
  }
  if (const char* v = std::getenv("RESTYLE_FINISH"); v && *v) {
    if (!std::strcmp(v, "always")) c.finish = FinishMode::Always;
    else if (!std::strcmp(v, "never")) c.finish = FinishMode::Never;
    else if (std::strcmp(v, "auto") != 0) log("RESTYLE_FINISH=%s: expected auto, always or never; using auto", v);
  }
  const char* record = std::getenv("RESTYLE_RECORD");
  c.present = presentConfigFromEnv();
  c.record = !c.capture.empty() || c.present.mode != PresentMode::Passthrough || (record && std::strcmp(record, "1") == 0);
  g->recording.store(c.record, std::memory_order_release);
  ::pthread_atfork(nullptr, nullptr, [] {
    g->forked_child = true;
    g->recording.store(false);
  });
  // The capture belongs to this process alone, not to programs it starts.
  for (const char* v : {"RESTYLE_CAPTURE", "RESTYLE_FRAMES", "RESTYLE_SKIP", "RESTYLE_NOTIFY_FD", "RESTYLE_PRESENT",
                        "RESTYLE_OUT", "RESTYLE_STATS"})
    ::unsetenv(v);
}

Global& global() {
  std::call_once(g_once, initialize);
  return *g;
}

void notify(const char* what) {
  const int fd = global().config.notify_fd;
  if (fd < 0) return;
  const ssize_t ignored = ::write(fd, what, std::strlen(what));
  (void)ignored;
}

// Holds g->mutex.
void finishCapture() {
  Global& gl = *g;
  if (gl.capture_done) return;
  gl.capture_done = true;
  std::string error;
  if (!gl.writer.isOpen() && !gl.writer.open(gl.config.capture, error)) {
    log("cannot write the capture: %s", error.c_str());
    return;
  }
  if (!gl.writer.finish(error)) log("cannot write the capture: %s", error.c_str());
  else log("wrote %llu frame%s to %s", static_cast<unsigned long long>(gl.written), gl.written == 1 ? "" : "s",
           gl.config.capture.c_str());
}

Context* newContext(const void* handle, Context::Api api) {
  Global& gl = *g;
  std::shared_ptr<ShareGroup> share;
  if (auto it = gl.shares.find(handle); it != gl.shares.end()) share = it->second;
  else share = std::make_shared<ShareGroup>();
  gl.shares[handle] = share;
  auto* c = new Context(gl.next_context++, share, api);
  gl.all_contexts.push_back(c);
  if (handle) gl.contexts[handle] = c;
  return c;
}

// A context made current for the first time: the drawable's size sets the
// initial viewport, as GL does; single-buffered drawables end frames at glFinish.
void initDrawable(Context& c) {
  using GetIntegerv = void (*)(uint32_t, int32_t*);
  using GetBooleanv = void (*)(uint32_t, uint8_t*);
  int32_t vp[4] = {0, 0, 0, 0};
  uint8_t dbl = 1;
  if (auto f = reinterpret_cast<GetIntegerv>(realProc(Cmd::glGetIntegerv))) f(0x0BA2, vp);   // GL_VIEWPORT
  if (auto f = reinterpret_cast<GetBooleanv>(realProc(Cmd::glGetBooleanv))) f(0x0C32, &dbl);  // GL_DOUBLEBUFFER
  c.initDrawable(vp[0], vp[1], vp[2], vp[3], dbl == 0);
}

__attribute__((constructor)) void onLoad() { global(); }

__attribute__((destructor)) void onUnload() {
  if (!g || g->config.inert || g->forked_child) return;
  try {
    // Geometry drawn since the last frame boundary (a program that never
    // swaps or finishes) becomes a last frame.
    std::vector<Context*> contexts;
    {
      std::lock_guard lock(g->mutex);
      contexts = g->all_contexts;
    }
    if (g->recording.load()) {
      for (Context* c : contexts)
        if (!c->stream().batches.empty()) c->endFrame(scene::FrameEnd::Exit, false);
    }
    std::lock_guard lock(g->mutex);
    if (!g->config.capture.empty()) finishCapture();
  } catch (...) {
  }
}

}  // namespace

void log(const char* fmt, ...) {
  char buf[1024];
  std::memcpy(buf, "restyle: ", 9);
  va_list ap;
  va_start(ap, fmt);
  int n = std::vsnprintf(buf + 9, sizeof buf - 10, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  size_t len = 9 + std::min<size_t>(size_t(n), sizeof buf - 11);
  buf[len++] = '\n';
  const int fd = g ? g->log_fd : 2;
  const ssize_t ignored = ::write(fd, buf, len);
  (void)ignored;
}

const Config& config() { return global().config; }

bool recording() { return global().recording.load(std::memory_order_relaxed); }

Context* recordingContext() {
  if (!recording()) return nullptr;
  if (t_current) return t_current;
  if (t_released) return nullptr;
  // Made current through an API we do not follow: one anonymous context per thread.
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  t_current = newContext(nullptr, Context::Api::Unknown);
  initDrawable(*t_current);
  return t_current;
}

void contextCreated(const void* handle, const void* share) try {
  Global& gl = global();
  if (!handle || !gl.config.record) return;
  std::lock_guard lock(gl.mutex);
  std::shared_ptr<ShareGroup> group;
  if (share) {
    auto& s = gl.shares[share];
    if (!s) s = std::make_shared<ShareGroup>();
    group = s;
  } else {
    group = std::make_shared<ShareGroup>();
  }
  gl.shares[handle] = group;
} catch (...) {
  internalError(__func__);
}

void contextDestroyed(const void* handle) try {
  Global& gl = global();
  if (!handle || !gl.config.record) return;
  std::lock_guard lock(gl.mutex);
  // The Context object itself is kept: another thread may still hold it
  // current until it makes another current, as GL allows.
  gl.contexts.erase(handle);
  gl.shares.erase(handle);
} catch (...) {
  internalError(__func__);
}

void contextMadeCurrent(const void* handle, Context::Api api, bool ok) try {
  Global& gl = global();
  if (!ok || !gl.config.record) return;
  if (!handle) {
    t_current = nullptr;
    t_released = true;
    return;
  }
  Context* c;
  {
    std::lock_guard lock(gl.mutex);
    auto it = gl.contexts.find(handle);
    c = it != gl.contexts.end() ? it->second : newContext(handle, api);
  }
  t_current = c;
  t_released = false;
  if (!c->drawableInitialized()) initDrawable(*c);
} catch (...) {
  internalError(__func__);
}

void submitFrame(scene::Stream& stream, bool dropped) {
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  stream.frame = gl.next_frame++;
  const Config& c = gl.config;
  if (c.present.mode != PresentMode::Passthrough && !gl.capture_done && !dropped && stream.frame >= c.skip) {
    FrameTarget target;
    target.api = uint8_t(t_current ? t_current->api() : Context::Api::Unknown);
    target.display = t_swap_display;
    target.drawable = t_swap_drawable;
    gl.written = presentFrame(c.present, stream, target);
    if (c.frames && gl.written >= c.frames) {
      gl.capture_done = true;
      gl.recording.store(false, std::memory_order_relaxed);
      notify("done\n");
    }
  }
  if (c.capture.empty() || gl.capture_done || dropped || stream.frame < c.skip) return;
  std::string error;
  if (!gl.writer.isOpen() && !gl.writer.open(c.capture, error)) {
    log("cannot write the capture: %s", error.c_str());
    gl.capture_done = true;
    return;
  }
  if (!gl.writer.append(stream, error)) {
    log("cannot write the capture: %s", error.c_str());
    gl.capture_done = true;
    return;
  }
  gl.written++;
  if (c.frames && gl.written >= c.frames) {
    finishCapture();
    gl.recording.store(false, std::memory_order_relaxed);
    notify("done\n");
  }
}

void setSwapTarget(void* display, unsigned long drawable) {
  t_swap_display = display;
  t_swap_drawable = drawable;
}

bool finishEndsFrame(const Context& c) {
  switch (config().finish) {
    case FinishMode::Always: return true;
    case FinishMode::Never: return false;
    case FinishMode::Auto: return c.singleBuffered() || c.api() == Context::Api::OSMesa;
  }
  return false;
}

void internalError(const char* where) noexcept {
  static std::atomic<bool> logged{false};
  if (!logged.exchange(true)) log("internal error in %s; recording stops, the program goes on unchanged", where);
  if (g) g->recording.store(false);
}

}  // namespace restyle::intercept
