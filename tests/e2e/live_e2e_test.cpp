// End-to-end tests of the programs a live layer must live with:
//   - --follow-children: app_spawn execs (execv, execve and posix_spawn
//     with the environment it started with) and forks without exec; only
//     with the flag do the exec'd children have the layer (mapped, with the
//     settings, their own control socket and their own output directory
//     OUT.PID); without it they have no layer, no RESTYLE_* and no
//     librestyle in LD_PRELOAD; the forked child never serves or removes the
//     parent's socket, and ends as it does without restyle;
//   - under a private Xvfb (read back with XGetImage of the root window):
//     two windows drawn by two threads with a context each get one overlay
//     each, both styled, in overlay mode; both windows show the style in
//     inplace mode; headless draws frames of both sizes; a GLXWindow
//     (glXCreateWindow + glXMakeContextCurrent) gets its overlay;
//   - a program that exits without destroying its context, in every styled
//     mode, ends with status 0 and the output it has without restyle;
//   - a program that dlopens libGL, dlcloses it and dlopens it again;
//   - a param set with `restyle ctl param` survives a hot reload of the same
//     style file, and goes back to its default when the new file puts the
//     value out of range (one log line).
// The program's own stdout is compared with a run without restyle; the
// Vulkan validation layers are on in the styled runs and must say nothing.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/e2e/process.h"
#include "vk/restyler.h"

// Last: Xlib's macros (None, Bool, Status, ...) would break the headers above.
#include <X11/Xlib.h>
#include <X11/Xutil.h>

extern char** environ;

