// restyle view: a captured frame, redrawn after every good edit of its style
// (see view.h), into DIR/view-NNNN.png or into a window of its own.
#include "cli/view.h"

#include <poll.h>
#include <signal.h>
#include <xcb/xcb.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>

#include <vulkan/vulkan.h>
#include <vulkan/vulkan_xcb.h>

#include "cli/render.h"
#include "cli/sheet.h"
#include "scene/rsf.h"
#include "styles/style.h"
#include "vk/restyler.h"
#include "vk/swapchain.h"
#include "vk/watch.h"

namespace restyle::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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

// Every modelview turned by yaw degrees about the eye-space vertical axis
// and then pitch degrees about the horizontal one, both through centre: the
// camera orbits the scene.
void orbit(scene::Stream& s, const std::array<float, 3>& c, double yaw, double pitch) {
  const float cy = float(std::cos(yaw * M_PI / 180)), sy = float(std::sin(yaw * M_PI / 180));
  const float cp = float(std::cos(pitch * M_PI / 180)), sp = float(std::sin(pitch * M_PI / 180));
  const Mat4 to{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, c[0], c[1], c[2], 1};
  const Mat4 back{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -c[0], -c[1], -c[2], 1};
  const Mat4 ry{cy, 0, -sy, 0, 0, 1, 0, 0, sy, 0, cy, 0, 0, 0, 0, 1};
  const Mat4 rx{1, 0, 0, 0, 0, cp, sp, 0, 0, -sp, cp, 0, 0, 0, 0, 1};
  const Mat4 m = mul(to, mul(rx, mul(ry, back)));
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
  std::deque<Event> take(std::chrono::milliseconds wait) {
    std::unique_lock lock(mutex);
    if (wait.count() > 0) cv.wait_for(lock, wait, [&] { return !events.empty(); });
    std::deque<Event> todo;
    todo.swap(events);
    return todo;
  }
};

// What both forms share: the restyler, the watcher and the reports.
struct Session {
  const ViewOptions& o;
  vk::Restyler& r;
  const scene::Stream& stream;
  std::array<float, 3> centre{};
  Inbox inbox;
  std::unique_ptr<vk::StyleWatcher> watcher;
  std::string error;  // the error shown last; empty while the style is good
  bool have_style = false;

  Session(const ViewOptions& options, vk::Restyler& restyler, const scene::Stream& s)
      : o(options), r(restyler), stream(s) {}

  void report(const std::string& e) {
    if (e == error) return;  // each distinct error once
    error = e;
    std::fprintf(stderr, "%s\n", e.c_str());
    std::fflush(stderr);
  }

  bool start(const std::string& style_path, std::string& why) {
    std::string e;
    have_style = r.setStyle(style_path, e);
    if (!have_style) report(e);
    vk::WatchOptions wo;
    wo.path = style_path;
    wo.compiler = &r.compiler();
    wo.debounce_ms = o.debounce_ms;
    watcher = vk::StyleWatcher::start(
        wo, [this](const styles::Style& s) { inbox.push({s, {}}); },
        [this](const std::string& err) { inbox.push({std::nullopt, err}); }, why);
    return watcher != nullptr;
  }

  // Applies what the watcher sent; calls on_style after each style made
  // active (false from it stops). False when on_style said stop.
  template <class F>
  bool apply(std::chrono::milliseconds wait, F&& on_style) {
    for (Event& ev : inbox.take(wait)) {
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
      error.clear();
      have_style = true;
      if (!on_style()) return false;
    }
    return true;
  }

  vk::Status render(vk::RenderSettings settings, double yaw, double pitch, vk::Pixels& pixels) {
    settings.frame = stream.frame;
    if (yaw == 0 && pitch == 0) return r.render(stream, settings, pixels);
    scene::Stream turned = stream;
    orbit(turned, centre, yaw, pitch);
    return r.render(turned, settings, pixels);
  }
};

// --- headless: DIR/view-NNNN.png -----------------------------------------

