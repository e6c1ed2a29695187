#include "intercept/layer.h"

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <spawn.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "intercept/dispatch.h"
#include "intercept/frame_image.h"
#include "intercept/log.h"
#include "intercept/textures.h"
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
  bool exiting = false;       // in the unload path: the last frame is written, never shown
  std::unordered_map<unsigned long, unsigned long> glx_windows;  // GLXWindow -> X window
  // What exec'd children inherit (see childEnvironment): our file's name in
  // LD_PRELOAD, and with --follow-children the variables they get.
  std::string self_name;
  std::string follow_preload;
  std::vector<std::string> follow_vars;
  scene::CaptureWriter writer;
  int log_fd = 2;
};

std::once_flag g_once;
Global* g = nullptr;

thread_local Context* t_current = nullptr;
thread_local bool t_released = false;  // the thread made "no context" current
thread_local void* t_swap_display = nullptr;  // the glXSwapBuffers in progress on this thread
thread_local const char* t_swap_display_name = nullptr;  // its display's name, where there is no Display*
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

// path with ".PID" before its extension (cap.rsf -> cap.1234.rsf); "" stays "".
std::string withPid(const std::string& path) {
  if (path.empty()) return path;
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  const std::string pid = "." + std::to_string(::getpid());
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot == slash + 1)
    return path + pid;
  return path.substr(0, dot) + pid + path.substr(dot);
}

std::string_view baseName(std::string_view path) {
  const size_t slash = path.rfind('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

// LD_PRELOAD without the entries that name this library (ld.so splits the
// list at colons and spaces).
std::string withoutSelf(std::string_view preload, std::string_view self) {
  std::string out;
  size_t i = 0;
  while (i <= preload.size()) {
    size_t j = preload.find_first_of(": ", i);
    if (j == std::string_view::npos) j = preload.size();
    const std::string_view entry = preload.substr(i, j - i);
    if (!entry.empty() && baseName(entry) != self) {
      if (!out.empty()) out += ':';
      out += entry;
    }
    i = j + 1;
  }
  return out;
}

bool hasSelf(std::string_view preload, std::string_view self) {
  size_t i = 0;
  while (i <= preload.size()) {
    size_t j = preload.find_first_of(": ", i);
    if (j == std::string_view::npos) j = preload.size();
    if (j > i && baseName(preload.substr(i, j - i)) == self) return true;
    i = j + 1;
  }
  return false;
}

bool isLayerVariable(std::string_view kv) { return kv.rfind("RESTYLE_", 0) == 0; }

// Children get the layer only when asked (RESTYLE_FOLLOW_CHILDREN=1).
//
// Without it, the process's own environment loses what would load or
// configure the layer in a child: this library's entry in LD_PRELOAD and
// every RESTYLE_* variable. The program then sees the environment it would
// have had without restyle (getenv("LD_PRELOAD") included), and children
// started from it (execv, execvp, system, popen: they all pass environ) run
// without the layer. Programs that pass an environment of their own (a copy
// made before, main's envp) are cleaned in the exec hooks below. This is what
// apitrace and similar tools settle on: an environment marker would need the
// child to load the layer first to see it.
//
// With it, the environment is left as it is (less RESTYLE_NOTIFY_FD, whose
// descriptor is not inherited), and the exec hooks put LD_PRELOAD and the
// RESTYLE_* settings back into environments that lack them.
void prepareChildEnvironment(Global& gl) {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&prepareChildEnvironment), &info) && info.dli_fname)
    gl.self_name = std::string(baseName(info.dli_fname));
  if (gl.self_name.empty()) gl.self_name = "librestyle.so";
  ::unsetenv("RESTYLE_NOTIFY_FD");
  const char* preload = std::getenv("LD_PRELOAD");
  if (gl.config.follow_children) {
    if (preload) gl.follow_preload = preload;
    for (char** e = environ; e && *e; ++e)
      if (isLayerVariable(*e) && gl.follow_vars.size() < 64) gl.follow_vars.emplace_back(*e);
    return;
  }
  if (preload) {
    const std::string rest = withoutSelf(preload, gl.self_name);
    if (rest.empty()) ::unsetenv("LD_PRELOAD");
    else ::setenv("LD_PRELOAD", rest.c_str(), 1);
  }
  std::vector<std::string> names;
  for (char** e = environ; e && *e; ++e)
    if (isLayerVariable(*e)) names.emplace_back(std::string_view(*e).substr(0, std::string_view(*e).find('=')));
  for (const std::string& n : names) ::unsetenv(n.c_str());
}