namespace restyle::e2e {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTimeout = 60.0;  // hard limit for a child that should end by itself, seconds
constexpr double kPoll = 20.0;     // how long a screen condition may take to show up, seconds

std::string linesWith(const std::string& text, const std::string& word) {
  std::istringstream in(text);
  std::string line, found;
  while (std::getline(in, line))
    if (line.find(word) != std::string::npos) found += line + "\n";
  return found;
}

std::vector<std::string> splitWords(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// app_spawn's report lines: "<role> pid P layer L preload X present Y socket S".
struct Report {
  std::string role, pid, layer, preload, present, socket;
};

std::vector<Report> reports(const std::string& out) {
  std::vector<Report> r;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto w = splitWords(line);
    if (w.size() == 11 && w[1] == "pid" && w[3] == "layer" && w[5] == "preload" && w[7] == "present" && w[9] == "socket")
      r.push_back({w[0], w[2], w[4], w[6], w[8], w[10]});
  }
  return r;
}

// The lines of out that are not reports (those name pids).
std::string withoutReports(const std::string& out) {
  std::istringstream in(out);
  std::string line, kept;
  while (std::getline(in, line)) {
    const auto w = splitWords(line);
    if (!(w.size() == 11 && w[1] == "pid")) kept += line + "\n";
  }
  return kept;
}

// ---------------------------------------------------------------- follow children (no display)

class FollowChildrenE2E : public ::testing::Test {
 protected:
  void SetUp() override {
#if defined(__SANITIZE_ADDRESS__)
    // ASan's runtime, preloaded ahead of the layer, intercepts posix_spawn
    // itself and calls libc's directly, past the layer's hook, so the spawned
    // child's environment is not cleaned (or followed) in sanitizer builds.
    // The release build runs these tests.
    GTEST_SKIP() << "posix_spawn is ASan's own interceptor in sanitizer builds";
#endif
    ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
    ASSERT_TRUE(fileExists(binPath("app_spawn"))) << "app_spawn is not built";
    ASSERT_TRUE(fs::create_directory(tmp_.file("run")));
    ASSERT_TRUE(fs::create_directory(tmp_.file("native")));
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("live e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"XDG_RUNTIME_DIR", tmp_.path()});
    e.push_back({"DISPLAY", std::nullopt});
    return e;
  }
  ProcResult runSpawn(bool follow) const {
    std::vector<std::string> argv = {cliPath(), "run", "--present", "headless", "--style", "wireframe", "--validate",
                                     "--out", tmp_.file("out")};
    if (follow) argv.push_back("--follow-children");
    argv.insert(argv.end(), {"--", binPath("app_spawn"), "parent", tmp_.file("run")});
    return run(argv, env(), kTimeout);
  }
  ProcResult runNative() const { return run({binPath("app_spawn"), "parent", tmp_.file("native")}, env(), kTimeout); }
  // The OUT.PID directories next to OUT.
  std::vector<std::string> childOutDirs() const {
    std::vector<std::string> dirs;
    for (const std::string& name : tmp_.list())
      if (name.rfind("out.", 0) == 0) dirs.push_back(name);
    return dirs;
  }
  static size_t pngs(const std::string& dir) {
    size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      n += e.path().extension() == ".png";
    return n;
  }
  TempDir tmp_;
};

TEST_F(FollowChildrenE2E, WithoutTheFlagChildrenRunWithoutTheLayer) {
  const ProcResult native = runNative();
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  const ProcResult r = runSpawn(false);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  // The program's own lines (children's exit statuses, the forked child's
  // end) are what they are without restyle.
  EXPECT_EQ(withoutReports(r.out), withoutReports(native.out)) << r.err;
  const auto reps = reports(r.out);
  ASSERT_EQ(reps.size(), 6u) << r.out;
  int children = 0;
  for (const Report& p : reps) {
    if (p.role == "parent") {
      EXPECT_EQ(p.layer, "yes");
      EXPECT_EQ(p.present, "-") << "the parent's environment keeps no RESTYLE_* for its children";
      EXPECT_EQ(p.preload.find("librestyle"), std::string::npos) << p.preload;
      EXPECT_EQ(p.socket, "yes") << "the parent's control socket";
    } else if (p.role == "child") {
      ++children;
      EXPECT_EQ(p.layer, "no") << "an exec'd child has the layer without --follow-children";
      EXPECT_EQ(p.preload.find("librestyle"), std::string::npos) << p.preload;
      EXPECT_EQ(p.present, "-");
      EXPECT_EQ(p.socket, "no");
    } else {
      EXPECT_EQ(p.role, "forked");
      EXPECT_EQ(p.socket, "no") << "the forked child must not serve a socket of its own";
    }
  }
  EXPECT_EQ(children, 3);
  // The children's images are their own, unchanged.
  for (int k = 1; k <= 3; ++k) {
    std::string a, b;
    ASSERT_TRUE(readFile(tmp_.file("run/child-" + std::to_string(k) + ".ppm"), a));
    ASSERT_TRUE(readFile(tmp_.file("native/child-" + std::to_string(k) + ".ppm"), b));
    EXPECT_TRUE(a == b) << "child " << k << "'s image differs from its image without restyle";
  }
  // Only the parent drew styled frames (6 of them); no child wrote any.
  EXPECT_EQ(pngs(tmp_.file("out")), 6u);
  EXPECT_TRUE(childOutDirs().empty());
  EXPECT_EQ(linesWith(r.err, "validation"), "");
  EXPECT_EQ(linesWith(r.err, "internal error"), "");
}

TEST_F(FollowChildrenE2E, WithTheFlagEachExecdChildHasTheLayerItsSocketAndOutput) {
  const ProcResult native = runNative();
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  const ProcResult r = runSpawn(true);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  EXPECT_EQ(withoutReports(r.out), withoutReports(native.out)) << r.err;
  const auto reps = reports(r.out);
  ASSERT_EQ(reps.size(), 6u) << r.out;
  std::vector<std::string> child_pids;
  std::string parent_pid;
  for (const Report& p : reps) {
    if (p.role == "parent" || p.role == "child") {
      EXPECT_EQ(p.layer, "yes") << p.role << " " << p.pid;
      EXPECT_EQ(p.present, "headless") << p.role << " " << p.pid;
      EXPECT_NE(p.preload.find("librestyle"), std::string::npos) << p.preload;
      EXPECT_EQ(p.socket, "yes") << p.role << " " << p.pid << ": its own control socket";
    }
    if (p.role == "child") child_pids.push_back(p.pid);
    if (p.role == "parent") parent_pid = p.pid;
    if (p.role == "forked") {
      EXPECT_EQ(p.socket, "no");
    }
  }
  ASSERT_EQ(child_pids.size(), 3u);
  // Each exec'd child drew its 3 frames into OUT.PID; the parent its 6 into OUT.
  EXPECT_EQ(pngs(tmp_.file("out")), 6u);
  std::vector<std::string> dirs = childOutDirs();
  std::sort(dirs.begin(), dirs.end());
  std::vector<std::string> expected;
  for (const std::string& pid : child_pids) expected.push_back("out." + pid);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(dirs, expected);
  for (const std::string& d : dirs) EXPECT_EQ(pngs(tmp_.file(d)), 3u) << d;
  // The child's own images are unchanged by the layer (headless draws beside them).
  for (int k = 1; k <= 3; ++k) {
    std::string a, b;
    ASSERT_TRUE(readFile(tmp_.file("run/child-" + std::to_string(k) + ".ppm"), a));
    ASSERT_TRUE(readFile(tmp_.file("native/child-" + std::to_string(k) + ".ppm"), b));
    EXPECT_TRUE(a == b) << "child " << k << "'s image differs from its image without restyle";
  }
  EXPECT_EQ(linesWith(r.err, "validation"), "");
  EXPECT_EQ(linesWith(r.err, "internal error"), "");
  // Every process logged its own start line.
  EXPECT_GE(std::count(r.err.begin(), r.err.end(), '\n'), 4) << r.err;
}

// ---------------------------------------------------------------- params across a hot reload

using json = nlohmann::json;

bool pollFor(const std::function<bool()>& ok, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  do {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  } while (Clock::now() < until);
  return false;
}

// Replaces a file's contents in one step (rename), as editors do.
void replaceFile(const std::string& path, const std::string& text) {
  std::ofstream(path + ".new") << text;
  fs::rename(path + ".new", path);
}

size_t countOf(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ParamsE2E, AParamSetWithCtlSurvivesAReloadOfTheSameStyle) {
  ASSERT_TRUE(fileExists(binPath("restyle-demo"))) << "restyle-demo is not built";
  TempDir tmp;
  std::string toml;
  ASSERT_TRUE(readFile(std::string(RESTYLE_SOURCE_DIR) + "/styles/wireframe.toml", toml));
  const std::string style = tmp.file("w.toml");
  replaceFile(style, toml);
  std::vector<EnvVar> env = testEnvironment();
  env.push_back({"XDG_RUNTIME_DIR", tmp.path()});
  Child c;
  ASSERT_TRUE(c.start({cliPath(), "run", "--present", "headless", "--watch", "--style", style, "--out",
                       tmp.file("out"), "--", binPath("restyle-demo"), "--size", "96x72", "--frames", "100000",
                       "--out", tmp.file("demo.png")},
                      env, tmp.path()));
  auto status = [&](json& s) {
    const ProcResult r = run({cliPath(), "ctl", "status"}, env, kTimeout);
    if (!r.ok()) return false;
    s = json::parse(r.out, nullptr, false);
    return s.is_object() && s.contains("params") && s["params"].contains("line_width");
  };
  auto lineWidth = [&](float& w) {
    json s;
    if (!status(s)) return false;
    w = s["params"]["line_width"][0].get<float>();
    return true;
  };
  float w = 0;
  ASSERT_TRUE(pollFor([&] { return lineWidth(w); }, kPoll)) << c.err();
  EXPECT_FLOAT_EQ(w, 1.0f) << "the file's default";
  const ProcResult set = run({cliPath(), "ctl", "param", "line_width", "3"}, env, kTimeout);
  ASSERT_TRUE(set.ok()) << set.describe() << "\n" << set.err;
  ASSERT_TRUE(pollFor([&] { return lineWidth(w) && w == 3.0f; }, kPoll)) << "line_width " << w << "\n" << c.err();

  // The same file, edited (a comment): reloaded, the param keeps its value.
  const size_t loads = countOf(c.err(), "restyle: style wireframe");
  replaceFile(style, toml + "# edited\n");
  ASSERT_TRUE(pollFor([&] { return countOf(c.err(), "restyle: style wireframe") > loads; }, kPoll)) << c.err();
  ASSERT_TRUE(lineWidth(w));
  EXPECT_FLOAT_EQ(w, 3.0f) << "line_width after the reload\n" << c.err();

  // The new file allows at most 2: back to the default, said once.
  const std::string narrow = "line_width = { type = \"float\", default = 1.0, min = 0.25, max = 2.0,";
  const size_t at = toml.find("line_width = { type = \"float\", default = 1.0, min = 0.25, max = 10.0,");
  ASSERT_NE(at, std::string::npos) << "wireframe.toml's line_width changed; update this test";
  std::string edited = toml;
  edited.replace(at, narrow.size() + 1, narrow);
  replaceFile(style, edited);
  const std::string dropped = "restyle: reload: back to the default: line_width (out of the new range)";
  ASSERT_TRUE(pollFor([&] { return c.err().find(dropped) != std::string::npos; }, kPoll)) << c.err();
  ASSERT_TRUE(pollFor([&] { return lineWidth(w) && w == 1.0f; }, kPoll)) << "line_width " << w;
  EXPECT_EQ(countOf(c.err(), "back to the default"), 1u) << c.err();
  c.stop(5.0);
  EXPECT_EQ(linesWith(c.err(), "internal error"), "");
}

// ---------------------------------------------------------------- under Xvfb

struct Rect {
  int x = 0, y = 0, w = 0, h = 0;
  bool operator==(const Rect& o) const { return x == o.x && y == o.y && w == o.w && h == o.h; }
  std::string str() const {
    return std::to_string(w) + "x" + std::to_string(h) + "+" + std::to_string(x) + "+" + std::to_string(y);
  }
};

// Pixel classes inside a rectangle (3 pixels in from its edges), as fractions.
struct Look {
  double white = 0;  // every channel >= 245: wireframe's paper
  double dark = 0;   // every channel < 70: its lines
  double own = 0;    // one of app_multi's own clear colours, within 12
  std::string str() const {
    char b[96];
    std::snprintf(b, sizeof b, "white %.3f dark %.3f own clear colour %.3f", white, dark, own);
    return b;
  }
};

bool wireframe(const Look& l) { return l.white > 0.6 && l.dark > 0.002 && l.own < 0.01; }

class LiveXE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    x_.start();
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
    ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("live e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    e.push_back({"XDG_RUNTIME_DIR", tmp_.path()});
    return e;
  }
  std::vector<std::string> styled(const std::string& mode, const std::vector<std::string>& program) const {
    std::vector<std::string> argv = {cliPath(), "run", "--present", mode, "--style", "wireframe", "--validate"};
    if (mode == "headless") argv.insert(argv.end(), {"--out", tmp_.file("out")});
    argv.push_back("--");
    argv.insert(argv.end(), program.begin(), program.end());
    return argv;
  }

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
  static Look lookAt(const Rect& r) {
    Look l;
    XImage* img = XGetImage(dpy_, DefaultRootWindow(dpy_), r.x, r.y, unsigned(r.w), unsigned(r.h), AllPlanes, ZPixmap);
    if (!img) return l;
    uint64_t n = 0, white = 0, dark = 0, own = 0;
    for (int y = 3; y < r.h - 3; ++y)
      for (int x = 3; x < r.w - 3; ++x) {
        const unsigned long v = XGetPixel(img, x, y);
        const int R = int((v >> 16) & 255), G = int((v >> 8) & 255), B = int(v & 255);
        ++n;
        white += R >= 245 && G >= 245 && B >= 245;
        dark += R < 70 && G < 70 && B < 70;
        own += (std::abs(R - 26) <= 12 && std::abs(G - 38) <= 12 && std::abs(B - 89) <= 12) ||
               (std::abs(R - 26) <= 12 && std::abs(G - 77) <= 12 && std::abs(B - 26) <= 12);
      }
    XDestroyImage(img);
    if (n) {
      l.white = double(white) / double(n);
      l.dark = double(dark) / double(n);
      l.own = double(own) / double(n);
    }
    return l;
  }
  // Polls until check() holds; on timeout, its last description.
  ::testing::AssertionResult waitFor(const std::string& what, const std::function<bool(std::string&)>& check,
                                     double timeout_s = kPoll) const {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::string last;
    do {
      XSync(dpy_, False);
      if (check(last)) return ::testing::AssertionSuccess();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (Clock::now() < until);
    return ::testing::AssertionFailure() << what << " did not happen within " << timeout_s << " s; last: " << last;
  }
  // Every window named names[i] is at rects[i], covered by an overlay of
  // the same rectangle when overlays is set (one per window, no more), and
  // looks(the screen there).
  ::testing::AssertionResult waitForWindows(const std::vector<std::string>& names, const std::vector<Rect>& rects,
                                            bool overlays, const std::function<bool(const Look&)>& looks) const {
    return waitFor("the windows styled", [&](std::string& last) {
      const std::vector<Window> ours = findWindows("restyle overlay");
      last = std::to_string(ours.size()) + " overlay windows";
      if (overlays != !ours.empty() || (overlays && ours.size() != names.size())) return false;
      for (size_t i = 0; i < names.size(); ++i) {
        const std::vector<Window> app = findWindows(names[i]);
        Rect ra;
        bool va = false, covered = !overlays;
        if (app.size() != 1 || !placeOf(app[0], ra, va) || !va || !(ra == rects[i])) {
          last += ", " + names[i] + " not there yet";
          return false;
        }
        for (Window o : ours) {
          Rect ro;
          bool vo = false;
          covered = covered || (placeOf(o, ro, vo) && vo && ro == ra);
        }
        const Look l = lookAt(rects[i]);
        last += ", " + names[i] + (covered ? "" : " not covered") + ": " + l.str();
        if (!covered || !looks(l)) return false;
      }
      return true;
    });
  }
  void touch(const std::string& name) const { std::ofstream(tmp_.file(name)) << ""; }

  static SuiteXvfb x_;
  static Display* dpy_;
  TempDir tmp_;
};
SuiteXvfb LiveXE2E::x_;
Display* LiveXE2E::dpy_ = nullptr;

const Rect kWin1{40, 40, 240, 180}, kWin2{340, 40, 200, 150};

TEST_F(LiveXE2E, TwoThreadsTwoContextsTwoWindowsInEveryMode) {
  const ProcResult native = run({binPath("app_multi"), "threads", tmp_.path(), "20"}, env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  for (const std::string mode : {"overlay", "inplace"}) {
    SCOPED_TRACE(mode);
    fs::remove(tmp_.file("quit"));
    Child c;
    ASSERT_TRUE(c.start(styled(mode, {binPath("app_multi"), "threads", tmp_.path()}), env(), tmp_.path()));
    EXPECT_TRUE(waitForWindows({"app_multi 1", "app_multi 2"}, {kWin1, kWin2}, mode == "overlay", wireframe))
        << c.err();
    touch("quit");
    ASSERT_TRUE(c.wait(kTimeout)) << "restyle run did not end after the program quit";
    EXPECT_EQ(c.exitCode(), 0) << c.err();
    EXPECT_EQ(c.out(), native.out) << "the program's own output";
    EXPECT_EQ(linesWith(c.err(), "validation"), "");
    EXPECT_EQ(linesWith(c.err(), "passing the program's rendering through"), "") << c.err();
  }
  // Headless: each context's frames styled at its own window's size.
  fs::remove(tmp_.file("quit"));
  const ProcResult h = run(styled("headless", {binPath("app_multi"), "threads", tmp_.path(), "6"}), env(), kTimeout);
  ASSERT_TRUE(h.ok()) << h.describe() << "\n" << h.err;
  EXPECT_EQ(h.out, native.out);
  std::map<std::string, int> sizes;
  for (const auto& e : fs::directory_iterator(tmp_.file("out"))) {
    vk::Pixels px;
    std::string error;
    ASSERT_TRUE(vk::readPng(e.path().string(), px, error)) << error;
    sizes[std::to_string(px.width) + "x" + std::to_string(px.height)]++;
  }
  EXPECT_EQ(sizes["240x180"], 6) << "window 1's frames";
  EXPECT_EQ(sizes["200x150"], 6) << "window 2's frames";
  EXPECT_EQ(linesWith(h.err, "validation"), "");
}

TEST_F(LiveXE2E, AGlxWindowGetsItsOverlay) {
  Child c;
  ASSERT_TRUE(c.start(styled("overlay", {binPath("app_multi"), "glxwindow", tmp_.path()}), env(), tmp_.path()));
  EXPECT_TRUE(waitForWindows({"app_multi 1"}, {kWin1}, true, wireframe)) << c.err();
  touch("quit");
  ASSERT_TRUE(c.wait(kTimeout));
  EXPECT_EQ(c.exitCode(), 0) << c.err();
  EXPECT_EQ(c.out(), "window 1 frames some glGetError 0x0000\n");
  EXPECT_EQ(linesWith(c.err(), "not an X window"), "");
  EXPECT_EQ(linesWith(c.err(), "validation"), "");
}

TEST_F(LiveXE2E, AProgramThatExitsWithoutDestroyingItsContextEndsCleanly) {
  const ProcResult native = run({binPath("app_multi"), "nodestroy", tmp_.path(), "8"}, env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  for (const std::string mode : {"overlay", "inplace", "headless"}) {
    SCOPED_TRACE(mode);
    const ProcResult r = run(styled(mode, {binPath("app_multi"), "nodestroy", tmp_.path(), "8"}), env(), kTimeout);
    EXPECT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    EXPECT_EQ(r.out, native.out);
    EXPECT_EQ(linesWith(r.err, "internal error"), "");
    EXPECT_EQ(linesWith(r.err, "validation"), "");
  }
  // The geometry drawn after the last swap is the capture's last frame.
  const ProcResult cap = run({cliPath(), "capture", "-o", tmp_.file("exit.rsf"), "--", binPath("app_multi"),
                              "nodestroy", tmp_.path(), "3"},
                             env(), kTimeout);
  EXPECT_TRUE(cap.ok()) << cap.describe() << "\n" << cap.err;
  EXPECT_NE(cap.err.find("captured 4 frames"), std::string::npos) << cap.err;
}

TEST_F(LiveXE2E, LibGLDlopenedDlclosedAndDlopenedAgain) {
#if defined(__SANITIZE_ADDRESS__)
  // As with posix_spawn: ASan's runtime, preloaded ahead of the layer,
  // intercepts dlclose and calls libc's directly, so the layer never learns
  // that libGL was unloaded and calls into the old mapping (a crash whenever
  // the new libGL lands elsewhere). The release build runs this test.
  GTEST_SKIP() << "dlclose is ASan's own interceptor in sanitizer builds";
#endif
  const ProcResult native = run({binPath("app_dlclose"), "5"}, env(), kTimeout);
  ASSERT_TRUE(native.ok()) << native.describe() << "\n" << native.err;
  const ProcResult r = run(styled("headless", {binPath("app_dlclose"), "5"}), env(), kTimeout);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  EXPECT_EQ(r.out, native.out);
  // Both rounds' frames were recorded and drawn.
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(tmp_.file("out"))) n += e.path().extension() == ".png";
  EXPECT_EQ(n, 10u) << r.err;
  EXPECT_EQ(linesWith(r.err, "has no real function"), "");
  EXPECT_EQ(linesWith(r.err, "validation"), "");
}

}  // namespace
}  // namespace restyle::e2e
