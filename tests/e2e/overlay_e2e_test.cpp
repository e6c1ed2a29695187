// End-to-end tests of `restyle run --present overlay` under a private Xvfb,
// read back from the screen with `xwd -root -silent` (parsed here) and from
// the X server with the test's own Xlib connection:
//   - the overlay window covers app_overlay's window exactly (same
//     root-relative rectangle) with the styled image, follows a move, a move
//     with a resize, hides while the program's window is unmapped and comes
//     back when it is mapped again; it is override-redirect with an empty
//     input shape and never takes the input focus; one overlay per window;
//   - its keys (sent with XTest): F9/F10 next/previous style, F11 restyle
//     off (the program's own image shows) and on, F12 a capture file;
//   - without a GLX window (an OSMesa program) it logs why and the program's
//     output is unchanged; the default --present is overlay with DISPLAY set
//     and passthrough without;
//   - `restyle run --style pencil -- glxgears` beside a plain glxgears: the
//     pencil gears over the gears window (the screenshot in docs/ is this
//     test's image: RESTYLE_SCREENSHOT=PATH writes it there).
// The overlay runs have the validation layers on and must log nothing.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "scene/rsf.h"
#include "tests/e2e/process.h"
#include "vk/restyler.h"

// Last: Xlib's macros (None, Bool, Status, ...) would break the headers above.
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/extensions/XTest.h>
#include <X11/extensions/shape.h>
#include <X11/keysym.h>

extern char** environ;