int runHeadless(Session& s, const vk::RenderSettings& settings) {
  const ViewOptions& o = s.o;
  uint64_t images = 0;
  vk::Pixels pixels;
  auto draw = [&]() -> bool {
    const double yaw = o.orbit_degrees * double(images);
    auto st = s.render(settings, yaw, 0, pixels);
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
      std::printf("restyle: view %s -> %s (watching %zu files; Ctrl-C ends)\n", s.r.style()->name.c_str(), png.c_str(),
                  s.watcher->files().size());
    else
      std::printf("restyle: reloaded %s -> %s\n", s.r.style()->name.c_str(), png.c_str());
    std::fflush(stdout);
    ++images;
    return true;
  };
  if (s.have_style && !draw()) return 1;
  if (!s.have_style) {
    std::printf("restyle: view: waiting for %s to load (edit it to retry)\n", s.watcher->files().front().c_str());
    std::fflush(stdout);
  }
  bool failed = false;
  while (!g_stop && !(o.exit_after && images >= o.exit_after) && !failed) {
    s.apply(std::chrono::milliseconds(50), [&] {
      if (!draw()) failed = true;
      return !failed && !(o.exit_after && images >= o.exit_after);
    });
  }
  return failed ? 1 : 0;
}

// --- a window of its own (xcb + a Vulkan swapchain) -----------------------

// The first keysym of every keycode.
struct Keys {
  int min = 0;
  std::vector<uint32_t> syms;
  uint32_t of(int code) const { return code >= min && code - min < int(syms.size()) ? syms[size_t(code - min)] : 0; }
};

Keys readKeys(xcb_connection_t* c) {
  Keys k;
  const xcb_setup_t* setup = xcb_get_setup(c);
  k.min = setup->min_keycode;
  const int count = setup->max_keycode - setup->min_keycode + 1;
  xcb_generic_error_t* e = nullptr;
  auto* map = xcb_get_keyboard_mapping_reply(c, xcb_get_keyboard_mapping(c, setup->min_keycode, uint8_t(count)), &e);
  std::free(e);
  if (!map) return k;
  const xcb_keysym_t* syms = xcb_get_keyboard_mapping_keysyms(map);
  for (int i = 0; i < count; ++i) k.syms.push_back(syms[i * map->keysyms_per_keycode]);
  std::free(map);
  return k;
}

xcb_atom_t atom(xcb_connection_t* c, const char* name) {
  auto* r = xcb_intern_atom_reply(c, xcb_intern_atom(c, 0, uint16_t(std::strlen(name)), name), nullptr);
  const xcb_atom_t a = r ? r->atom : xcb_atom_t(XCB_ATOM_NONE);
  std::free(r);
  return a;
}

void setTitle(xcb_connection_t* c, xcb_window_t w, const std::string& title) {
  xcb_change_property(c, XCB_PROP_MODE_REPLACE, w, XCB_ATOM_WM_NAME, XCB_ATOM_STRING, 8, uint32_t(title.size()),
                      title.data());
}

// The error banner: a red strip over the top of the image with the first
// line of the error in white.
void drawBanner(vk::Pixels& img, const std::string& error) {
  const int scale = img.width >= 480 ? 2 : 1;
  const uint32_t h = std::min<uint32_t>(img.height, uint32_t(12 * scale + 6));
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      uint8_t* p = &img.rgba[(size_t(y) * img.width + x) * 4];
      p[0] = 190, p[1] = 20, p[2] = 20, p[3] = 255;
    }
  std::string line = error.substr(0, error.find('\n'));
  if (line.size() > 400) line.resize(400);
  drawText(img, 4, 3, line, scale, 255);
}

struct Window {
  xcb_connection_t* conn = nullptr;
  xcb_window_t window = 0;
  ~Window() {
    if (conn) {
      if (window) xcb_destroy_window(conn, window);
      xcb_disconnect(conn);
    }
  }
};

