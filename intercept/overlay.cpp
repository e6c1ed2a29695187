// The overlay present mode: for every program window that swaps, a
// borderless override-redirect window of our own with a Vulkan swapchain,
// kept exactly over the program's window (same root-relative position and
// size, queried at every frame, and stacked just above its top-level
// window), showing the styled frame. A GLXWindow (glXCreateWindow) is
// followed through the X window it was made for (layer.cpp's xWindowOf).
//
// It never takes the program's input: an override-redirect window is given
// no focus by a window manager and we never set it, and its input shape is
// empty (the SHAPE extension), so clicks go through to the program. Its keys
// are grabbed on the root window (F9/F10 next/previous style, F11 restyle
// on/off, F12 capture the next frame) and read at every frame boundary.
//
// It talks to the X server over a connection of its own (xcb, not the
// program's Display): X errors come back as values, never through the
// program's (process-wide) Xlib error handler, and nothing is sent on the
// program's connection. Its Vulkan device is its own too (a Context with the
// surface and swapchain extensions); the styled pixels are uploaded to it.
// It runs on restyle's worker thread (present.cpp's mailbox; the first frame
// on the program's thread), a frame or more behind the program: a window the
// program destroyed since is remembered as gone, and its late frames are
// dropped.
#include <xcb/shape.h>
#include <xcb/xcb.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <vulkan/vulkan.h>
#include <vulkan/vulkan_xcb.h>

#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/present.h"
#include "vk/swapchain.h"