namespace restyle::e2e {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTimeout = 30.0;  // hard limit for a child that should end by itself, seconds
constexpr double kPoll = 10.0;     // how long a screen condition may take to show up, seconds

std::string validationLines(const std::string& text) {
  std::istringstream in(text);
  std::string line, found;
  while (std::getline(in, line))
    if (line.find("validation") != std::string::npos) found += line + "\n";
  return found;
}

// ---------------------------------------------------------------- the screen

struct Screen {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;  // top row first
  const uint8_t* at(uint32_t x, uint32_t y) const { return &rgb[(size_t(y) * width + x) * 3]; }
};

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

int shiftOf(uint32_t mask) {
  int s = 0;
  while (mask && !(mask & 1)) {
    mask >>= 1;
    ++s;
  }
  return s;
}

// XWD (X11/XWDFile.h): a header of 25 big-endian CARD32s (header_size
// first; the window name follows it), ncolors 12-byte colour entries, then
// the image as ZPixmap rows of bytes_per_line, pixels of bits_per_pixel in
// byte_order, channels by the red/green/blue masks.
bool parseXwd(const std::string& data, Screen& s, std::string& error) {
  const auto* d = reinterpret_cast<const uint8_t*>(data.data());
  if (data.size() < 100) {
    error = "xwd output too short";
    return false;
  }
  uint32_t h[25];
  for (int i = 0; i < 25; ++i) h[i] = be32(d + 4 * i);
  const uint32_t header_size = h[0], version = h[1], format = h[2], width = h[4], height = h[5], byte_order = h[7],
                 bpp = h[11], bpl = h[12], rmask = h[14], gmask = h[15], bmask = h[16], ncolors = h[19];
  if (version != 7 || format != 2 /* ZPixmap */ || (bpp != 32 && bpp != 24)) {
    error = "unsupported XWD: version " + std::to_string(version) + ", format " + std::to_string(format) + ", " +
            std::to_string(bpp) + " bits per pixel";
    return false;
  }
  const size_t offset = size_t(header_size) + size_t(ncolors) * 12;
  if (data.size() < offset + size_t(bpl) * height) {
    error = "xwd output truncated";
    return false;
  }
  s.width = width;
  s.height = height;
  s.rgb.resize(size_t(width) * height * 3);
  const int rs = shiftOf(rmask), gs = shiftOf(gmask), bs = shiftOf(bmask);
  const uint32_t bytes = bpp / 8;
  for (uint32_t y = 0; y < height; ++y) {
    const uint8_t* row = d + offset + size_t(y) * bpl;
    for (uint32_t x = 0; x < width; ++x) {
      const uint8_t* p = row + size_t(x) * bytes;
      uint32_t v = 0;
      for (uint32_t k = 0; k < bytes; ++k) v |= uint32_t(p[byte_order == 0 ? k : bytes - 1 - k]) << (8 * k);
      uint8_t* o = &s.rgb[(size_t(y) * width + x) * 3];
      o[0] = uint8_t((v & rmask) >> rs);
      o[1] = uint8_t((v & gmask) >> gs);
      o[2] = uint8_t((v & bmask) >> bs);
    }
  }
  return true;
}

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
  bool operator==(const Rect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
  std::string str() const {
    return std::to_string(w) + "x" + std::to_string(h) + "+" + std::to_string(x) + "+" + std::to_string(y);
  }
};

// Pixel classes inside a rectangle (3 pixels in from its edges), as fractions.
struct Look {
  double white = 0;   // every channel >= 245: the styles' paper
  double light = 0;   // luma >= 170
  double dark = 0;    // every channel < 70: ink
  double clear = 0;   // app_overlay's own clear colour (26, 38, 89) within 12
  double sheet = 0;   // blue dominant (b >= 90, b >= r + 40): blueprint's sheet
  std::string str() const {
    char b[160];
    std::snprintf(b, sizeof b, "white %.3f light %.3f dark %.3f clear %.3f blue sheet %.3f", white, light, dark, clear,
                  sheet);
    return b;
  }
};

Look lookAt(const Screen& s, const Rect& r) {
  Look l;
  uint64_t n = 0, white = 0, light = 0, dark = 0, clear = 0, sheet = 0;
  for (int y = std::max(0, r.y + 3); y < std::min<int>(int(s.height), r.y + r.h - 3); ++y)
    for (int x = std::max(0, r.x + 3); x < std::min<int>(int(s.width), r.x + r.w - 3); ++x) {
      const uint8_t* p = s.at(uint32_t(x), uint32_t(y));
      const int R = p[0], G = p[1], B = p[2];
      ++n;
      white += R >= 245 && G >= 245 && B >= 245;
      light += 0.299 * R + 0.587 * G + 0.114 * B >= 170;
      dark += R < 70 && G < 70 && B < 70;
      clear += std::abs(R - 26) <= 12 && std::abs(G - 38) <= 12 && std::abs(B - 89) <= 12;
      sheet += B >= 90 && B >= R + 40;
    }
  if (n == 0) return l;
  l.white = double(white) / double(n);
  l.light = double(light) / double(n);
  l.dark = double(dark) / double(n);
  l.clear = double(clear) / double(n);
  l.sheet = double(sheet) / double(n);
  return l;
}

// ---------------------------------------------------------------- the fixture

class OverlayE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    x_.start({"xwd", "glxgears"});
    if (!x_.running()) return;
    dpy_ = XOpenDisplay(x_.display().c_str());
    if (!dpy_) x_.failure = "cannot open " + x_.display();
  }
  static void TearDownTestSuite() {
    if (dpy_) XCloseDisplay(dpy_);
    dpy_ = nullptr;
    x_.stop();
  }
  void SetUp() override {
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
    ASSERT_FALSE(tmp_.path().empty());
    ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("overlay e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }

  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    e.push_back({"XDG_RUNTIME_DIR", tmp_.path()});  // F12's captures land here
    return e;
  }

  ::testing::AssertionResult grab(Screen& s) const {
    const ProcResult r = run({"xwd", "-root", "-silent"}, {{"DISPLAY", x_.display()}}, 20.0);
    if (!r.ok()) return ::testing::AssertionFailure() << "xwd: " << r.describe() << "\n" << r.err;
    std::string error;
    if (!parseXwd(r.out, s, error)) return ::testing::AssertionFailure() << error;
    return ::testing::AssertionSuccess();
  }

  // The top-level windows named name.
  static std::vector<Window> findWindows(const std::string& name) {
    Window root_ret, parent;
    Window* children = nullptr;
    unsigned n = 0;
    std::vector<Window> found;
    if (!XQueryTree(dpy_, DefaultRootWindow(dpy_), &root_ret, &parent, &children, &n)) return found;
    for (unsigned i = 0; i < n; ++i) {
      char* wm_name = nullptr;
      if (XFetchName(dpy_, children[i], &wm_name) && wm_name) {
        if (name == wm_name) found.push_back(children[i]);
        XFree(wm_name);
      }
    }
    if (children) XFree(children);
    return found;
  }
  // For seconds: the screen at rect shows the program's own image and no
  // overlay window is viewable (never blank).
  ::testing::AssertionResult programSeenFor(const Rect& rect, double seconds) const {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
      Screen s;
      if (auto g = grab(s); !g) return g;
      const Look l = lookAt(s, rect);
      if (!(l.clear > 0.3 && l.white < 0.01))
        return ::testing::AssertionFailure() << "not the program's own image: " << l.str();
      if (!viewableOverlays().empty()) return ::testing::AssertionFailure() << "an overlay window is shown";
    }
    return ::testing::AssertionSuccess();
  }
  // The overlay windows that are viewable now.
  static std::vector<Window> viewableOverlays() {
    std::vector<Window> shown;
    for (Window o : findWindows("restyle overlay")) {
      Rect r;
      bool viewable = false;
      if (placeOf(o, r, viewable) && viewable) shown.push_back(o);
    }
    return shown;
  }
  static Window findWindow(const std::string& name) {
    const std::vector<Window> w = findWindows(name);
    return w.empty() ? 0 : w[0];
  }
  // Root-relative rectangle and whether it is viewable.
  static bool placeOf(Window w, Rect& r, bool& viewable) {
    XWindowAttributes a;
    if (!XGetWindowAttributes(dpy_, w, &a)) return false;
    Window child;
    int x = 0, y = 0;
    XTranslateCoordinates(dpy_, w, DefaultRootWindow(dpy_), 0, 0, &x, &y, &child);
    r = {x, y, a.width, a.height};
    viewable = a.map_state == IsViewable;
    return true;
  }

  // Polls the screen until check(screen) holds; on timeout, the last
  // screen's description.
  ::testing::AssertionResult waitFor(const std::string& what, const std::function<bool(const Screen&, std::string&)>& check,
                                     double timeout_s = kPoll) const {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::string last;
    do {
      Screen s;
      if (auto g = grab(s); !g) return g;
      if (check(s, last)) return ::testing::AssertionSuccess();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (Clock::now() < until);
    return ::testing::AssertionFailure() << what << " did not happen within " << timeout_s << " s; last: " << last;
  }

  // The overlay window over app's window at rect, both viewable, and the
  // screen there passing looks(look).
  ::testing::AssertionResult waitForOverlay(Window app, const Rect& rect, const std::function<bool(const Look&)>& looks,
                                            Window* overlay_out = nullptr) const {
    return waitFor("the overlay at " + rect.str(), [&](const Screen& s, std::string& last) {
      const Window overlay = findWindow("restyle overlay");
      Rect ra, ro;
      bool va = false, vo = false;
      if (!overlay || !placeOf(app, ra, va) || !placeOf(overlay, ro, vo)) {
        last = overlay ? "a window is gone" : "no overlay window";
        return false;
      }
      if (overlay_out) *overlay_out = overlay;
      const Look l = lookAt(s, rect);
      last = "program " + ra.str() + (va ? "" : " (hidden)") + ", overlay " + ro.str() + (vo ? "" : " (hidden)") +
             ", screen there: " + l.str();
      return ra == rect && ro == rect && va && vo && looks(l);
    });
  }

  void press(KeySym sym) const {
    const KeyCode code = XKeysymToKeycode(dpy_, sym);
    XTestFakeKeyEvent(dpy_, code, True, 0);
    XTestFakeKeyEvent(dpy_, code, False, 0);
    XSync(dpy_, False);
  }

  void touch(const std::string& name) const { std::ofstream(tmp_.file(name)) << ""; }

  static SuiteXvfb x_;
  static Display* dpy_;
  TempDir tmp_;
};
SuiteXvfb OverlayE2E::x_;
Display* OverlayE2E::dpy_ = nullptr;

