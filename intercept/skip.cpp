#include "intercept/skip.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <unordered_map>

#include "intercept/glsl/capture.h"
#include "intercept/hooks.h"
#include "intercept/log.h"

namespace restyle::intercept::skip {

namespace {

// Per GL context: what decides whether its draws are candidates.
struct State {
  uint32_t draw_fb = 0, read_fb = 0;
  uint32_t queries = 0;  // bit per query target (and index) active
  bool feedback = false;
  bool discard_known = false, discard_ok = false;
};

struct Global {
  std::mutex mutex;
  std::unordered_map<const Context*, State> contexts;
  std::string why_stopped;  // under mutex
};

Global& global() {
  static Global* g = new Global;  // never destroyed: hooks may run during exit
  return *g;
}

// The option, read once: on in the overlay and inplace modes only.
bool optionOn() {
  static const bool on = [] {
    const Config& c = config();
    return c.present.skip_app_draws &&
           (c.present.mode == PresentMode::Overlay || c.present.mode == PresentMode::Inplace);
  }();
  return on;
}

std::atomic<bool> g_engaged{false}, g_stopped{false}, g_lists_have_clear{false};
std::atomic<uint64_t> g_frames{0}, g_skipped{0}, g_forwarded{0};

thread_local const Context* t_ctx = nullptr;
thread_local State* t_state = nullptr;
thread_local bool t_in_begin = false, t_skip_begin = false;

State* stateOf(const Context* c) {
  if (!c) return nullptr;
  if (c == t_ctx) return t_state;
  Global& g = global();
  std::lock_guard lock(g.mutex);
  t_ctx = c;
  t_state = &g.contexts[c];  // nodes are stable; contexts are never freed
  return t_state;
}

// GL_RASTERIZER_DISCARD exists from GL 3.0 and OpenGL ES 3.0, and with
// EXT_transform_feedback; enabling it elsewhere would raise an error the
// program could see. Asked once per context, outside glBegin/glEnd.
bool discardSupported(State& s) {
  if (s.discard_known) return s.discard_ok;
  s.discard_known = true;
  auto get = RESTYLE_REAL(glGetString);
  const char* v = get ? reinterpret_cast<const char*>(get(GL_VERSION)) : nullptr;
  if (!v) return s.discard_ok = false;
  if (!std::strncmp(v, "OpenGL ES ", 10)) v += 10;
  if (std::atoi(v) >= 3) return s.discard_ok = true;
  const char* ext = reinterpret_cast<const char*>(get(GL_EXTENSIONS));
  return s.discard_ok = ext && std::strstr(ext, "GL_EXT_transform_feedback");
}

// Is the context's next draw a candidate, from the state followed so far?
bool candidate(State*& out, bool arrays) {
  if (!g_engaged.load(std::memory_order_relaxed)) return false;
  Context* c = recordingContext();
  if (!c) return false;
  State* s = stateOf(c);
  if (!s || s->draw_fb != 0 || s->queries || s->feedback || !discardSupported(*s)) return false;
  // Draws restyle does not capture are drawn by the program: restyle's image lacks them.
  if (scene::NotCaptured why; c->stageReason(why) &&
                              !(arrays && why == scene::NotCaptured::ShaderProgram && glsl::capturable(c)))
    return false;
  // The program's own discard (set directly, by glPopAttrib or inside a
  // list) is left alone: asked, not followed.
  auto is_enabled = RESTYLE_REAL(glIsEnabled);
  if (!is_enabled || is_enabled(GL_RASTERIZER_DISCARD)) return false;
  out = s;
  return true;
}

void count(bool skipped) {
  if (!optionOn()) return;
  (skipped ? g_skipped : g_forwarded).fetch_add(1, std::memory_order_relaxed);
}

uint32_t queryBit(uint32_t target, uint32_t index) {
  switch (target) {
    case GL_SAMPLES_PASSED: return 1u << 0;
    case GL_ANY_SAMPLES_PASSED: return 1u << 1;
    case GL_ANY_SAMPLES_PASSED_CONSERVATIVE: return 1u << 2;
    case GL_TIME_ELAPSED: return 1u << 3;
    case GL_PRIMITIVES_GENERATED: return 1u << (4 + (index & 3));
    case GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN: return 1u << (8 + (index & 3));
    default: return 1u << 31;  // any other: active until its end
  }
}

}  // namespace

bool draw(bool arrays) {
  if (!optionOn() || t_in_begin) return false;
  // Compiled into a list (GL_COMPILE draws nothing): counted when the list runs.
  if (Context* c = recordingContext(); c && c->compiling()) return false;
  State* s = nullptr;
  const bool skipped = candidate(s, arrays);
  count(skipped);
  return skipped;
}

void enter() {
  if (auto f = RESTYLE_REAL(glEnable)) f(GL_RASTERIZER_DISCARD);
}
void leave() {
  if (auto f = RESTYLE_REAL(glDisable)) f(GL_RASTERIZER_DISCARD);
}

void begin(uint32_t mode) {
  if (!optionOn()) return;
  // An invalid mode or a nested glBegin is an error GL reports; leave it to GL.
  if (t_in_begin || mode > GL_POLYGON) return;
  t_skip_begin = draw();
  if (t_skip_begin) enter();
  t_in_begin = true;
}

void end() {
  if (!optionOn() || !t_in_begin) return;
  t_in_begin = false;
  if (t_skip_begin) leave();
  t_skip_begin = false;
}

void bindFramebuffer(uint32_t target, uint32_t fb) {
  if (!optionOn()) return;
  State* s = stateOf(recordingContext());
  if (!s) return;
  // A name GL refuses leaves the binding as it was; taking any non-zero name
  // as bound only makes us forward more.
  if (target == GL_FRAMEBUFFER || target == GL_DRAW_FRAMEBUFFER) s->draw_fb = fb;
  if (target == GL_FRAMEBUFFER || target == GL_READ_FRAMEBUFFER) s->read_fb = fb;
}

void beginQuery(uint32_t target, uint32_t index) {
  if (!optionOn()) return;
  if (State* s = stateOf(recordingContext())) s->queries |= queryBit(target, index);
}

void endQuery(uint32_t target, uint32_t index) {
  if (!optionOn()) return;
  if (State* s = stateOf(recordingContext())) {
    const uint32_t bit = queryBit(target, index);
    if (bit != 1u << 31) s->queries &= ~bit;
  }
}

void transformFeedback(bool active) {
  if (!optionOn()) return;
  if (State* s = stateOf(recordingContext())) s->feedback = active;
}

void clearCompiled() { g_lists_have_clear.store(true, std::memory_order_relaxed); }

bool listsHaveClear() { return g_lists_have_clear.load(std::memory_order_relaxed); }

void read(const char* command, bool read_fb_matters) {
  if (!optionOn() || g_stopped.load(std::memory_order_relaxed)) return;
  if (read_fb_matters) {
    Context* c = recordingContext();
    State* s = stateOf(c);
    // Compiled into a list, it reads whatever is bound when the list runs.
    if (s && s->read_fb != 0 && !(c && c->compiling())) return;
  }
  stop(command);
}

void stop(const char* why) {
  if (!optionOn() || g_stopped.exchange(true)) return;
  g_engaged.store(false);
  {
    Global& g = global();
    std::lock_guard lock(g.mutex);
    g.why_stopped = why;
  }
  log("--skip-app-draws: %s; the program's own draws are drawn from now on", why);
}

void frameEnded(bool showing) {
  if (!optionOn() || g_stopped.load(std::memory_order_relaxed)) return;
  const uint64_t n = g_frames.fetch_add(1, std::memory_order_relaxed) + 1;
  g_engaged.store(showing && n >= kWarmupFrames, std::memory_order_relaxed);
}

bool engaged() { return g_engaged.load(std::memory_order_relaxed); }

nlohmann::json status() {
  nlohmann::json j = nlohmann::json::object();
  if (!optionOn()) {
    j["skip_app_draws"] = "off";
    return j;
  }
  std::string state = g_engaged.load() ? "skipping" : "warming up";
  if (g_stopped.load()) {
    Global& g = global();
    std::lock_guard lock(g.mutex);
    state = "stopped: " + g.why_stopped;
  }
  j["skip_app_draws"] = state;
  j["app_draws_skipped"] = g_skipped.load();
  j["app_draws_forwarded"] = g_forwarded.load();
  return j;
}

}  // namespace restyle::intercept::skip