int runWindow(Session& s, Window& win, vk::RenderSettings settings, bool fixed_size, uint32_t width, uint32_t height) {
  const ViewOptions& o = s.o;
  xcb_connection_t* c = win.conn;
  const xcb_atom_t protocols = atom(c, "WM_PROTOCOLS"), wm_delete = atom(c, "WM_DELETE_WINDOW");
  xcb_change_property(c, XCB_PROP_MODE_REPLACE, win.window, protocols, XCB_ATOM_ATOM, 32, 1, &wm_delete);
  const Keys keys = readKeys(c);
  xcb_map_window(c, win.window);
  xcb_flush(c);

  VkXcbSurfaceCreateInfoKHR si{VK_STRUCTURE_TYPE_XCB_SURFACE_CREATE_INFO_KHR};
  si.connection = c;
  si.window = win.window;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  if (const VkResult r = vkCreateXcbSurfaceKHR(s.r.context().instance(), &si, nullptr, &surface); r != VK_SUCCESS) {
    std::fprintf(stderr, "restyle: view: vkCreateXcbSurfaceKHR failed (%s)\n", vk::resultName(r));
    return 1;
  }
  auto chain = vk::Swapchain::create(s.r.context(), surface);
  if (!chain) {
    std::fprintf(stderr, "restyle: view: the window's swapchain: %s\n", chain.error().str().c_str());
    return 1;
  }
  vk::Swapchain& sc = **chain;

  double yaw = 0, pitch = 0;
  bool dragging = false, dirty = true, quit = false, failed = false;
  int last_x = 0, last_y = 0;
  uint64_t images = 0;  // styles shown: the first and every reload
  bool counted = false;  // the active style's first image was drawn
  vk::Pixels pixels, shown;
  auto title = [&] {
    std::string t = "restyle view: " + (s.have_style ? s.r.style()->name : std::string("(no style)")) + " - " +
                    fs::path(o.input).filename().string();
    if (!s.error.empty()) t += " - error: " + s.error.substr(0, s.error.find('\n'));
    setTitle(c, win.window, t);
    xcb_flush(c);
  };
  title();
  if (s.have_style) {
    std::printf("restyle: view %s in a window %ux%u (watching %zu files; drag to turn, Esc or q ends)\n",
                s.r.style()->name.c_str(), width, height, s.watcher->files().size());
  } else {
    std::printf("restyle: view: waiting for %s to load (edit it to retry)\n", s.watcher->files().front().c_str());
  }
  std::fflush(stdout);
  auto last_tick = Clock::now();
  std::string banner_error = s.error;

  while (!g_stop && !quit && !failed) {
    // Window events.
    while (xcb_generic_event_t* e = xcb_poll_for_event(c)) {
      switch (e->response_type & 0x7f) {
        case XCB_EXPOSE: dirty = true; break;
        case XCB_CONFIGURE_NOTIFY: {
          auto* ce = reinterpret_cast<xcb_configure_notify_event_t*>(e);
          if (ce->window == win.window && (ce->width != width || ce->height != height)) {
            width = ce->width;
            height = ce->height;
            dirty = true;
          }
          break;
        }
        case XCB_BUTTON_PRESS: {
          auto* be = reinterpret_cast<xcb_button_press_event_t*>(e);
          if (be->detail == 1) {
            dragging = true;
            last_x = be->event_x;
            last_y = be->event_y;
          }
          break;
        }
        case XCB_BUTTON_RELEASE:
          if (reinterpret_cast<xcb_button_release_event_t*>(e)->detail == 1) dragging = false;
          break;
        case XCB_MOTION_NOTIFY: {
          auto* me = reinterpret_cast<xcb_motion_notify_event_t*>(e);
          if (dragging) {
            yaw += 0.4 * (me->event_x - last_x);
            pitch = std::clamp(pitch + 0.4 * (me->event_y - last_y), -89.0, 89.0);
            last_x = me->event_x;
            last_y = me->event_y;
            dirty = true;
          }
          break;
        }
        case XCB_KEY_PRESS: {
          const uint32_t sym = keys.of(reinterpret_cast<xcb_key_press_event_t*>(e)->detail);
          if (sym == 0xff1b /* Escape */ || sym == 'q' || sym == 'Q') quit = true;
          break;
        }
        case XCB_CLIENT_MESSAGE: {
          auto* cm = reinterpret_cast<xcb_client_message_event_t*>(e);
          if (cm->type == protocols && cm->data.data32[0] == wm_delete) quit = true;
          break;
        }
        default: break;
      }
      std::free(e);
    }
    if (xcb_connection_has_error(c)) {
      std::fprintf(stderr, "restyle: view: the X connection closed\n");
      break;
    }
    // Reloads and errors.
    if (!s.apply(std::chrono::milliseconds(0), [&] {
          dirty = true;
          counted = false;
          std::printf("restyle: reloaded %s\n", s.r.style()->name.c_str());
          std::fflush(stdout);
          return true;
        }))
      break;
    if (s.error != banner_error) {
      banner_error = s.error;
      dirty = true;
      title();
    }
    // The turning camera.
    const auto now = Clock::now();
    if (o.orbit_degrees != 0) {
      yaw += o.orbit_degrees * std::chrono::duration<double>(now - last_tick).count();
      dirty = true;
    }
    last_tick = now;

    if (dirty && s.have_style && width && height) {
      vk::RenderSettings rs = settings;
      if (!fixed_size) {
        rs.width = width;
        rs.height = height;
      }
      auto st = s.render(rs, yaw, pitch, pixels);
      if (!st) {
        std::fprintf(stderr, "restyle: render: %s\n", st.error().str().c_str());
        failed = true;
        break;
      }
      const vk::Pixels* out = &pixels;
      if (!s.error.empty()) {
        shown = pixels;
        drawBanner(shown, s.error);
        out = &shown;
      }
      auto p = sc.present(*out, width, height);
      if (!p) {
        std::fprintf(stderr, "restyle: view: present: %s\n", p.error().str().c_str());
        failed = true;
        break;
      }
      if (*p) {
        dirty = false;
        if (!counted) {
          counted = true;
          ++images;
        }
      }
      if (o.exit_after && images >= o.exit_after) break;
      continue;
    }
    // Idle: wait for the window or the watcher.
    pollfd pfd{xcb_get_file_descriptor(c), POLLIN, 0};
    ::poll(&pfd, 1, dirty ? 5 : 30);
  }
  chain->reset();
  return failed ? 1 : 0;
}

}  // namespace