// wireframe: dark lines on white paper; the program's own frame is dark blue.
bool wireframe(const Look& l) { return l.white > 0.6 && l.dark > 0.002 && l.clear < 0.01; }
bool toon(const Look& l) { return l.white > 0.4 && l.dark > 0.005 && l.clear < 0.01; }
bool blueprint(const Look& l) { return l.sheet > 0.5 && l.clear < 0.01; }
bool programsOwn(const Look& l) { return l.clear > 0.3 && l.white < 0.01; }
// Xvfb's root window is black: nothing of either image.
bool bareRoot(const Look& l) { return l.white < 0.01 && l.clear < 0.01; }

TEST_F(OverlayE2E, CoversTheWindowFollowsMovesResizesAndHiding) {
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "wireframe", "--validate", "--",
                       binPath("app_overlay"), tmp_.path()},
                      env(), tmp_.path()));
  Window app = 0, overlay = 0;
  ASSERT_TRUE(waitFor("app_overlay's window", [&](const Screen&, std::string&) { return (app = findWindow("app_overlay")) != 0; }))
      << c.err();
  // The program has the focus (as a window manager would give it) and keeps it.
  XSetInputFocus(dpy_, app, RevertToParent, CurrentTime);
  XSync(dpy_, False);

  const Rect first{50, 60, 300, 200}, moved{400, 300, 300, 200}, resized{120, 100, 420, 320};
  ASSERT_TRUE(waitForOverlay(app, first, wireframe, &overlay)) << c.err();
  {
    // Override-redirect (no window manager gives it focus) with an empty
    // input shape (clicks go through to the program).
    XWindowAttributes a;
    ASSERT_TRUE(XGetWindowAttributes(dpy_, overlay, &a));
    EXPECT_TRUE(a.override_redirect);
    int count = -1, ordering = 0;
    XRectangle* rects = XShapeGetRectangles(dpy_, overlay, ShapeInput, &count, &ordering);
    EXPECT_EQ(count, 0) << "the overlay's input shape";
    if (rects) XFree(rects);
  }

  touch("step1");  // a move
  ASSERT_TRUE(waitForOverlay(app, moved, wireframe)) << c.err();
  {
    Screen s;
    ASSERT_TRUE(grab(s));
    EXPECT_TRUE(bareRoot(lookAt(s, {50, 60, 300, 200}))) << "the old place: " << lookAt(s, first).str();
  }
  touch("step2");  // a move and a resize
  ASSERT_TRUE(waitForOverlay(app, resized, wireframe)) << c.err();

  // (Before the unmap, which sends the focus back to the root window.)
  Window focus = 0;
  int revert = 0;
  XGetInputFocus(dpy_, &focus, &revert);
  EXPECT_EQ(focus, app) << "the input focus moved from the program's window (overlay window 0x" << std::hex << overlay
                        << ")";
  EXPECT_NE(focus, overlay);

  touch("step3");  // the program's window unmapped: the overlay goes too
  ASSERT_TRUE(waitFor("the overlay hidden", [&](const Screen& s, std::string& last) {
    Rect r;
    bool viewable = true;
    const bool there = placeOf(overlay, r, viewable);
    const Look l = lookAt(s, resized);
    last = std::string(there ? (viewable ? "overlay viewable" : "overlay unmapped") : "overlay gone") + ", screen " + l.str();
    return (!there || !viewable) && bareRoot(l);
  })) << c.err();
  touch("step4");  // mapped again
  ASSERT_TRUE(waitForOverlay(app, resized, wireframe)) << c.err();

  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout)) << "restyle run did not end after the program quit";
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  const std::string err = c.err();
  EXPECT_NE(err.find("restyle: overlay: style wireframe on "), std::string::npos) << err;
  EXPECT_EQ(err.find("passing the program's rendering through"), std::string::npos) << err;
  EXPECT_EQ(validationLines(err), "") << "Vulkan validation messages";
}