void initialize() {
  g = new Global;
  Context::setFrameEndHook(textures::addFrameTextures);
  Config& c = g->config;
  // Opened (created) here, at load, whether or not anything is logged: the
  // e2e tests take the file's existence as proof that the layer loaded.
  if (const char* path = std::getenv("RESTYLE_LOG"); path && *path) {
    const int fd = ::open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd >= 0) g->log_fd = fd;
  }
  const char* self = program_invocation_short_name ? program_invocation_short_name : "";
  const char* disable = std::getenv("RESTYLE_DISABLE");
  c.inert = isWrapper(self) || (disable && std::strcmp(disable, "1") == 0);
  if (c.inert) return;

  if (const char* v = std::getenv("RESTYLE_CAPTURE"); v && *v) c.capture = v;
  const char* image = std::getenv("RESTYLE_CAPTURE_IMAGE");
  c.capture_image = image && std::strcmp(image, "1") == 0;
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
  const char* follow = std::getenv("RESTYLE_FOLLOW_CHILDREN");
  c.follow_children = follow && std::strcmp(follow, "1") == 0;
  if (c.follow_children) {
    // The first process that follows marks the tree with its pid; the
    // others are children, whose output files get their own names.
    const std::string me = std::to_string(::getpid());
    const char* root = std::getenv("RESTYLE_FOLLOW_ROOT");
    if (!root || !*root) ::setenv("RESTYLE_FOLLOW_ROOT", me.c_str(), 1);
    else c.child = me != root;
    if (c.child) {
      c.capture = withPid(c.capture);
      c.present.stats = withPid(c.present.stats);
      if (!c.present.out_dir.empty()) c.present.out_dir += "." + me;
    }
  }
  g->recording.store(c.record, std::memory_order_release);
  // A fork() without exec copies the layer with the parent's state, but not
  // its threads, and its Vulkan device, X connection and control socket stay
  // the parent's: the child passes its GL through, with or without
  // --follow-children (which is about programs the child execs).
  ::pthread_atfork(nullptr, nullptr, [] {
    g->forked_child = true;
    g->recording.store(false);
  });
  prepareChildEnvironment(*g);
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
// OpenGL ES has no GL_DOUBLEBUFFER (asking would raise GL_INVALID_ENUM for
// the program to find): its window surfaces are taken as double-buffered.
void initDrawable(Context& c) {
  using GetIntegerv = void (*)(uint32_t, int32_t*);
  using GetBooleanv = void (*)(uint32_t, uint8_t*);
  using GetString = const char* (*)(uint32_t);
  int32_t vp[4] = {0, 0, 0, 0};
  uint8_t dbl = 1;
  if (auto f = reinterpret_cast<GetIntegerv>(realProc(Cmd::glGetIntegerv))) f(0x0BA2, vp);   // GL_VIEWPORT
  const auto get_string = reinterpret_cast<GetString>(realProc(Cmd::glGetString));
  const char* version = get_string ? get_string(0x1F02) : nullptr;  // GL_VERSION
  const bool es = version && !std::strncmp(version, "OpenGL ES", 9);
  if (auto f = reinterpret_cast<GetBooleanv>(realProc(Cmd::glGetBooleanv)); f && !es) f(0x0C32, &dbl);  // GL_DOUBLEBUFFER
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
    // The last frame goes to the capture only: at exit the program's X
    // connection may be closed and its context gone (never destroyed), and
    // the Vulkan driver may already have run its own exit handlers.
    g->exiting = true;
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
  if (!ok || !gl.config.record || gl.forked_child) return;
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

// Where the frame ending on this thread was drawn: the swap in progress.
FrameTarget currentTarget() {
  FrameTarget target;
  target.api = uint8_t(t_current ? t_current->api() : Context::Api::Unknown);
  target.display = t_swap_display;
  target.drawable = t_swap_drawable;
  if (t_swap_display) {
    // libX11 is loaded wherever a GLX program runs; its Display is read
    // here, on the thread that owns it, never later.
    using DisplayStringFn = char* (*)(void*);
    static const auto display_string = reinterpret_cast<DisplayStringFn>(realDlsym(RTLD_DEFAULT, "XDisplayString"));
    if (const char* name = display_string ? display_string(t_swap_display) : nullptr) target.display_name = name;
  } else if (t_swap_display_name) {
    target.display_name = t_swap_display_name;
  }
  return target;
}

void swapEndedNoFrame() {
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  if (gl.config.present.mode == PresentMode::Passthrough || gl.exiting) return;
  presentSwap(gl.config.present, currentTarget());
}

// The program's own image of a frame about to be captured (--with-image);
// a frame whose image cannot be read is stored without one, logged once.
void readCapturedImage(const scene::Stream& stream, scene::FrameExtras& extras) {
  std::string why;
  if (readFrameImage(currentTarget(), extras.image, why)) return;
  static std::atomic<bool> logged{false};
  if (!logged.exchange(true))
    log("frame %llu: the program's image is not stored: %s (said once)", static_cast<unsigned long long>(stream.frame),
        why.c_str());
}

void submitFrame(scene::Stream& stream, bool dropped) {
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  stream.frame = gl.next_frame++;
  const Config& c = gl.config;
  scene::FrameExtras extras;
  // Read before inplace draws over it.
  const bool captured = !c.capture.empty() && !gl.capture_done && !dropped && stream.frame >= c.skip;
  if (captured && c.capture_image && !gl.exiting) readCapturedImage(stream, extras);
  if (c.present.mode != PresentMode::Passthrough && !gl.exiting && !gl.capture_done && !dropped &&
      stream.frame >= c.skip) {
    gl.written = presentFrame(c.present, stream, currentTarget());
    if (c.frames && gl.written >= c.frames) {
      gl.capture_done = true;
      gl.recording.store(false, std::memory_order_relaxed);
      notify("done\n");
    }
  }
  if (!captured || gl.capture_done) return;
  std::string error;
  if (!gl.writer.isOpen() && !gl.writer.open(c.capture, error)) {
    log("cannot write the capture: %s", error.c_str());
    gl.capture_done = true;
    return;
  }
  if (!gl.writer.append(stream, error, &extras)) {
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

void setSwapTarget(void* display, unsigned long drawable, const char* display_name) {
  t_swap_display = display;
  t_swap_display_name = display_name;
  t_swap_drawable = drawable ? xWindowOf(drawable) : 0;
}

void glxWindowCreated(unsigned long glx_window, unsigned long x_window) try {
  if (!glx_window) return;
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  gl.glx_windows[glx_window] = x_window;
} catch (...) {
  internalError(__func__);
}

void glxWindowDestroyed(unsigned long glx_window) try {
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  gl.glx_windows.erase(glx_window);
} catch (...) {
  internalError(__func__);
}

unsigned long xWindowOf(unsigned long drawable) {
  Global& gl = global();
  std::lock_guard lock(gl.mutex);
  auto it = gl.glx_windows.find(drawable);
  return it == gl.glx_windows.end() ? drawable : it->second;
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

// ---------------------------------------------------------------- exec and spawn

namespace restyle::intercept {
namespace {

// The environment an exec'd child gets from envp (see
// prepareChildEnvironment): envp itself when it needs no change, which is
// the case for environ, so that a child of vfork() allocates nothing.
class ChildEnv {
 public:
  explicit ChildEnv(char* const* envp) : envp_(envp) {
    if (!g || g->config.inert || !envp) return;
    const Global& gl = *g;
    const bool follow = gl.config.follow_children;
    bool change = false;
    bool has_preload = false;
    // Which of follow_vars (at most 64: prepareChildEnvironment) envp has;
    // a bit mask, so that an unchanged environment costs no allocation.
    const size_t nvars = gl.follow_vars.size();
    uint64_t have = 0;
    for (char* const* e = envp; *e; ++e) {
      const std::string_view kv(*e);
      if (kv.rfind("LD_PRELOAD=", 0) == 0) {
        has_preload = true;
        if (hasSelf(kv.substr(11), gl.self_name) != follow) change = true;
      } else if (kv.rfind("RESTYLE_NOTIFY_FD=", 0) == 0) {
        change = true;
      } else if (isLayerVariable(kv)) {
        if (!follow) change = true;
        const std::string_view name = kv.substr(0, kv.find('=') + 1);
        for (size_t i = 0; i < nvars; ++i)
          if (std::string_view(gl.follow_vars[i]).substr(0, name.size()) == name) have |= uint64_t(1) << i;
      }
    }
    const uint64_t all = nvars == 64 ? ~uint64_t(0) : (uint64_t(1) << nvars) - 1;
    if (follow && ((!has_preload && !gl.follow_preload.empty()) || have != all)) change = true;
    if (!change) return;
    for (char* const* e = envp; *e; ++e) {
      const std::string_view kv(*e);
      if (kv.rfind("RESTYLE_NOTIFY_FD=", 0) == 0) continue;
      if (kv.rfind("LD_PRELOAD=", 0) == 0) {
        std::string rest = withoutSelf(kv.substr(11), gl.self_name);
        if (follow && !gl.follow_preload.empty()) {
          // Ours first, as restyle run put it (a sanitizer runtime before us).
          std::string merged = gl.follow_preload;
          if (!rest.empty()) merged += ":" + rest;
          rest = std::move(merged);
        }
        if (!rest.empty()) strings_.push_back("LD_PRELOAD=" + rest);
        continue;
      }
      if (isLayerVariable(kv)) {
        if (follow) strings_.emplace_back(kv);
        continue;
      }
      strings_.emplace_back(kv);
    }
    if (follow) {
      if (!has_preload && !gl.follow_preload.empty()) strings_.push_back("LD_PRELOAD=" + gl.follow_preload);
      for (size_t i = 0; i < nvars; ++i)
        if (!(have & (uint64_t(1) << i))) strings_.push_back(gl.follow_vars[i]);
    }
    for (std::string& s : strings_) pointers_.push_back(s.data());
    pointers_.push_back(nullptr);
    envp_ = pointers_.data();
  }
  char* const* get() const { return envp_; }

 private:
  char* const* envp_;
  std::vector<std::string> strings_;
  std::vector<char*> pointers_;
};

template <class F>
F realLibc(const char* name) {
  return reinterpret_cast<F>(realDlsym(RTLD_NEXT, name));
}

}  // namespace
}  // namespace restyle::intercept

// The exec and spawn functions that take an environment of the program's
// own. (execv, execvp, execl, execlp, system and popen pass environ, which
// prepareChildEnvironment has already cleaned.) Nothing here throws out:
// when the environment cannot be built, the program's own is used.
namespace {
template <class Fn>
int withChildEnv(char* const* envp, Fn&& call) {
  try {
    restyle::intercept::ChildEnv env(envp);
    return call(env.get());
  } catch (...) {
    return call(envp);
  }
}
}  // namespace

extern "C" __attribute__((visibility("default"))) int execve(const char* path, char* const argv[], char* const envp[]) {
  using Fn = int (*)(const char*, char* const[], char* const[]);
  static const Fn real = restyle::intercept::realLibc<Fn>("execve");
  if (!real) {
    errno = ENOSYS;
    return -1;
  }
  return withChildEnv(envp, [&](char* const* e) { return real(path, argv, e); });
}

extern "C" __attribute__((visibility("default"))) int execvpe(const char* file, char* const argv[], char* const envp[]) {
  using Fn = int (*)(const char*, char* const[], char* const[]);
  static const Fn real = restyle::intercept::realLibc<Fn>("execvpe");
  if (!real) {
    errno = ENOSYS;
    return -1;
  }
  return withChildEnv(envp, [&](char* const* e) { return real(file, argv, e); });
}

extern "C" __attribute__((visibility("default"))) int fexecve(int fd, char* const argv[], char* const envp[]) {
  using Fn = int (*)(int, char* const[], char* const[]);
  static const Fn real = restyle::intercept::realLibc<Fn>("fexecve");
  if (!real) {
    errno = ENOSYS;
    return -1;
  }
  return withChildEnv(envp, [&](char* const* e) { return real(fd, argv, e); });
}

// execle(path, arg0, ..., NULL, envp): the same as execve with the list.
extern "C" __attribute__((visibility("default"))) int execle(const char* path, const char* arg, ...) {
  size_t n = 1;
  va_list ap;
  va_start(ap, arg);
  while (va_arg(ap, const char*)) ++n;
  va_end(ap);
  // On the stack: a child of vfork() must not allocate.
  const char** argv = static_cast<const char**>(__builtin_alloca((n + 1) * sizeof(char*)));
  va_start(ap, arg);
  argv[0] = arg;
  for (size_t i = 1; i <= n; ++i) argv[i] = i < n ? va_arg(ap, const char*) : nullptr;
  (void)va_arg(ap, const char*);  // the NULL that ends the list
  char* const* envp = va_arg(ap, char* const*);
  va_end(ap);
  return execve(path, const_cast<char* const*>(argv), envp);
}

extern "C" __attribute__((visibility("default"))) int posix_spawn(pid_t* pid, const char* path,
                                                                  const posix_spawn_file_actions_t* actions,
                                                                  const posix_spawnattr_t* attr, char* const argv[],
                                                                  char* const envp[]) {
  using Fn = int (*)(pid_t*, const char*, const posix_spawn_file_actions_t*, const posix_spawnattr_t*, char* const[],
                     char* const[]);
  static const Fn real = restyle::intercept::realLibc<Fn>("posix_spawn");
  if (!real) return ENOSYS;
  return withChildEnv(envp, [&](char* const* e) { return real(pid, path, actions, attr, argv, e); });
}

extern "C" __attribute__((visibility("default"))) int posix_spawnp(pid_t* pid, const char* file,
                                                                   const posix_spawn_file_actions_t* actions,
                                                                   const posix_spawnattr_t* attr, char* const argv[],
                                                                   char* const envp[]) {
  using Fn = int (*)(pid_t*, const char*, const posix_spawn_file_actions_t*, const posix_spawnattr_t*, char* const[],
                     char* const[]);
  static const Fn real = restyle::intercept::realLibc<Fn>("posix_spawnp");
  if (!real) return ENOSYS;
  return withChildEnv(envp, [&](char* const* e) { return real(pid, file, actions, attr, argv, e); });
}
