// restyle view --out DIR: a captured frame, redrawn after every good edit of
// its style (see view.h).
#include "cli/view.h"

#include <signal.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>

#include "cli/render.h"
#include "scene/rsf.h"
#include "styles/style.h"
#include "vk/restyler.h"
#include "vk/watch.h"

namespace restyle::cli {

namespace {

namespace fs = std::filesystem;

volatile sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

using Mat4 = std::array<float, 16>;  // column-major, as GL

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

// The mean eye-space position of the stream's vertices.
std::array<float, 3> eyeCentroid(const scene::Stream& s) {
  double sum[3] = {0, 0, 0};
  uint64_t n = 0;
  for (const auto& b : s.batches) {
    if (b.transform >= s.transforms.size()) continue;
    const Mat4& m = s.transforms[b.transform].modelview;
    const uint32_t stride = scene::layoutOf(b.attribs).stride;
    const float* v = s.vertices(b);
    for (uint32_t i = 0; i < b.vertex_count; ++i, v += stride) {
      float e[4];
      for (int r = 0; r < 4; ++r) e[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r] * v[3];
      if (!(std::fabs(e[3]) > 1e-12f) || !std::isfinite(e[0] + e[1] + e[2])) continue;
      for (int k = 0; k < 3; ++k) sum[k] += e[k] / e[3];
      ++n;
    }
  }
  if (!n) return {0, 0, 0};
  return {float(sum[0] / n), float(sum[1] / n), float(sum[2] / n)};
}

// Every modelview turned by degrees about the eye-space vertical axis
// through centre: the camera orbits the scene.
void orbit(scene::Stream& s, const std::array<float, 3>& c, double degrees) {
  const double a = degrees * M_PI / 180.0;
  const float co = float(std::cos(a)), si = float(std::sin(a));
  Mat4 to{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, c[0], c[1], c[2], 1};
  Mat4 back{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -c[0], -c[1], -c[2], 1};
  Mat4 rot{co, 0, -si, 0, 0, 1, 0, 0, si, 0, co, 0, 0, 0, 0, 1};
  const Mat4 m = mul(to, mul(rot, back));
  for (auto& t : s.transforms) t.modelview = mul(m, t.modelview);
}

// What the watcher's thread hands to the main thread.
struct Event {
  std::optional<styles::Style> style;  // a good reload
  std::string error;                   // or a broken edit
};

struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<Event> events;
  void push(Event e) {
    {
      std::lock_guard lock(mutex);
      events.push_back(std::move(e));
    }
    cv.notify_one();
  }
};

}  // namespace