TEST_F(OverlayE2E, OneOverlayPerProgramWindow) {
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "wireframe", "--validate", "--",
                       binPath("app_overlay"), tmp_.path(), "two"},
                      env(), tmp_.path()));
  const Rect rects[2] = {{50, 60, 300, 200}, {500, 60, 200, 150}};
  ASSERT_TRUE(waitFor("two overlays over two windows", [&](const Screen& s, std::string& last) {
    const Window apps[2] = {findWindow("app_overlay"), findWindow("app_overlay 2")};
    const std::vector<Window> overlays = findWindows("restyle overlay");
    last = std::to_string(overlays.size()) + " overlay windows";
    if (!apps[0] || !apps[1] || overlays.size() != 2) return false;
    for (int i = 0; i < 2; ++i) {
      Rect ra;
      bool va = false, covered = false;
      if (!placeOf(apps[i], ra, va) || !(ra == rects[i])) return false;
      for (Window o : overlays) {
        Rect ro;
        bool vo = false;
        covered = covered || (placeOf(o, ro, vo) && vo && ro == ra);
      }
      const Look l = lookAt(s, rects[i]);
      last += ", window " + std::to_string(i + 1) + (covered ? " covered" : " not covered") + ": " + l.str();
      if (!covered || !wireframe(l)) return false;
    }
    return true;
  })) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  EXPECT_EQ(validationLines(c.err()), "") << "Vulkan validation messages";
}