int runView(const ViewOptions& o) {
  std::vector<scene::Stream> frames;
  vk::RenderSettings settings;
  if (const int rc = loadFrameAndSettings(o.input, o.frame, o.size, o.msaa, frames, settings)) return rc;
  const std::string style_path = styles::resolveStylePath(o.style);
  if (style_path.empty()) {
    std::fprintf(stderr, "restyle: --style %s: no such built-in style or file (restyle styles)\n", o.style.c_str());
    return 2;
  }
  const scene::Stream& stream = frames[o.frame];

  const bool windowed = o.out.empty();
  Window win;
  uint32_t width = settings.width, height = settings.height;
  if (windowed) {
    int screen_number = 0;
    win.conn = xcb_connect(nullptr, &screen_number);
    if (xcb_connection_has_error(win.conn)) {
      std::fprintf(stderr, "restyle: view: cannot open the X display%s%s; --out DIR draws to files instead\n",
                   std::getenv("DISPLAY") ? " " : " (DISPLAY is not set)",
                   std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "");
      return 2;
    }
    const xcb_screen_t* screen = nullptr;
    int i = 0;
    for (auto it = xcb_setup_roots_iterator(xcb_get_setup(win.conn)); it.rem; xcb_screen_next(&it), ++i)
      if (i == screen_number) screen = it.data;
    if (!screen) {
      std::fprintf(stderr, "restyle: view: the X display has no screen %d\n", screen_number);
      return 2;
    }
    if (!width || !height) {
      const auto wh = vk::Renderer::windowSize(stream);
      width = wh[0] ? wh[0] : 640;
      height = wh[1] ? wh[1] : 480;
    }
    win.window = xcb_generate_id(win.conn);
    const uint32_t values[] = {screen->black_pixel,
                               XCB_EVENT_MASK_EXPOSURE | XCB_EVENT_MASK_STRUCTURE_NOTIFY | XCB_EVENT_MASK_BUTTON_PRESS |
                                   XCB_EVENT_MASK_BUTTON_RELEASE | XCB_EVENT_MASK_BUTTON_MOTION |
                                   XCB_EVENT_MASK_KEY_PRESS};
    xcb_create_window(win.conn, XCB_COPY_FROM_PARENT, win.window, screen->root, 0, 0, uint16_t(width),
                      uint16_t(height), 0, XCB_WINDOW_CLASS_INPUT_OUTPUT, screen->root_visual,
                      XCB_CW_BACK_PIXEL | XCB_CW_EVENT_MASK, values);
  } else {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) {
      std::fprintf(stderr, "restyle: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
      return 2;
    }
  }

  vk::RestylerOptions ro;
  ro.device.device = o.device;
  if (windowed) {
    ro.device.instance_extensions = {VK_KHR_SURFACE_EXTENSION_NAME, VK_KHR_XCB_SURFACE_EXTENSION_NAME};
    ro.device.device_extensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  }
  auto created = vk::Restyler::create(ro);
  if (!created) {
    std::fprintf(stderr, "restyle: Vulkan: %s\n", created.error().str().c_str());
    return 1;
  }

  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  Session s(o, **created, stream);
  std::string why;
  if (!s.start(style_path, why)) {
    std::fprintf(stderr, "restyle: cannot watch %s: %s\n", style_path.c_str(), why.c_str());
    return 1;
  }
  if (o.orbit_degrees != 0) s.centre = eyeCentroid(stream);
  const int rc = windowed ? runWindow(s, win, settings, !o.size.empty(), width, height) : runHeadless(s, settings);
  s.watcher.reset();
  return rc;
}

}  // namespace restyle::cli
