// End-to-end tests of `restyle run --present inplace` on OpenGL ES and
// core-profile contexts (intercept/inplace_shader.cpp: the image drawn with
// a program of the layer's own), under a private Xvfb, the window read
// back from the X server with the test's own Xlib connection (XGetImage of
// the root window over the program's window) while the program runs:
//   - app_glsl_core (GL 3.3 core, GLX): the window shows the toon look
//     (white paper) where the program clears to dark blue; its transform
//     feedback hashes, query counts and glGetError lines are the same as
//     without the layer; nothing falls back to passthrough;
//   - app_gles (ES 2 through EGL on X11; Mesa gives an ES 3.2 context) the
//     same; with Mesa made to give a real ES 2.0 context
//     (MESA_GLES_VERSION_OVERRIDE=2.0) nothing is captured (no transform
//     feedback) and the window shows the program's own image;
//   - es2gears_x11 (skipped when not installed): the toon gears, white
//     around coloured gears with dark outlines, where es2gears' own frame
//     is black.
// The runs have the validation layers on and must log nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "tests/e2e/process.h"

// Last: Xlib's macros (None, Bool, Status, ...) would break the headers above.
#include <X11/Xlib.h>
#include <X11/Xutil.h>

namespace restyle::e2e {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTimeout = 60.0;  // hard limit for a child that should end by itself, seconds
constexpr double kPoll = 20.0;     // how long the styled window may take to show up, seconds

// What a window shows: shares of its pixels.
struct Look {
  double white = 0;     // every channel >= 245
  double dark = 0;      // every channel <= 60
  double coloured = 0;  // max - min channel >= 80 (the gears' red, green, blue)
  double clear = 0;     // the test programs' clear colour (0.1, 0.15, 0.35), within 12/255
  std::string str() const {
    char b[128];
    std::snprintf(b, sizeof b, "white %.3f, dark %.3f, coloured %.3f, clear %.3f", white, dark, coloured, clear);
    return b;
  }
};

class InplaceShaderE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    x_.start();
    if (!x_.skip.empty() || !x_.failure.empty()) return;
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
    if (HasFailure()) tmp_.keep();
  }
  std::vector<EnvVar> env(const std::vector<EnvVar>& extra = {}) const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    e.push_back({"XDG_RUNTIME_DIR", tmp_.path()});
    e.insert(e.end(), extra.begin(), extra.end());
    return e;
  }
  static std::vector<std::string> inplace(const std::vector<std::string>& argv) {
    std::vector<std::string> a = {cliPath(), "run", "--present", "inplace", "--style", "toon", "--validate", "--"};
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  }

  // The top-level window named name, or 0.
  static Window findWindow(const std::string& name) {
    Window root_ret, parent, found = 0;
    Window* children = nullptr;
    unsigned n = 0;
    if (!XQueryTree(dpy_, DefaultRootWindow(dpy_), &root_ret, &parent, &children, &n)) return 0;
    for (unsigned i = 0; i < n && !found; ++i) {
      char* wm_name = nullptr;
      if (XFetchName(dpy_, children[i], &wm_name) && wm_name) {
        if (name == wm_name) found = children[i];
        XFree(wm_name);
      }
    }
    if (children) XFree(children);
    return found;
  }
  // What the screen shows over the viewable window w; false when it is not.
  static bool lookAt(Window w, Look& l) {
    XWindowAttributes a;
    if (!XGetWindowAttributes(dpy_, w, &a) || a.map_state != IsViewable || a.width <= 0 || a.height <= 0) return false;
    Window child;
    int x = 0, y = 0;
    XTranslateCoordinates(dpy_, w, DefaultRootWindow(dpy_), 0, 0, &x, &y, &child);
    XImage* img =
        XGetImage(dpy_, DefaultRootWindow(dpy_), x, y, unsigned(a.width), unsigned(a.height), AllPlanes, ZPixmap);
    if (!img) return false;
    uint64_t white = 0, dark = 0, coloured = 0, clear = 0;
    for (int j = 0; j < a.height; ++j)
      for (int i = 0; i < a.width; ++i) {
        const unsigned long p = XGetPixel(img, i, j);
        const int r = int(p >> 16 & 0xff), g = int(p >> 8 & 0xff), b = int(p & 0xff);
        const int hi = std::max(r, std::max(g, b)), lo = std::min(r, std::min(g, b));
        white += lo >= 245;
        dark += hi <= 60;
        coloured += hi - lo >= 80;
        clear += std::abs(r - 26) <= 12 && std::abs(g - 38) <= 12 && std::abs(b - 89) <= 12;
      }
    XDestroyImage(img);
    const double n = double(a.width) * double(a.height);
    l = {double(white) / n, double(dark) / n, double(coloured) / n, double(clear) / n};
    return true;
  }
  // Polls the window named name until looks(look) holds.
  ::testing::AssertionResult waitForLook(const std::string& name, const std::function<bool(const Look&)>& looks) const {
    const auto until = Clock::now() + std::chrono::duration<double>(kPoll);
    std::string last = "no viewable window";
    do {
      Look l;
      if (const Window w = findWindow(name); w && lookAt(w, l)) {
        if (looks(l)) {
          std::printf("%s: %s\n", name.c_str(), l.str().c_str());
          return ::testing::AssertionSuccess();
        }
        last = l.str();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (Clock::now() < until);
    return ::testing::AssertionFailure() << name << "'s window did not look right within " << kPoll
                                         << " s; last: " << last;
  }
  // The program's own frames look like look_native, and styled inplace
  // like look_styled; a second, finite run under inplace prints what the
  // program prints natively.
  void check(const std::string& name, const std::vector<std::string>& forever, const std::vector<std::string>& finite,
             const std::function<bool(const Look&)>& native_look, const std::function<bool(const Look&)>& styled_look,
             const std::vector<EnvVar>& extra = {}) {
    {
      Child c;
      ASSERT_TRUE(c.start(forever, env(extra), tmp_.path()));
      EXPECT_TRUE(waitForLook(name, native_look)) << "natively\n" << c.err();
      c.stop(5.0);
    }
    {
      Child c;
      ASSERT_TRUE(c.start(inplace(forever), env(extra), tmp_.path()));
      EXPECT_TRUE(waitForLook(name, styled_look)) << "under inplace\n" << c.err();
      c.stop(5.0);
      const std::string err = c.err();
      EXPECT_NE(err.find("restyle: inplace: style toon on "), std::string::npos) << err;
      EXPECT_EQ(err.find("passing the program's rendering through"), std::string::npos) << err;
      EXPECT_EQ(err.find("validation"), std::string::npos) << err;
    }
    if (finite.empty()) return;
    const ProcResult native = run(finite, env(extra), kTimeout);
    ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
    const ProcResult r = run(inplace(finite), env(extra), kTimeout);
    ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    EXPECT_EQ(r.out, native.out) << "what the program printed changed";
    EXPECT_NE(r.out.find("glGetError: 0x0000"), std::string::npos) << r.out;
    EXPECT_EQ(r.err.find("passing the program's rendering through"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
  }

  static SuiteXvfb x_;
  static Display* dpy_;
  TempDir tmp_;
};
SuiteXvfb InplaceShaderE2E::x_;
Display* InplaceShaderE2E::dpy_ = nullptr;

// The test programs clear to a dark blue (0.1, 0.15, 0.35); toon draws on white.
bool programsOwn(const Look& l) { return l.clear > 0.5 && l.white < 0.01; }
bool toonPaper(const Look& l) { return l.white > 0.5 && l.dark < 0.3; }

TEST_F(InplaceShaderE2E, CoreProfileWindowShowsTheStyleAndTheProgramsResultsStay) {
  // 100000 frames: until stopped (a frame takes well under a millisecond natively).
  check("app_glsl_core", {binPath("app_glsl_core"), "100000"}, {binPath("app_glsl_core"), "6"}, programsOwn, toonPaper);
}

TEST_F(InplaceShaderE2E, Es2WindowThroughEglShowsTheStyle) {
  check("app_gles", {binPath("app_gles"), "100000"}, {binPath("app_gles"), "5"}, programsOwn, toonPaper);
}

// A real ES 2.0 context has no transform feedback: restyle captures none of
// its draws, and never blank leaves its frames as it drew them (no
// fallback, no error, its output unchanged).
TEST_F(InplaceShaderE2E, RealEs2ContextIsSeenAsItDrew) {
  check("app_gles", {binPath("app_gles"), "100000"}, {binPath("app_gles"), "5"}, programsOwn, programsOwn,
        {{"MESA_GLES_VERSION_OVERRIDE", "2.0"}});
}

TEST_F(InplaceShaderE2E, Es2gearsShowsTheToonGears) {
  const std::string gears = findInPath("es2gears_x11");
  if (gears.empty()) GTEST_SKIP() << "es2gears_x11 is not installed (mesa-utils)";
  // es2gears' own frame: coloured gears on black.
  check(
      "es2gears", {gears}, {}, [](const Look& l) { return l.dark > 0.4 && l.white < 0.01 && l.coloured > 0.1; },
      // Toon: white paper around the gears' colours, with dark outlines.
      [](const Look& l) { return l.white > 0.3 && l.coloured > 0.1 && l.dark > 0.005 && l.dark < 0.3; });
}

}  // namespace
}  // namespace restyle::e2e