TEST_F(OverlayE2E, KeysSwitchStylesToggleAndCapture) {
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "toon", "--validate", "--",
                       binPath("app_overlay"), tmp_.path()},
                      env(), tmp_.path()));
  const Rect first{50, 60, 300, 200};
  Window app = 0;
  ASSERT_TRUE(waitFor("app_overlay's window", [&](const Screen&, std::string&) { return (app = findWindow("app_overlay")) != 0; }))
      << c.err();
  ASSERT_TRUE(waitForOverlay(app, first, toon)) << c.err();

  // The built-in styles in order: ..., hatching, toon, blueprint, high-contrast.
  press(XK_F9);
  ASSERT_TRUE(waitForOverlay(app, first, blueprint)) << "F9: toon -> blueprint\n" << c.err();
  press(XK_F10);
  ASSERT_TRUE(waitForOverlay(app, first, toon)) << "F10: blueprint -> toon\n" << c.err();

  press(XK_F11);  // off: the program's own image
  ASSERT_TRUE(waitFor("the program's own image (F11)", [&](const Screen& s, std::string& last) {
    last = lookAt(s, first).str();
    return programsOwn(lookAt(s, first));
  })) << c.err();
  press(XK_F11);  // on again
  ASSERT_TRUE(waitForOverlay(app, first, toon)) << "F11 again\n" << c.err();

  press(XK_F12);
  const std::string capture = tmp_.file("restyle-capture-0.rsf");
  std::vector<scene::Stream> frames;
  ASSERT_TRUE(waitFor("the F12 capture", [&](const Screen&, std::string& last) {
    std::string error;
    frames.clear();
    const bool ok = scene::loadCapture(capture, frames, error);
    last = ok ? std::to_string(frames.size()) + " frames" : error;
    return ok && frames.size() == 1;
  })) << c.err();
  EXPECT_FALSE(frames[0].batches.empty()) << "the cube";

  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  const std::string err = c.err();
  for (const char* line : {"restyle: F9: next style", "restyle: F10: previous style", "restyle: F11: restyle off",
                           "restyle: F11: restyle on", "restyle: F12: capturing the next frame to "})
    EXPECT_NE(err.find(line), std::string::npos) << line << "\n" << err;
  EXPECT_EQ(validationLines(err), "") << "Vulkan validation messages";
}

