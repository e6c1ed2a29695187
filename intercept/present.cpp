#include "intercept/present.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "intercept/control.h"
#include "intercept/empty.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/skip.h"
#include "intercept/textures.h"
#include "scene/info.h"
#include "export/mesh.h"
#include "scene/rsf.h"
#include "styles/style.h"
#include "vk/restyler.h"
#include "vk/watch.h"

namespace restyle::intercept {

namespace {

using Clock = std::chrono::steady_clock;

struct Request {
  enum Kind { Style, Param, Capture, Enabled, NextStyle } kind;
  std::string text;
  std::array<float, 4> value{};
  int step = 0;
  bool on = true;
};

// What other threads may touch: the queue and the status they read.
struct Shared {
  std::mutex mutex;
  std::deque<Request> requests;
  nlohmann::json status = nlohmann::json::object();
};

Shared& shared() {
  static Shared* s = new Shared;  // never destroyed: hooks may run during exit
  return *s;
}

struct Presenter {
  std::unique_ptr<vk::Restyler> restyler;
  vk::RenderSettings settings;
  FILE* stats = nullptr;
  uint64_t seen = 0, shown = 0;
  bool failed = false, enabled = true;
  std::string style_path, last_error;
  vk::Pixels pixels;
  Clock::time_point last_frame{};
  double fps = 0;
  // Params set through restyle ctl, as applied (clamped): a reload of the
  // same style file keeps them (keepParams).
  std::vector<std::pair<std::string, std::array<float, 4>>> set_params;
  EmptyFrames empty;  // frames with nothing to draw over the program (empty.h)
};

Presenter* g_presenter = nullptr;

// Between the program's thread and the worker, for the modes drawn there
// (headless, overlay): whether restyle's image is the one seen (set by the
// presenter at each frame it takes, read where the program ends its frames,
// for --skip-app-draws), and, once it went away while the program's draws
// were skipped, the first frame the program draws whole again: the overlay
// is hidden from that frame on, so the window never shows a frame whose
// draws were left out. kPending: not known yet.
constexpr uint64_t kPending = UINT64_MAX;
std::atomic<bool> g_showing{true};
std::atomic<uint64_t> g_whole_from{0};
std::atomic<uint64_t> g_seen{0};      // frames handed to the presenter
std::atomic<uint64_t> g_replaced{0};  // overlay frames a newer one replaced before they were drawn
// The presenter's count of images shown and whether it gave up, as the
// program's thread reads them while the worker may be drawing.
std::atomic<uint64_t> g_shown{0};
std::atomic<bool> g_failed{false};

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

const char* modeName(PresentMode m) {
  switch (m) {
    case PresentMode::Passthrough: return "passthrough";
    case PresentMode::Headless: return "headless";
    case PresentMode::Inplace: return "inplace";
    case PresentMode::Overlay: return "overlay";
  }
  return "?";
}

void fail(Presenter& p, const std::string& why) {
  log("%s; passing the program's rendering through", why.c_str());
  p.failed = true;
  g_failed.store(true);
  skip::stop("restyle stopped drawing");  // the program's own image is the one seen again
  p.restyler.reset();
  closeOverlay();  // no stale styled image over the program's own
}

bool start(Presenter& p, const PresentConfig& c) {
  if (!c.size.empty() && !vk::parseImageSize(c.size, p.settings.width, p.settings.height)) {
    fail(p, "RESTYLE_SIZE=" + c.size + ": expected WxH");
    return false;
  }
  p.settings.msaa = c.msaa == 4 ? 4 : 1;
  if (c.mode == PresentMode::Headless) {
    std::error_code ec;
    std::filesystem::create_directories(c.out_dir, ec);
    if (ec) {
      fail(p, "cannot create " + c.out_dir + ": " + ec.message());
      return false;
    }
  }
  if (c.fault == "device") {
    fail(p, "Vulkan: no device (injected by RESTYLE_FAULT=device)");
    return false;
  }
  vk::RestylerOptions ro;
  ro.device.device = c.device;
  ro.device.validate = c.validate;
  auto r = vk::Restyler::create(ro);
  if (!r) {
    fail(p, "Vulkan: " + r.error().str());
    return false;
  }
  p.restyler = std::move(*r);
  std::string error;
  if (c.fault == "pipeline" || !p.restyler->setStyle(c.style, error)) {
    // The error is "file:line: message" lines: print them as they are.
    if (c.fault == "pipeline") error = "pipeline creation failed (injected by RESTYLE_FAULT=pipeline)";
    log("%s", error.c_str());
    fail(p, "the style " + c.style + " does not load");
    return false;
  }
  p.style_path = c.style;
  startControlServer();  // restyle ctl (control.h): its own thread, requests queued for the frame boundary
  if (c.watch) {  // hot reload: the watcher's thread loads and compiles, the next frame swaps in
    vk::WatchOptions wo;
    wo.path = styles::resolveStylePath(c.style);
    std::string werr;
    auto w = vk::StyleWatcher::start(
        wo, [path = wo.path](const styles::Style&) { requestStyle(path); },
        [](const std::string& e) { log("%s", e.c_str()); }, werr);
    if (w) (void)w.release();  // runs for the process's life, as the presenter
    else log("--watch: %s; the style is not reloaded", werr.c_str());
  }
  if (!c.stats.empty()) {
    p.stats = std::fopen(c.stats.c_str(), "we");
    if (!p.stats) log("cannot write %s: %s", c.stats.c_str(), std::strerror(errno));
  }
  log("%s: style %s on %s", modeName(c.mode), p.restyler->style()->name.c_str(),
      p.restyler->context().info().name.c_str());
  return true;
}

// After a reload of the same style file: the params restyle ctl set keep
// their values where the param is still declared with the same type and the
// value is still in its range; the others go back to the file's default,
// said in one line. (Another style file starts from its own defaults.)
void keepParams(Presenter& p, const std::vector<styles::Param>& before) {
  const auto& now = p.restyler->style()->params;
  std::string dropped;
  std::vector<std::pair<std::string, std::array<float, 4>>> kept;
  for (const auto& [name, value] : p.set_params) {
    const styles::Param* old = nullptr;
    for (const auto& q : before)
      if (q.name == name) old = &q;
    const styles::Param* fresh = nullptr;
    for (const auto& q : now)
      if (q.name == name) fresh = &q;
    const char* why = nullptr;
    if (!fresh) why = "no longer declared";
    else if (old && old->type != fresh->type) why = "another type";
    else
      for (int k = 0; k < 4 && !why; ++k)
        if ((fresh->has_min && value[k] < fresh->min[k]) || (fresh->has_max && value[k] > fresh->max[k]))
          why = "out of the new range";
    if (why) {
      dropped += (dropped.empty() ? "" : ", ") + name + " (" + why + ")";
      continue;
    }
    p.restyler->renderer().setParam(name, value);
    kept.emplace_back(name, value);
  }
  p.set_params = std::move(kept);
  if (!dropped.empty()) log("reload: back to the default: %s", dropped.c_str());
}

// Requests queued by other threads, applied here, between frames.
void applyRequests(Presenter& p, const scene::Stream& stream) {
  std::deque<Request> todo;
  {
    std::lock_guard lock(shared().mutex);
    todo.swap(shared().requests);
  }
  for (Request& r : todo) {
    std::string error;
    switch (r.kind) {
      case Request::Style: {
        const std::string before_file = p.restyler->style()->file;
        const std::vector<styles::Param> before = p.restyler->style()->params;
        if (p.restyler->setStyle(r.text, error)) {
          if (p.restyler->style()->file == before_file) keepParams(p, before);
          else p.set_params.clear();
          p.style_path = r.text;
          p.last_error.clear();
          log("style %s", p.restyler->style()->name.c_str());
        } else {
          // The last good style keeps running.
          p.last_error = error;
          log("%s", error.c_str());
        }
        break;
      }
      case Request::NextStyle: {
        const auto names = styles::builtinStyleNames();
        const std::string now = p.restyler->style()->name;
        size_t i = 0;
        while (i < names.size() && names[i] != now) ++i;
        const size_t n = names.size();
        const size_t next = i == n ? 0 : (i + n + size_t(r.step % int(n) + int(n))) % n;
        if (p.restyler->setStyle(names[next], error)) {
          p.style_path = names[next];
          p.set_params.clear();
        } else {
          p.last_error = error;
        }
        break;
      }
      case Request::Param:
        if (!p.restyler->renderer().setParam(r.text, r.value)) {
          p.last_error = "the style has no param '" + r.text + "'";
          log("%s", p.last_error.c_str());
        } else {
          const auto& declared = p.restyler->style()->params;
          const auto values = p.restyler->renderer().paramValues();
          for (size_t i = 0; i < declared.size() && i < values.size(); ++i) {
            if (declared[i].name != r.text) continue;
            std::erase_if(p.set_params, [&](const auto& kv) { return kv.first == r.text; });
            p.set_params.emplace_back(r.text, values[i]);
          }
        }
        break;
      case Request::Capture: {
        // A mesh extension (.glb .gltf .ply .obj) writes the frame as a
        // mesh (export/mesh.h); anything else is a .rsf capture.
        scene::CaptureWriter w;
        const bool ok = exporter::isMeshFormat(exporter::formatOf(r.text))
                            ? exporter::exportMesh(stream, exporter::ExportOptions{}, r.text, error)
                            : w.open(r.text, error) && w.append(stream, error) && w.finish(error);
        if (!ok) {
          p.last_error = "capture: " + error;
          log("%s", p.last_error.c_str());
        } else {
          log("captured frame %llu to %s", static_cast<unsigned long long>(stream.frame), r.text.c_str());
        }
        break;
      }
      case Request::Enabled:
        p.enabled = r.on;
        break;
    }
  }
}

void publishStatus(const Presenter& p, const PresentConfig& c, const nlohmann::json* frame) {
  nlohmann::json s = {{"mode", modeName(c.mode)},
                      {"enabled", p.enabled && !p.failed},
                      {"failed", p.failed},
                      {"frames", g_seen.load()},
                      {"replaced", g_replaced.load()},
                      {"shown", p.shown},
                      {"empty", p.empty.count()},
                      {"fps", p.fps},
                      {"last_error", p.last_error}};
  s.update(skip::status());
  if (p.restyler && p.restyler->style()) {
    s["style"] = p.restyler->style()->name;
    s["style_file"] = p.restyler->style()->file;
    nlohmann::json params = nlohmann::json::object();
    const auto values = p.restyler->renderer().paramValues();
    const auto& declared = p.restyler->style()->params;
    for (size_t i = 0; i < declared.size() && i < values.size(); ++i) params[declared[i].name] = values[i];
    s["params"] = params;
  }
  std::lock_guard lock(shared().mutex);
  if (frame) s["frame"] = *frame;
  else if (shared().status.contains("frame")) s["frame"] = shared().status["frame"];
  shared().status = std::move(s);
}

void push(Request r) {
  std::lock_guard lock(shared().mutex);
  shared().requests.push_back(std::move(r));
}

}  // namespace

PresentConfig presentConfigFromEnv() {
  PresentConfig c;
  if (const char* v = env("RESTYLE_PRESENT")) {
    if (!std::strcmp(v, "headless")) c.mode = PresentMode::Headless;
    else if (!std::strcmp(v, "inplace")) c.mode = PresentMode::Inplace;
    else if (!std::strcmp(v, "overlay")) c.mode = PresentMode::Overlay;
    else if (std::strcmp(v, "passthrough") != 0) log("RESTYLE_PRESENT=%s: unknown mode; passing the program's rendering through", v);
  }
  c.style = env("RESTYLE_STYLE") ? env("RESTYLE_STYLE") : "passthrough";
  c.out_dir = env("RESTYLE_OUT") ? env("RESTYLE_OUT") : "restyle-out";
  if (const char* v = env("RESTYLE_STATS")) c.stats = v;
  if (const char* v = env("RESTYLE_SIZE")) c.size = v;
  if (const char* v = env("RESTYLE_DEVICE")) c.device = v;
  if (const char* v = env("RESTYLE_MSAA")) c.msaa = uint32_t(std::strtoul(v, nullptr, 10));
  if (const char* v = env("RESTYLE_EVERY")) c.every = std::max<uint64_t>(1, std::strtoull(v, nullptr, 10));
  if (const char* v = env("RESTYLE_VALIDATE")) c.validate = std::strcmp(v, "1") == 0;
  if (const char* v = env("RESTYLE_WATCH")) c.watch = std::strcmp(v, "1") == 0;
  if (const char* v = env("RESTYLE_FAULT")) c.fault = v;
  if (const char* v = env("RESTYLE_SKIP_APP_DRAWS")) c.skip_app_draws = std::strcmp(v, "1") == 0;
  if (const char* v = env("RESTYLE_F12_FORMAT")) {
    static const char* const kFormats[] = {"rsf", "glb", "gltf", "ply", "obj"};
    bool known = false;
    for (const char* f : kFormats) known = known || std::strcmp(v, f) == 0;
    if (known) c.f12_format = v;
    else log("RESTYLE_F12_FORMAT=%s is not one of rsf, glb, gltf, ply, obj; F12 writes .rsf", v);
  }
  return c;
}

void requestStyle(const std::string& s) { push({Request::Style, s}); }
void requestParam(const std::string& name, const std::array<float, 4>& v) {
  Request r{Request::Param, name};
  r.value = v;
  push(std::move(r));
}
void requestCapture(const std::string& path) { push({Request::Capture, path}); }
void requestEnabled(bool on) {
  Request r{Request::Enabled};
  r.on = on;
  push(std::move(r));
}
void requestNextStyle(int step) {
  Request r{Request::NextStyle};
  r.step = step;
  push(std::move(r));
}

nlohmann::json presentStatus() {
  std::lock_guard lock(shared().mutex);
  return shared().status;
}

namespace {

// One frame drawn and shown, on the thread given the frame (the program's
// for inplace and the first frame, restyle's worker for headless and
// overlay); `when` is when the program ended it; `draw`: not one of the
// frames --every leaves out.
uint64_t processFrame(const PresentConfig& c, const scene::Stream& stream, const FrameTarget& target,
                      Clock::time_point now, bool draw, bool on_worker) noexcept try {
  if (!g_presenter) {
    g_presenter = new Presenter;  // kept for the process's life, as the layer's other state
    start(*g_presenter, c);
  }
  Presenter& p = *g_presenter;
  if (p.failed) return p.shown;
  applyRequests(p, stream);
  if (p.seen > 0) {
    const double dt = std::chrono::duration<double>(now - p.last_frame).count();
    if (dt > 0) p.fps = p.fps == 0 ? 1.0 / dt : 0.9 * p.fps + 0.1 / dt;
  }
  p.last_frame = now;
  p.seen++;
  // Never blank (empty.h): a frame with nothing of the program's scene is
  // not shown over the program. Headless writes it all the same, marked.
  const std::string empty = p.empty.check(stream);
  const bool hold = !empty.empty() && c.mode != PresentMode::Headless;
  // --skip-app-draws may go on only while our image is the one seen: in
  // inplace every frame must be styled, since it replaces the program's.
  const bool showing = p.enabled && !hold && (c.mode != PresentMode::Inplace || c.every == 1);
  // Inplace: a frame whose draws were skipped is drawn styled all the same
  // (the program's image lacks them); skipping stops from the next frame.
  const bool skipped_here = c.mode == PresentMode::Inplace && skip::engaged();
  if (!on_worker) {
    skip::frameEnded(showing);
  } else {
    if (!showing && g_showing.load() && skip::engaged()) g_whole_from.store(kPending);
    g_showing.store(showing);
  }
  if (!p.enabled || !draw || (hold && !skipped_here)) {
    // The overlay hides from the first frame the program draws whole (its
    // last styled image stays until then, over skipped draws).
    const bool whole = stream.frame >= g_whole_from.load();
    if (c.mode == PresentMode::Overlay && !p.enabled) idleOverlay(target, whole);
    else if (c.mode == PresentMode::Overlay && hold) hideOverlay(target, whole);
    else if (c.mode == PresentMode::Overlay) idleOverlay(target, false);
    if (hold) {
      static const scene::Frame kNothing;
      nlohmann::json j = scene::frameJson(stream, kNothing, false);
      j["shown"] = false;
      publishStatus(p, c, &j);
    } else {
      publishStatus(p, c, nullptr);
    }
    return p.shown;
  }
  g_whole_from.store(0);
  vk::FrameTimes times;
  p.settings.frame = stream.frame;
  const auto t0 = Clock::now();
  if (c.fault == "render") {
    fail(p, "render: device lost (injected by RESTYLE_FAULT=render)");
    return p.shown;
  }
  if (c.fault == "slow") std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto st = p.restyler->render(stream, p.settings, p.pixels, &times);
  if (!st) {
    fail(p, "render: " + st.error().str());
    return p.shown;
  }
  std::string error, image;
  bool ok = true;
  const auto t_show = Clock::now();
  switch (c.mode) {
    case PresentMode::Headless: {
      char name[32];
      std::snprintf(name, sizeof name, "frame-%05llu.png", static_cast<unsigned long long>(p.shown));
      image = name;
      ok = vk::writePng((std::filesystem::path(c.out_dir) / name).string(), p.pixels, error);
      break;
    }
    case PresentMode::Inplace: ok = showInplace(p.pixels, target, error); break;
    case PresentMode::Overlay: ok = showOverlay(p.pixels, target, error); break;
    case PresentMode::Passthrough: break;
  }
  if (!ok) {
    fail(p, std::string(modeName(c.mode)) + ": " + error);
    return p.shown;
  }
  p.shown++;
  g_shown.store(p.shown);
  const auto t_end = Clock::now();
  nlohmann::json j = scene::frameJson(stream, p.restyler->frame(), false);
  j["style"] = p.restyler->style()->name;
  if (!image.empty()) j["image"] = image;
  if (c.skip_app_draws) j.update(skip::status());
  if (c.mode == PresentMode::Overlay) j["frames_replaced"] = g_replaced.load();
  const vk::ProgramTextureStats& tx = times.render.textures;
  j["textures_drawn"] = {{"used", tx.used},
                         {"uploaded", tx.uploaded},
                         {"uploaded_bytes", tx.uploaded_bytes},
                         {"resident_bytes", tx.resident_bytes},
                         {"mirrored_bytes", textures::heldBytes()}};
  using Ms = std::chrono::duration<double, std::milli>;
  j["render_ms"] = {{"build", times.build_ms},
                    {"buffers", times.buffers_ms},
                    {"upload", times.render.upload_ms},
                    {"draw", times.render.draw_ms},
                    {"readback", times.render.readback_ms},
                    {"show", Ms(t_end - t_show).count()},
                    {"total", Ms(t_end - t0).count()},
                    {"latency", Ms(t_end - now).count()}};
  if (p.stats) {
    std::fprintf(p.stats, "%s\n", j.dump().c_str());
    std::fflush(p.stats);
  }
  publishStatus(p, c, &j);
  if (c.validate && p.restyler->context().validationMessages())
    log("%u Vulkan validation messages so far", p.restyler->context().validationMessages());
  return p.shown;
} catch (...) {
  if (g_presenter) fail(*g_presenter, "internal error in the presenter");
  return g_presenter ? g_presenter->shown : 0;
}

// The pipeline of the headless and overlay modes (issue 6): the program's
// thread copies the finished frame's Stream into a job slot and goes on
// drawing frame N+1 while restyle's worker thread builds, renders and shows
// frame N, so the image shown is one frame behind the program's (the
// latency is in each stats line, render_ms.latency).
//
// Headless writes every frame: the program's thread waits while the worker
// is still busy with the frame before, so no frame is dropped.
//
// Overlay is a mailbox, as VK_PRESENT_MODE_MAILBOX_KHR: the program never
// waits for restyle. A frame ended while the worker is busy waits in its
// window's slot, and a newer frame of the same window replaces it (counted
// in frames_replaced); the worker then takes the oldest waiting window's
// frame. So the program runs at its own pace, and the overlay shows the
// newest frame restyle could draw.
//
// Inplace stays on the program's thread: it draws through the program's
// own GL context, which only that thread may use, into the back buffer
// about to be swapped, and an image one frame late would show frame N's
// style over frame N+1's program state. The overlay never touches the
// program's Display (its own X connection, the display's name read when
// the frame ended), so a program that closes its Display right after its
// swap is no hazard to the worker.
struct Job {
  scene::Stream stream;  // assigned into the last job's arrays: no allocation once they are large enough
  FrameTarget target;
  Clock::time_point when;
  bool draw = true;
  bool full = false;  // a waiting overlay slot holds a frame
};

struct Worker {
  std::mutex mutex;
  std::condition_variable cv;
  bool busy = false, quit = false;
  PresentConfig config;
  Job job;                  // the worker's while busy; the program's thread fills it only while idle
  std::vector<Job> waiting;  // overlay: one slot per window
  std::thread thread;
};

Worker* g_worker = nullptr;  // kept for the process's life, as the presenter
FrameTarget g_last_window;   // overlay: the window swapped last (under the layer's lock)
bool g_worker_stopped = false;  // joined at exit: later frames are drawn in place
pid_t g_owner = 0;              // the process the presenter belongs to

void fill(Job& to, const scene::Stream& stream, const FrameTarget& target, bool draw) {
  to.stream = stream;
  to.target = target;
  to.when = Clock::now();
  to.draw = draw;
}

// The waiting frame ended first, moved into the worker's job; false if none.
bool takeWaiting(Worker& w) {
  Job* first = nullptr;
  for (Job& j : w.waiting)
    if (j.full && (!first || j.when < first->when)) first = &j;
  if (!first) return false;
  std::swap(w.job.stream, first->stream);
  std::swap(w.job.target, first->target);
  w.job.when = first->when;
  w.job.draw = first->draw;
  first->full = false;
  return true;
}

void workerLoop(Worker& w) {
  std::unique_lock lock(w.mutex);
  for (;;) {
    w.cv.wait(lock, [&] { return w.busy || w.quit; });
    if (!w.busy) return;
    lock.unlock();
    processFrame(w.config, w.job.stream, w.job.target, w.job.when, w.job.draw, true);
    lock.lock();
    w.busy = takeWaiting(w);
    w.cv.notify_all();
  }
}

void waitIdle(Worker& w, std::unique_lock<std::mutex>& lock) {
  w.cv.wait(lock, [&] { return !w.busy; });
}

// At exit (programs that exit without destroying their context too): the
// frames in flight and waiting are finished, then the worker ends.
void stopWorker() {
  Worker* w = g_worker;
  if (!w || g_worker_stopped || getpid() != g_owner) return;
  {
    std::unique_lock lock(w->mutex);
    waitIdle(*w, lock);
    w->quit = true;
  }
  w->cv.notify_all();
  if (w->thread.joinable()) w->thread.join();
  g_worker_stopped = true;
}

// Hands the frame to the worker (started on the second frame); returns the
// images shown so far.
uint64_t handOff(const PresentConfig& c, const scene::Stream& stream, const FrameTarget& target, bool draw) {
  if (!g_worker) {
    // The first frame is drawn here, on the program's thread: it creates the
    // devices, and with them the Vulkan driver's own exit handlers (Mesa's
    // util_queue kills its threads at exit). stopWorker is registered after
    // them, so it runs before them (atexit runs in reverse order) and no
    // frame is in flight on the worker while the driver is torn down.
    if (!g_presenter) return processFrame(c, stream, target, Clock::now(), draw, false);
    auto* w = new Worker;
    w->config = c;
    w->thread = std::thread([w] { workerLoop(*w); });
    g_worker = w;
    std::atexit(stopWorker);
  }
  // Where the program ends its frame: the frame after it is drawn whole
  // unless restyle's image is the one seen.
  const bool showing = g_showing.load();
  if (!showing && g_whole_from.load() == kPending) g_whole_from.store(stream.frame + 1);
  skip::frameEnded(showing);

  Worker& w = *g_worker;
  std::unique_lock lock(w.mutex);
  if (c.mode == PresentMode::Headless) waitIdle(w, lock);
  const uint64_t shown = g_shown.load();
  if (g_failed.load()) return shown;
  if (!w.busy) {
    fill(w.job, stream, target, draw);
    w.busy = true;
    w.cv.notify_all();
  } else {
    Job* slot = nullptr;
    for (Job& j : w.waiting)
      if (j.full && j.target.drawable == target.drawable) slot = &j;
    if (slot) g_replaced.fetch_add(1);
    for (Job& j : w.waiting)
      if (!slot && !j.full) slot = &j;
    if (!slot) slot = &w.waiting.emplace_back();
    fill(*slot, stream, target, draw);
    slot->full = true;
  }
  // With a frame limit (RESTYLE_FRAMES) the frame that may reach it is
  // waited for, so the count the layer stops at is of images really shown.
  if (config().frames && shown + 1 >= config().frames) {
    waitIdle(w, lock);
    return g_shown.load();
  }
  return shown;
}

}  // namespace

void presentSwap(const PresentConfig& c, const FrameTarget& target) noexcept {
  if (c.mode == PresentMode::Overlay && target.drawable) g_last_window = target;
}

uint64_t presentFrame(const PresentConfig& c, const scene::Stream& stream, const FrameTarget& target) noexcept try {
  if (c.mode == PresentMode::Passthrough) return 0;
  const pid_t pid = getpid();
  if (!g_owner) g_owner = pid;
  // A forked child has no worker and shares the parent's device: it never
  // draws (its GL is passed through).
  if (pid != g_owner) return 0;
  const bool draw = g_seen.fetch_add(1) % c.every == 0;
  FrameTarget where = target;
  where.at_swap = stream.end == scene::FrameEnd::SwapBuffers;
  if (c.mode == PresentMode::Overlay) {
    // A frame the program ended by reading its pixels back (glReadPixels
    // before its swap: the layer then ends no frame at that swap) names no
    // window: it is shown on the window swapped last (presentSwap tells of
    // the swaps after such frames), the window programs read from; before
    // any swap it is not shown.
    const bool read_back = stream.end == scene::FrameEnd::ReadPixels || stream.end == scene::FrameEnd::CopyPixels ||
                           stream.end == scene::FrameEnd::CopyTexImage;
    if (!read_back) {
      if (target.drawable) g_last_window = target;
    } else {
      if (!g_last_window.drawable) return g_shown.load();
      where = g_last_window;
    }
  }
  if (c.mode == PresentMode::Inplace || g_worker_stopped) return processFrame(c, stream, where, Clock::now(), draw, false);
  return handOff(c, stream, where, draw);
} catch (...) {
  return 0;
}

}  // namespace restyle::intercept