namespace restyle::intercept {

namespace {

// F9 .. F12 (X11/keysymdef.h) and what each does.
constexpr uint32_t kKeysyms[4] = {0xffc6, 0xffc7, 0xffc8, 0xffc9};
constexpr const char* kKeyNames[4] = {"F9", "F10", "F11", "F12"};

struct OverlayWindow {
  xcb_window_t program = 0;  // the program's drawable (an X window)
  xcb_window_t window = 0;   // ours
  std::unique_ptr<vk::Swapchain> swapchain;
  int16_t x = 0, y = 0;
  uint16_t w = 0, h = 0;
  bool mapped = false;
};

struct Overlay {
  std::mutex mutex;
  std::string display;  // the X display's name
  xcb_connection_t* conn = nullptr;
  xcb_window_t root = 0;  // the screen the keys are grabbed on
  bool shape = false;     // the SHAPE extension: an empty input shape
  std::unique_ptr<vk::Context> vk;
  std::unordered_map<xcb_window_t, std::unique_ptr<OverlayWindow>> windows;
  // Program windows destroyed while restyle's worker still had their frames
  // to show (the overlay runs a frame or more behind the program).
  std::unordered_set<xcb_window_t> gone;
  std::vector<xcb_keycode_t> keys[4];
  bool enabled = true;  // restyle on, as the presenter last said
  uint32_t next_capture = 0;
  bool closed = false;
};

std::mutex g_create;
Overlay* g_overlay = nullptr;  // kept for the process's life, as the layer's other state

template <class T>
struct Reply {
  T* r = nullptr;
  xcb_generic_error_t* e = nullptr;
  ~Reply() {
    std::free(r);
    std::free(e);
  }
  explicit operator bool() const { return r != nullptr; }
  T* operator->() const { return r; }
};

const xcb_screen_t* screenOf(xcb_connection_t* c, xcb_window_t root) {
  for (auto it = xcb_setup_roots_iterator(xcb_get_setup(c)); it.rem; xcb_screen_next(&it))
    if (it.data->root == root) return it.data;
  return nullptr;
}

// The keycodes of F9..F12, grabbed on the root window with any modifiers.
void grabKeys(Overlay& o) {
  const xcb_setup_t* setup = xcb_get_setup(o.conn);
  const int count = setup->max_keycode - setup->min_keycode + 1;
  Reply<xcb_get_keyboard_mapping_reply_t> map;
  map.r = xcb_get_keyboard_mapping_reply(o.conn, xcb_get_keyboard_mapping(o.conn, setup->min_keycode, uint8_t(count)), &map.e);
  if (!map) {
    log("overlay: cannot read the keyboard mapping; F9-F12 do nothing");
    return;
  }
  const xcb_keysym_t* syms = xcb_get_keyboard_mapping_keysyms(map.r);
  const int per = map->keysyms_per_keycode;
  for (int k = 0; k < count; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < per; ++j)
        if (syms[k * per + j] == kKeysyms[i]) {
          o.keys[i].push_back(xcb_keycode_t(setup->min_keycode + k));
          break;
        }
  std::string busy;
  for (int i = 0; i < 4; ++i)
    for (xcb_keycode_t code : o.keys[i]) {
      xcb_generic_error_t* e = xcb_request_check(
          o.conn, xcb_grab_key_checked(o.conn, 0, o.root, XCB_MOD_MASK_ANY, code, XCB_GRAB_MODE_ASYNC, XCB_GRAB_MODE_ASYNC));
      if (e) {
        busy += std::string(busy.empty() ? "" : ", ") + kKeyNames[i];
        std::free(e);
      }
    }
  if (!busy.empty()) log("overlay: %s already taken by another X client; they do nothing here", busy.c_str());
}

bool open(Overlay& o, const std::string& name, std::string& error) {
  o.display = name;
  int screen = 0;
  o.conn = xcb_connect(name.c_str(), &screen);
  if (xcb_connection_has_error(o.conn)) {
    xcb_disconnect(o.conn);
    o.conn = nullptr;
    error = "cannot connect to the X display " + name;
    return false;
  }
  auto it = xcb_setup_roots_iterator(xcb_get_setup(o.conn));
  for (int i = 0; i < screen && it.rem; ++i) xcb_screen_next(&it);
  o.root = it.data->root;
  const xcb_query_extension_reply_t* shape = xcb_get_extension_data(o.conn, &xcb_shape_id);
  o.shape = shape && shape->present;
  if (!o.shape) log("overlay: the X server has no SHAPE extension; clicks on the overlay do not reach the program");
  grabKeys(o);

  vk::ContextOptions vo;
  vo.device = config().present.device;
  vo.validate = config().present.validate;
  vo.instance_extensions = {VK_KHR_SURFACE_EXTENSION_NAME, VK_KHR_XCB_SURFACE_EXTENSION_NAME};
  vo.device_extensions = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  auto c = vk::Context::create(vo);
  if (!c) {
    error = "Vulkan for the overlay window: " + c.error().str();
    return false;
  }
  o.vk = std::move(*c);
  return true;
}

// The program's window now: root-relative position of its inside, size,
// whether it is viewable, and its top-level ancestor (a child of the root).
struct Place {
  xcb_window_t root = 0, toplevel = 0;
  int16_t x = 0, y = 0;
  uint16_t w = 0, h = 0;
  bool viewable = false;
};

bool query(Overlay& o, xcb_window_t win, Place& p) {
  auto attrs_cookie = xcb_get_window_attributes(o.conn, win);
  auto geo_cookie = xcb_get_geometry(o.conn, win);
  Reply<xcb_get_window_attributes_reply_t> attrs;
  attrs.r = xcb_get_window_attributes_reply(o.conn, attrs_cookie, &attrs.e);
  Reply<xcb_get_geometry_reply_t> geo;
  geo.r = xcb_get_geometry_reply(o.conn, geo_cookie, &geo.e);
  if (!attrs || !geo) return false;
  p.root = geo->root;
  p.w = geo->width;
  p.h = geo->height;
  p.viewable = attrs->map_state == XCB_MAP_STATE_VIEWABLE;
  Reply<xcb_translate_coordinates_reply_t> at;
  at.r = xcb_translate_coordinates_reply(o.conn, xcb_translate_coordinates(o.conn, win, p.root, 0, 0), &at.e);
  if (!at) return false;
  p.x = at->dst_x;
  p.y = at->dst_y;
  p.toplevel = win;
  for (int depth = 0; depth < 64; ++depth) {
    Reply<xcb_query_tree_reply_t> tree;
    tree.r = xcb_query_tree_reply(o.conn, xcb_query_tree(o.conn, p.toplevel), &tree.e);
    if (!tree) return false;
    if (tree->parent == p.root || tree->parent == XCB_NONE) break;
    p.toplevel = tree->parent;
  }
  return true;
}

void destroy(Overlay& o, OverlayWindow& w) {
  w.swapchain.reset();  // before the window it presents to
  if (w.window) xcb_destroy_window(o.conn, w.window);
  w.window = 0;
}

vk::Result<std::unique_ptr<OverlayWindow>> create(Overlay& o, xcb_window_t program, const Place& p) {
  const xcb_screen_t* screen = screenOf(o.conn, p.root);
  if (!screen) return vk::Error{VK_ERROR_INITIALIZATION_FAILED, "the program's window is on an unknown screen"};
  auto w = std::make_unique<OverlayWindow>();
  w->program = program;
  w->window = xcb_generate_id(o.conn);
  // Values in the order of their mask bits.
  const uint32_t values[] = {XCB_BACK_PIXMAP_NONE, 0, 1, 0};
  xcb_create_window(o.conn, screen->root_depth, w->window, p.root, p.x, p.y, std::max<uint16_t>(p.w, 1),
                    std::max<uint16_t>(p.h, 1), 0, XCB_WINDOW_CLASS_INPUT_OUTPUT, screen->root_visual,
                    XCB_CW_BACK_PIXMAP | XCB_CW_BORDER_PIXEL | XCB_CW_OVERRIDE_REDIRECT | XCB_CW_EVENT_MASK, values);
  static constexpr char kName[] = "restyle overlay";
  static constexpr char kClass[] = "restyle-overlay\0restyle";
  xcb_change_property(o.conn, XCB_PROP_MODE_REPLACE, w->window, XCB_ATOM_WM_NAME, XCB_ATOM_STRING, 8,
                      sizeof kName - 1, kName);
  xcb_change_property(o.conn, XCB_PROP_MODE_REPLACE, w->window, XCB_ATOM_WM_CLASS, XCB_ATOM_STRING, 8,
                      sizeof kClass, kClass);
  if (o.shape)  // no input region: the pointer goes through to the program
    xcb_shape_rectangles(o.conn, XCB_SHAPE_SO_SET, XCB_SHAPE_SK_INPUT, XCB_CLIP_ORDERING_UNSORTED, w->window, 0, 0, 0,
                         nullptr);
  // Its destruction and unmapping reach us as events (our own selection on
  // the program's window; the program's own is untouched).
  const uint32_t mask = XCB_EVENT_MASK_STRUCTURE_NOTIFY;
  xcb_change_window_attributes(o.conn, program, XCB_CW_EVENT_MASK, &mask);
  w->x = p.x;
  w->y = p.y;
  w->w = p.w;
  w->h = p.h;
  xcb_flush(o.conn);

  VkXcbSurfaceCreateInfoKHR si{VK_STRUCTURE_TYPE_XCB_SURFACE_CREATE_INFO_KHR};
  si.connection = o.conn;
  si.window = w->window;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  const VkResult r = vkCreateXcbSurfaceKHR(o.vk->instance(), &si, nullptr, &surface);
  if (r != VK_SUCCESS) {
    destroy(o, *w);
    return vk::Error{r, "vkCreateXcbSurfaceKHR"};
  }
  auto sc = vk::Swapchain::create(*o.vk, surface);
  if (!sc) {
    destroy(o, *w);
    return sc.error();
  }
  w->swapchain = std::move(*sc);
  return w;
}

void setMapped(Overlay& o, OverlayWindow& w, bool on) {
  if (w.mapped == on || !w.window) return;
  if (on) xcb_map_window(o.conn, w.window);
  else xcb_unmap_window(o.conn, w.window);
  w.mapped = on;
}

std::string capturePath(Overlay& o) {
  std::error_code ec;
  std::filesystem::path dir;
  if (const char* v = std::getenv("XDG_RUNTIME_DIR"); v && *v && std::filesystem::is_directory(v, ec)) dir = v;
  else dir = std::filesystem::current_path(ec);
  for (;;) {
    const auto path =
        dir / ("restyle-capture-" + std::to_string(o.next_capture++) + "." + config().present.f12_format);
    if (!std::filesystem::exists(path, ec)) return path.string();
  }
}

void onKey(Overlay& o, xcb_keycode_t code) {
  for (int i = 0; i < 4; ++i)
    for (xcb_keycode_t k : o.keys[i]) {
      if (k != code) continue;
      switch (i) {
        case 0: log("F9: next style"); requestNextStyle(+1); break;
        case 1: log("F10: previous style"); requestNextStyle(-1); break;
        case 2:
          log("F11: restyle %s", o.enabled ? "off" : "on");
          requestEnabled(!o.enabled);
          break;
        case 3: {
          const std::string path = capturePath(o);
          log("F12: capturing the next frame to %s", path.c_str());
          requestCapture(path);
          break;
        }
      }
      return;
    }
}

// Keys, and the program's windows going away or being hidden.
void pollEvents(Overlay& o) {
  while (xcb_generic_event_t* ev = xcb_poll_for_event(o.conn)) {
    switch (ev->response_type & 0x7f) {
      case XCB_KEY_PRESS: onKey(o, reinterpret_cast<xcb_key_press_event_t*>(ev)->detail); break;
      case XCB_DESTROY_NOTIFY: {
        const xcb_window_t id = reinterpret_cast<xcb_destroy_notify_event_t*>(ev)->window;
        auto it = o.windows.find(id);
        if (it != o.windows.end()) {
          destroy(o, *it->second);
          o.windows.erase(it);
          o.gone.insert(id);
        }
        break;
      }
      case XCB_UNMAP_NOTIFY: {
        auto it = o.windows.find(reinterpret_cast<xcb_unmap_notify_event_t*>(ev)->window);
        if (it != o.windows.end()) setMapped(o, *it->second, false);
        break;
      }
      default: break;  // errors of requests nobody waits for (a restack that raced a destroy), other events
    }
    std::free(ev);
  }
}

// The overlay for this frame's target, opened on first use; null with a
// reason when there can be none.
Overlay* overlayFor(const FrameTarget& t, std::string& error) {
  const bool glx = t.api == uint8_t(Context::Api::Glx), egl = t.api == uint8_t(Context::Api::Egl);
  if (!(glx || egl) || !t.drawable) {
    error = glx   ? "the frame did not end at a glXSwapBuffers of a window"
            : egl ? "the frame did not end at an eglSwapBuffers of an X11 window surface"
                  : "the overlay needs a GLX or EGL window on X11 (this frame came from " +
                        std::string(t.api == uint8_t(Context::Api::OSMesa) ? "OSMesa" : "an unknown API") + ")";
    return nullptr;
  }
  // The name the program opened its display with, read when the frame
  // ended (layer.cpp): the overlay may run on another thread, after the
  // program closed that Display, so the Display itself is never read here.
  if (t.display_name.empty()) {
    error = "cannot tell the program's X display";
    return nullptr;
  }
  const std::string& display = t.display_name;
  std::lock_guard lock(g_create);
  if (!g_overlay) {
    auto* o = new Overlay;
    if (!open(*o, display, error)) {
      if (o->conn) xcb_disconnect(o->conn);
      delete o;
      return nullptr;
    }
    g_overlay = o;
  }
  if (g_overlay->closed) {
    error = "the overlay was closed";
    return nullptr;
  }
  if (g_overlay->display != display) {
    error = "the program draws on a second X display (" + display + ")";
    return nullptr;
  }
  if (xcb_connection_has_error(g_overlay->conn)) {
    error = "the overlay's X connection failed";
    return nullptr;
  }
  return g_overlay;
}

}  // namespace

bool showOverlay(const vk::Pixels& pixels, const FrameTarget& target, std::string& error) try {
  Overlay* o = overlayFor(target, error);
  if (!o) return false;
  std::lock_guard lock(o->mutex);
  o->enabled = true;
  pollEvents(*o);
  const auto drawable = xcb_window_t(target.drawable);
  Place p;
  const bool found = query(*o, drawable, p);
  auto it = o->windows.find(drawable);
  if (!found) {
    if (it != o->windows.end()) {  // destroyed before we heard of it: nothing to cover any more
      destroy(*o, *it->second);
      o->windows.erase(it);
      o->gone.insert(drawable);
      return true;
    }
    if (o->gone.count(drawable)) return true;  // a late frame of a window destroyed since
    char id[32];
    std::snprintf(id, sizeof id, "0x%lx", target.drawable);
    error = std::string("the swapped drawable ") + id + " is not an X window (a GLX pbuffer or pixmap?)";
    return false;
  }
  o->gone.erase(drawable);  // an X id the server gave out again
  if (it == o->windows.end()) {
    auto w = create(*o, drawable, p);
    if (!w) {
      error = w.error().str();
      return false;
    }
    it = o->windows.emplace(drawable, std::move(*w)).first;
  }
  OverlayWindow& w = *it->second;
  if (!p.viewable || p.w == 0 || p.h == 0) {  // minimized, unmapped or empty: nothing to cover
    setMapped(*o, w, false);
    xcb_flush(o->conn);
    return true;
  }
  // Same place and size as the program's window, just above its top-level window.
  const uint32_t values[] = {uint32_t(int32_t(p.x)), uint32_t(int32_t(p.y)), p.w, p.h, p.toplevel, XCB_STACK_MODE_ABOVE};
  if (p.x != w.x || p.y != w.y || p.w != w.w || p.h != w.h || !w.mapped) {
    xcb_configure_window(o->conn, w.window,
                         XCB_CONFIG_WINDOW_X | XCB_CONFIG_WINDOW_Y | XCB_CONFIG_WINDOW_WIDTH | XCB_CONFIG_WINDOW_HEIGHT |
                             XCB_CONFIG_WINDOW_SIBLING | XCB_CONFIG_WINDOW_STACK_MODE,
                         values);
    w.x = p.x;
    w.y = p.y;
    w.w = p.w;
    w.h = p.h;
  } else {
    xcb_configure_window(o->conn, w.window, XCB_CONFIG_WINDOW_SIBLING | XCB_CONFIG_WINDOW_STACK_MODE, values + 4);
  }
  setMapped(*o, w, true);
  xcb_flush(o->conn);
  auto shown = w.swapchain->present(pixels, w.w, w.h);
  if (!shown) {
    error = "presenting to the overlay window: " + shown.error().str();
    return false;
  }
  return true;
} catch (const std::exception& e) {
  error = std::string("internal error in the overlay: ") + e.what();
  return false;
} catch (...) {
  error = "internal error in the overlay";
  return false;
}

void idleOverlay(const FrameTarget& target, bool hide) noexcept try {
  (void)target;
  Overlay* o = nullptr;
  {
    std::lock_guard lock(g_create);
    o = g_overlay;
  }
  if (!o || o->closed) return;
  std::lock_guard lock(o->mutex);
  o->enabled = !hide;
  pollEvents(*o);
  if (hide)
    for (auto& [id, w] : o->windows) setMapped(*o, *w, false);
  xcb_flush(o->conn);
} catch (...) {
}

void hideOverlay(const FrameTarget& target, bool now) noexcept try {
  Overlay* o = nullptr;
  {
    std::lock_guard lock(g_create);
    o = g_overlay;
  }
  if (!o || o->closed) return;
  std::lock_guard lock(o->mutex);
  pollEvents(*o);
  auto it = o->windows.find(xcb_window_t(target.drawable));
  if (now && it != o->windows.end()) setMapped(*o, *it->second, false);
  xcb_flush(o->conn);
} catch (...) {
}

void closeOverlay() noexcept try {
  Overlay* o = nullptr;
  {
    std::lock_guard lock(g_create);
    o = g_overlay;
  }
  if (!o || o->closed) return;
  std::lock_guard lock(o->mutex);
  o->closed = true;
  for (auto& [id, w] : o->windows) destroy(*o, *w);
  o->windows.clear();
  for (auto& codes : o->keys)
    for (xcb_keycode_t k : codes) xcb_ungrab_key(o->conn, k, o->root, XCB_MOD_MASK_ANY);
  xcb_flush(o->conn);
} catch (...) {
}

}  // namespace restyle::intercept