int runView(const ViewOptions& o) {
  if (o.out.empty()) {
    std::fprintf(stderr,
                 "restyle: view: this build draws headless only: give --out DIR (the window form is not built yet)\n");
    return 2;
  }
  std::vector<scene::Stream> frames;
  std::string error;
  if (!scene::loadCapture(o.input, frames, error)) {
    std::fprintf(stderr, "restyle: %s\n", error.c_str());
    return 2;
  }
  if (frames.empty()) {
    std::fprintf(stderr, "restyle: %s holds no frames\n", o.input.c_str());
    return 2;
  }
  if (o.frame >= frames.size()) {
    std::fprintf(stderr, "restyle: --frame %llu: %s holds frames 0..%zu\n", static_cast<unsigned long long>(o.frame),
                 o.input.c_str(), frames.size() - 1);
    return 2;
  }
  vk::RenderSettings settings;
  if (!o.size.empty() && !parseSize(o.size, settings.width, settings.height)) {
    std::fprintf(stderr, "restyle: --size %s: expected WxH, each 1..16384\n", o.size.c_str());
    return 2;
  }
  settings.msaa = o.msaa;
  const std::string style_path = styles::resolveStylePath(o.style);
  if (style_path.empty()) {
    std::fprintf(stderr, "restyle: --style %s: no such built-in style or file (restyle styles)\n", o.style.c_str());
    return 2;
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::fprintf(stderr, "restyle: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
    return 2;
  }

  vk::RestylerOptions ro;
  ro.device.device = o.device;
  auto created = vk::Restyler::create(ro);
  if (!created) {
    std::fprintf(stderr, "restyle: Vulkan: %s\n", created.error().str().c_str());
    return 1;
  }
  vk::Restyler& r = **created;

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  std::string shown_error;  // the last error printed: each distinct one once
  auto report = [&](const std::string& e) {
    if (e == shown_error) return;
    shown_error = e;
    std::fprintf(stderr, "%s\n", e.c_str());
    std::fflush(stderr);
  };
  bool have_style = r.setStyle(style_path, error);
  if (!have_style) report(error);

  Inbox inbox;
  vk::WatchOptions wo;
  wo.path = style_path;
  wo.compiler = &r.compiler();
  wo.debounce_ms = o.debounce_ms;
  std::string werr;
  auto watcher = vk::StyleWatcher::start(
      wo, [&inbox](const styles::Style& s) { inbox.push({s, {}}); },
      [&inbox](const std::string& e) { inbox.push({std::nullopt, e}); }, werr);
  if (!watcher) {
    std::fprintf(stderr, "restyle: cannot watch %s: %s\n", style_path.c_str(), werr.c_str());
    return 1;
  }

  const scene::Stream& stream = frames[o.frame];
  const std::array<float, 3> centre = o.orbit_degrees != 0 ? eyeCentroid(stream) : std::array<float, 3>{};
  uint64_t images = 0;
  vk::Pixels pixels;
  // Draws the frame in the active style as the next view-NNNN.png.
  auto draw = [&]() -> bool {
    vk::FrameTimes times;
    settings.frame = stream.frame;
    scene::Stream turned;
    if (o.orbit_degrees != 0) {
      turned = stream;
      orbit(turned, centre, o.orbit_degrees * double(images));
    }
    vk::Status st = r.render(o.orbit_degrees != 0 ? turned : stream, settings, pixels, &times);
    if (!st) {
      std::fprintf(stderr, "restyle: render: %s\n", st.error().str().c_str());
      return false;
    }
    char name[32];
    std::snprintf(name, sizeof name, "view-%04llu.png", static_cast<unsigned long long>(images));
    const std::string png = (fs::path(o.out) / name).string();
    std::string e;
    if (!vk::writePng(png, pixels, e)) {
      std::fprintf(stderr, "restyle: %s\n", e.c_str());
      return false;
    }
    if (images == 0)
      std::printf("restyle: view %s -> %s (watching %zu files; Ctrl-C ends)\n", r.style()->name.c_str(), png.c_str(),
                  watcher->files().size());
    else
      std::printf("restyle: reloaded %s -> %s\n", r.style()->name.c_str(), png.c_str());
    std::fflush(stdout);
    ++images;
    return true;
  };
  if (have_style && !draw()) return 1;
  if (!have_style) {
    std::printf("restyle: view: waiting for %s to load (edit it to retry)\n", style_path.c_str());
    std::fflush(stdout);
  }

  while (!g_stop && !(o.exit_after && images >= o.exit_after)) {
    std::deque<Event> todo;
    {
      std::unique_lock lock(inbox.mutex);
      inbox.cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return !inbox.events.empty(); });
      todo.swap(inbox.events);
    }
    for (Event& ev : todo) {
      if (o.exit_after && images >= o.exit_after) break;
      if (!ev.style) {
        report(ev.error);
        continue;
      }
      // Compiled by the watcher: only the pipelines are built here.
      std::string e;
      if (!r.renderer().setStyle(*ev.style, e)) {
        report(e);
        continue;
      }
      shown_error.clear();
      if (!draw()) return 1;
    }
  }
  watcher.reset();
  return 0;
}

}  // namespace restyle::cli