TEST_F(OverlayE2E, F12WritesAMeshWhenAskedTo) {
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "toon", "--f12-format", "glb", "--",
                       binPath("app_overlay"), tmp_.path()},
                      env(), tmp_.path()));
  const Rect first{50, 60, 300, 200};
  Window app = 0;
  ASSERT_TRUE(waitFor("app_overlay's window", [&](const Screen&, std::string&) { return (app = findWindow("app_overlay")) != 0; }))
      << c.err();
  ASSERT_TRUE(waitForOverlay(app, first, toon)) << c.err();
  press(XK_F12);
  // A complete binary glTF: the file appears under its name only when
  // written (export/file.cpp renames a finished temporary).
  const std::string mesh = tmp_.file("restyle-capture-0.glb");
  ASSERT_TRUE(waitFor("the F12 mesh", [&](const Screen&, std::string& last) {
    std::string bytes;
    if (!readFile(mesh, bytes)) return last = "no " + mesh, false;
    last = std::to_string(bytes.size()) + " bytes";
    return bytes.size() > 12 && bytes.compare(0, 4, "glTF") == 0;
  })) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  EXPECT_FALSE(fileExists(tmp_.file("restyle-capture-0.rsf")));
  EXPECT_EQ(validationLines(c.err()), "") << "Vulkan validation messages";
}

// Never blank (intercept/empty.h): frames restyle has nothing to draw for
// are not shown over the program.
size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(OverlayE2E, AProgramNotCapturedIsSeenAsItDrawsAndTheOverlayComesBackWithGeometry) {
  // app_glsl's pipeline mode: a program pipeline, which restyle does not
  // capture.
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "toon", "--validate", "--",
                       binPath("app_glsl"), tmp_.path(), "pipeline"},
                      env(), tmp_.path()));
  const Rect rect{50, 60, 300, 200};
  Window app = 0;
  ASSERT_TRUE(waitFor("app_glsl's window", [&](const Screen&, std::string&) { return (app = findWindow("app_glsl")) != 0; }))
      << c.err();
  // Frames go by: the line saying why comes once, and for two seconds after
  // it the program's own image is the one on the screen, with no overlay.
  ASSERT_TRUE(waitFor("the line saying why", [&](const Screen&, std::string& last) {
    last = c.err();
    return last.find("draws with program pipelines were not captured") != std::string::npos;
  })) << c.err();
  ASSERT_TRUE(programSeenFor(rect, 2.0)) << c.err();
  // The program draws its cube the fixed-function way: the overlay comes
  // with the styled cube; back to the pipeline: it goes again.
  touch("to-ff");
  ASSERT_TRUE(waitForOverlay(app, rect, toon)) << c.err();
  touch("to-glsl");
  ASSERT_TRUE(waitFor("the overlay hidden again", [&](const Screen& s, std::string& last) {
    const Look l = lookAt(s, rect);
    last = std::to_string(viewableOverlays().size()) + " overlays shown, screen " + l.str();
    return viewableOverlays().empty() && programsOwn(l);
  })) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  const std::string err = c.err();
  EXPECT_EQ(occurrences(err, "restyle: frame "), 1u) << "one line for the one reason\n" << err;
  EXPECT_NE(err.find(" 1 draws with program pipelines were not captured; nothing of the frame is drawn over the "
                     "program"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.find("passing the program's rendering through"), std::string::npos) << err;
  EXPECT_EQ(validationLines(err), "") << "Vulkan validation messages";
}

TEST_F(OverlayE2E, DrawsRefusedByTheFaultLeaveTheProgramVisible) {
  std::vector<EnvVar> e = env();
  e.push_back({"RESTYLE_FAULT", "refuse-draws"});
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "toon", "--skip-app-draws", "--",
                       binPath("app_overlay"), tmp_.path()},
                      e, tmp_.path()));
  const Rect rect{50, 60, 300, 200};
  ASSERT_TRUE(waitFor("the line saying why", [&](const Screen&, std::string& last) {
    last = c.err();
    return last.find("draws refused by RESTYLE_FAULT=refuse-draws were not captured") != std::string::npos;
  })) << c.err();
  // Past --skip-app-draws' warm-up: nothing is skipped, nothing covers the
  // program. Under load (the sanitizer build, two tests at once) the frame
  // the line is about may still be the last skipped one: wait for the
  // program's own image first, then it must stay.
  ASSERT_TRUE(waitFor("the program's own image", [&](const Screen& s, std::string& last) {
    const Look l = lookAt(s, rect);
    last = l.str();
    return l.clear > 0.3 && l.white < 0.01;
  })) << c.err();
  ASSERT_TRUE(programSeenFor(rect, 2.0)) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  EXPECT_EQ(occurrences(c.err(), "restyle: frame "), 1u) << c.err();
}

TEST_F(OverlayE2E, AGlslProgramIsStyledOverItsWindow) {
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "overlay", "--style", "toon", "--validate", "--",
                       binPath("app_glsl"), tmp_.path(), "glsl"},
                      env(), tmp_.path()));
  const Rect rect{50, 60, 300, 200};
  Window app = 0;
  ASSERT_TRUE(waitFor("app_glsl's window", [&](const Screen&, std::string&) { return (app = findWindow("app_glsl")) != 0; }))
      << c.err();
  ASSERT_TRUE(waitForOverlay(app, rect, toon)) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  EXPECT_EQ(c.err().find("not captured"), std::string::npos) << c.err();
  EXPECT_EQ(validationLines(c.err()), "") << "Vulkan validation messages";
}

// An OpenGL ES program drawing through EGL on X11 (Mesa's es2gears_x11,
// GLSL programs): its window gets the overlay, with its gears captured
// after their vertex shader.
TEST_F(OverlayE2E, AnEglWindowGetsTheOverlay) {
  const std::string gears = findInPath("es2gears_x11");
  if (gears.empty()) GTEST_SKIP() << "es2gears_x11 is not installed (mesa-utils)";
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--style", "toon", "--validate", "--", gears}, env(), tmp_.path()));
  Window app = 0;
  ASSERT_TRUE(waitFor("es2gears' window", [&](const Screen&, std::string&) { return (app = findWindow("es2gears")) != 0; }))
      << c.err();
  Rect rect;
  bool viewable = false;
  ASSERT_TRUE(waitFor("es2gears' window mapped", [&](const Screen&, std::string&) {
    return placeOf(app, rect, viewable) && viewable;
  })) << c.err();
  // Toon: the gears' colours with dark outlines on white (es2gears' own frame is black).
  ASSERT_TRUE(waitForOverlay(app, rect, [](const Look& l) { return l.white > 0.3 && l.dark > 0.005; })) << c.err();
  c.stop(5.0);
  const std::string err = c.err();
  EXPECT_NE(err.find("restyle: overlay: style toon on "), std::string::npos) << err;
  EXPECT_EQ(err.find("passing the program's rendering through"), std::string::npos) << err;
  EXPECT_EQ(err.find("not captured"), std::string::npos) << err;
  EXPECT_EQ(validationLines(err), "") << "Vulkan validation messages";
}

TEST_F(OverlayE2E, WithoutAGlxWindowTheProgramIsPassedThrough) {
  // app_immediate draws with OSMesa: no window to cover.
  const ProcResult native = run({binPath("app_immediate"), tmp_.file("native.ppm")}, testEnvironment(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  const ProcResult r = run({cliPath(), "run", "--present", "overlay", "--style", "toon", "--", binPath("app_immediate"),
                            tmp_.file("overlay.ppm")},
                           env(), kTimeout);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find("restyle: overlay: the overlay needs a GLX or EGL window on X11 (this frame came from OSMesa); passing the "
                       "program's rendering through"),
            std::string::npos)
      << r.err;
  std::string a, b;
  ASSERT_TRUE(readFile(tmp_.file("native.ppm"), a));
  ASSERT_TRUE(readFile(tmp_.file("overlay.ppm"), b));
  EXPECT_TRUE(a == b) << "the program's image changed";
  EXPECT_EQ(native.out, r.out) << "the program's glGetError lines changed";

  // The default --present: overlay with a display, passthrough without.
  const ProcResult with_display = run({cliPath(), "run", "--", binPath("app_immediate"), tmp_.file("d.ppm")}, env(), kTimeout);
  ASSERT_TRUE(with_display.ok()) << with_display.describe() << "\n" << with_display.err;
  EXPECT_NE(with_display.err.find("restyle: overlay: style passthrough on "), std::string::npos) << with_display.err;
  const ProcResult without = run({cliPath(), "run", "--", binPath("app_immediate"), tmp_.file("n.ppm")},
                                 testEnvironment(), kTimeout);
  ASSERT_TRUE(without.ok()) << without.describe() << "\n" << without.err;
  EXPECT_EQ(without.err.find("overlay"), std::string::npos) << without.err;
}

TEST_F(OverlayE2E, PencilGlxgearsOverTheGearsWindow) {
  // A plain glxgears on the left for comparison, `restyle run --style
  // pencil -- glxgears` (overlay: the default with a display) on the right.
  Child plain, styled;
  const std::string gears = findInPath("glxgears");
  std::vector<EnvVar> plain_env = testEnvironment();
  plain_env.push_back({"DISPLAY", x_.display()});
  TempDir plain_dir;
  ASSERT_TRUE(plain.start({gears, "-geometry", "300x300+20+20"}, plain_env, plain_dir.path()));
  ASSERT_TRUE(styled.start({cliPath(), "run", "--style", "pencil", "--validate", "--", gears, "-geometry",
                            "300x300+340+20"},
                           env(), tmp_.path()));
  const Rect left{20, 20, 300, 300}, right{340, 20, 300, 300};
  Window app = 0;
  ASSERT_TRUE(waitFor("two gears windows", [&](const Screen&, std::string&) {
    Window root_ret, parent, *children = nullptr;
    unsigned n = 0;
    app = 0;
    XQueryTree(dpy_, DefaultRootWindow(dpy_), &root_ret, &parent, &children, &n);
    for (unsigned i = 0; i < n; ++i) {
      Rect r;
      bool v = false;
      char* name = nullptr;
      if (XFetchName(dpy_, children[i], &name) && name) {
        if (std::string(name) == "glxgears" && placeOf(children[i], r, v) && r == right) app = children[i];
        XFree(name);
      }
    }
    if (children) XFree(children);
    return app != 0;
  })) << styled.err();
  // Pencil: graphite on light paper; glxgears' own frame is black.
  ASSERT_TRUE(waitForOverlay(app, right, [](const Look& l) { return l.light > 0.6 && l.dark > 0.005; })) << styled.err();
  Screen s;
  ASSERT_TRUE(waitFor("the plain gears drawn", [&](const Screen& sc, std::string& last) {
    const Look l = lookAt(sc, left);
    last = l.str();
    s = sc;
    return l.light < 0.2 && l.dark > 0.3;
  }));
  const Look lr = lookAt(s, right), ll = lookAt(s, left);
  std::printf("plain glxgears %s\npencil overlay %s\n", ll.str().c_str(), lr.str().c_str());
  EXPECT_GT(lr.light, 0.6);

  // The screenshot: both windows with a margin.
  vk::Pixels px;
  px.width = 660;
  px.height = 340;
  px.rgba.resize(size_t(px.width) * px.height * 4);
  for (uint32_t y = 0; y < px.height; ++y)
    for (uint32_t x = 0; x < px.width; ++x) {
      const uint8_t* p = s.at(x, y);
      uint8_t* o = &px.rgba[(size_t(y) * px.width + x) * 4];
      o[0] = p[0];
      o[1] = p[1];
      o[2] = p[2];
      o[3] = 255;
    }
  const char* shot_env = std::getenv("RESTYLE_SCREENSHOT");
  const std::string shot = shot_env && *shot_env ? shot_env : tmp_.file("overlay-pencil-glxgears.png");
  std::string error;
  EXPECT_TRUE(vk::writePng(shot, px, error)) << error;
  std::printf("screenshot: %s\n", shot.c_str());

  styled.stop(5.0);
  plain.stop(5.0);
  const std::string err = styled.err();
  EXPECT_NE(err.find("restyle: overlay: style pencil on "), std::string::npos) << err;
  EXPECT_EQ(err.find("passing the program's rendering through"), std::string::npos) << err;
  EXPECT_EQ(validationLines(err), "") << "Vulkan validation messages";
}

}  // namespace
}  // namespace restyle::e2e
