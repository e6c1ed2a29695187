// Hot reload, end to end, with the built `restyle` binary:
//   - `restyle view demo.rsf --style COPY --out DIR` on a copy of the toon
//     style (from `restyle styles --path toon`) with its fragment shader and
//     an include of our own beside it: view-0000.png at start; an edit of the
//     style file (replaced by rename, as editors save), of the fragment shader
//     and of the include each give the next image, different from the one
//     before; a GLSL error, an unknown TOML key, a param out of range and a
//     missing include each print their "file:line:" once (again once after a
//     second edit with the same error), write no image and leave the process
//     running; each fix gives an image equal to the look before the break;
//     SIGINT ends it with status 0;
//   - `view` without --out, and --exit-after;
//   - the window form under a private Xvfb (read back with XGetImage): the
//     window shows what `restyle render` draws, an edit shows, a broken edit
//     puts a red banner over the last good image and the fix takes it away,
//     a mouse drag (XTest) turns the camera, q ends it with status 0;
//   - `restyle run --present headless --watch` on the demo program looping
//     (OSMesa): an edit of the style's background shows in the frames that
//     follow, a broken edit is logged once while the frames keep coming in the
//     last good style, and the fix shows.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/e2e/process.h"
#include "tests/vk/image_compare.h"
#include "vk/restyler.h"

// Xlib last: its macros (None, Status, ...) would break the headers above.
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/extensions/XTest.h>
#include <X11/keysym.h>

#ifndef RESTYLE_SOURCE_DIR
#error "RESTYLE_SOURCE_DIR must be defined (the source tree)"
#endif

extern char** environ;

namespace restyle::e2e {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kStepTimeout = 30.0;  // seconds for any one awaited change
// Long enough for a debounced reload (100 ms) to have been made: used only
// to check that something does NOT happen.
constexpr auto kQuiet = std::chrono::milliseconds(1200);

std::string scene(const std::string& name) { return std::string(RESTYLE_SOURCE_DIR) + "/tests/golden/scenes/" + name; }

std::string readText(const std::string& path) {
  std::string s;
  readFile(path, s);
  return s;
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

// As editors save: a new file renamed over the old one.
void replaceByRename(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".new~";
  writeText(tmp, text);
  fs::rename(tmp, path);
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the text";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// The 1-based number of the line holding needle.
int lineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + int(std::count(text.begin(), text.begin() + long(at), '\n'));
}

size_t countOf(const std::string& hay, const std::string& needle) {
  size_t n = 0;
  for (size_t at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
  return n;
}

size_t linesStartingWith(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) n += line.rfind(prefix, 0) == 0;
  return n;
}

bool waitFor(const std::function<bool()>& done, double timeout_s = kStepTimeout) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

// A child left running while the test edits files: stdout and stderr go to
// files, in its own process group, killed with the group at the end.
class Background {
 public:
  Background(const std::vector<std::string>& argv, const std::vector<EnvVar>& env, const std::string& dir)
      : out_(dir + "/child.out"), err_(dir + "/child.err") {
    std::vector<std::string> envs;
    for (char** e = environ; e && *e; ++e) {
      const std::string kv = *e;
      const std::string name = kv.substr(0, kv.find('='));
      if (name == "LD_PRELOAD" || name == "DISPLAY") continue;
      bool replaced_here = false;
      for (const auto& c : env) replaced_here |= c.name == name;
      if (!replaced_here) envs.push_back(kv);
    }
    for (const auto& c : env)
      if (c.value) envs.push_back(c.name + "=" + *c.value);
    std::vector<std::string> args = argv;
    std::vector<char*> a, e;
    for (auto& s : args) a.push_back(s.data());
    a.push_back(nullptr);
    for (auto& s : envs) e.push_back(s.data());
    e.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      std::FILE* in = std::freopen("/dev/null", "r", stdin);
      std::FILE* o = std::freopen(out_.c_str(), "w", stdout);
      std::FILE* r = std::freopen(err_.c_str(), "w", stderr);
      (void)in, (void)o, (void)r;
      ::execve(a[0], a.data(), e.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);
  }
  ~Background() {
    if (pid_ > 0 && !reaped_) {
      ::kill(-pid_, SIGKILL);
      int st;
      ::waitpid(pid_, &st, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  std::string out() const { return readText(out_); }
  std::string err() const { return readText(err_); }
  std::string both() const { return "--- stdout\n" + out() + "--- stderr\n" + err(); }
  bool alive() {
    if (reaped_) return false;
    int st;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      status_ = st;
      return false;
    }
    return true;
  }
  // Sends sig to the child itself and waits for its end; the wait status,
  // or -1 when it did not end in time (then the group is killed).
  int stop(int sig, double timeout_s = 20.0) {
    if (!alive()) return status_;
    ::kill(pid_, sig);
    if (waitFor([&] { return !alive(); }, timeout_s)) return status_;
    ::kill(-pid_, SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
    reaped_ = true;
    return -1;
  }

 private:
  std::string out_, err_;
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

bool loadPng(const std::string& path, vk::Pixels& px) {
  std::string error;
  return vk::readPng(path, px, error);
}

std::array<int, 3> pixelAt(const vk::Pixels& px, uint32_t x, uint32_t y) {
  const size_t i = (size_t(y) * px.width + x) * 4;
  return {px.rgba[i], px.rgba[i + 1], px.rgba[i + 2]};
}

class ViewE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(tmp_.path().empty());
    ASSERT_TRUE(fileExists(binPath("restyle"))) << binPath("restyle") << " is not built";
    style_dir_ = tmp_.file("style");
    out_dir_ = tmp_.file("out");
    fs::create_directories(style_dir_);
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("restyle view e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }

  // The toon style copied (its file found with `restyle styles --path`), its
  // fragment shader beside it including tint.glsl, an include of our own.
  void copyToon() {
    const ProcResult p = run({binPath("restyle"), "styles", "--path", "toon"}, testEnvironment(), 30);
    ASSERT_TRUE(p.ok()) << p.describe() << "\n" << p.err;
    const std::string toml = p.out.substr(0, p.out.find('\n'));
    toml_ = style_dir_ + "/toon.toml";
    frag_ = style_dir_ + "/toon.frag";
    include_ = style_dir_ + "/tint.glsl";
    fs::copy_file(toml, toml_);
    const std::string shaders = fs::path(toml).parent_path().parent_path() / "shaders";
    std::string frag = readText(shaders + "/toon.frag");
    ASSERT_FALSE(frag.empty());
    frag = replaced(frag, "#include \"mesh.glsl\"\n", "#include \"mesh.glsl\"\n#include \"tint.glsl\"\n");
    frag = replaced(frag, "out_color = vec4(base.rgb * tone, 1.0);", "out_color = vec4(base.rgb * tone * tint(), 1.0);");
    writeText(frag_, frag);
    writeText(include_, "vec3 tint() { return vec3(1.0, 1.0, 1.0); }\n");
  }

  std::string image(int n) const {
    char name[32];
    std::snprintf(name, sizeof name, "view-%04d.png", n);
    return out_dir_ + "/" + name;
  }
  // Waits for image n and its stdout line (printed once the PNG is whole).
  ::testing::AssertionResult awaitImage(Background& view, int n, vk::Pixels& px) {
    const std::string line = " -> " + image(n) + "";
    if (!waitFor([&] { return view.out().find(line) != std::string::npos || !view.alive(); }))
      return ::testing::AssertionFailure() << "no " << image(n) << " line in time\n" << view.both();
    if (view.out().find(line) == std::string::npos)
      return ::testing::AssertionFailure() << "the view ended before " << image(n) << "\n" << view.both();
    if (!loadPng(image(n), px)) return ::testing::AssertionFailure() << image(n) << " does not read";
    return ::testing::AssertionSuccess();
  }
  // Waits for an error report starting with prefix; then checks that it
  // stays the only one, that no image beyond `images` appears and the view
  // is alive.
  ::testing::AssertionResult awaitErrorOnce(Background& view, const std::string& prefix, int images) {
    const size_t before = linesStartingWith(view.err(), prefix);
    if (!waitFor([&] { return linesStartingWith(view.err(), prefix) > before || !view.alive(); }))
      return ::testing::AssertionFailure() << "no '" << prefix << "' report\n" << view.both();
    return quiet(view, images, linesStartingWith(view.err(), prefix) == before + 1 ? "" : "reported more than once: " + prefix);
  }
  // Checks that for a while nothing more is printed, no image beyond
  // `images` appears and the view stays alive.
  ::testing::AssertionResult quiet(Background& view, int images, const std::string& problem = "") {
    const std::string err = view.err(), out = view.out();
    std::this_thread::sleep_for(kQuiet);
    if (!problem.empty()) return ::testing::AssertionFailure() << problem << "\n" << view.both();
    if (!view.alive()) return ::testing::AssertionFailure() << "the view ended\n" << view.both();
    if (view.err() != err || view.out() != out)
      return ::testing::AssertionFailure() << "more was printed\n" << view.both();
    if (fileExists(image(images)))
      return ::testing::AssertionFailure() << image(images) << " was written for a broken style";
    return ::testing::AssertionSuccess();
  }

  TempDir tmp_;
  std::string style_dir_, out_dir_, toml_, frag_, include_;
};

TEST_F(ViewE2E, EditsReloadBrokenEditsReportOnceAndFixesRecover) {
  ASSERT_NO_FATAL_FAILURE(copyToon());
  Background view({binPath("restyle"), "view", scene("demo.rsf"), "--style", toml_, "--out", out_dir_, "--size",
                   "160x120"},
                  testEnvironment(), tmp_.path());
  ASSERT_TRUE(view.started());
  vk::Pixels px0, px1, px2, px3, px4, px5, px6;
  ASSERT_TRUE(awaitImage(view, 0, px0));
  EXPECT_NE(view.out().find("restyle: view toon -> " + image(0)), std::string::npos) << view.out();
  const auto white = pixelAt(px0, 2, 2);
  EXPECT_GE(std::min({white[0], white[1], white[2]}), 250) << "the toon background is white";

  // 1. The style file, replaced by rename: a blue background.
  const std::string toml0 = readText(toml_);
  const std::string toml_blue =
      replaced(toml0, "background = [1.0, 1.0, 1.0, 1.0]", "background = [0.1, 0.2, 0.9, 1.0]");
  replaceByRename(toml_, toml_blue);
  ASSERT_TRUE(awaitImage(view, 1, px1));
  EXPECT_NE(view.out().find("restyle: reloaded toon -> " + image(1)), std::string::npos) << view.out();
  const auto blue = pixelAt(px1, 2, 2);
  EXPECT_GT(blue[2], blue[0] + 60) << "the new background is blue";
  EXPECT_GT(testing::compareImages(px0, px1, 8).differing, 1000u);

  // 2. The fragment shader: the tones inverted.
  const std::string frag0 = readText(frag_);
  const std::string frag1 =
      replaced(frag0, "out_color = vec4(base.rgb * tone * tint(), 1.0);",
               "out_color = vec4(1.0 - base.rgb * tone * tint(), 1.0);");
  writeText(frag_, frag1);
  ASSERT_TRUE(awaitImage(view, 2, px2));
  EXPECT_GT(testing::compareImages(px1, px2, 8).differing, 500u);
  EXPECT_EQ(pixelAt(px2, 2, 2), blue) << "the background stays";

  // 3. The include: a red tint (inverted: less red).
  writeText(include_, "vec3 tint() { return vec3(1.0, 0.2, 0.2); }\n");
  ASSERT_TRUE(awaitImage(view, 3, px3));
  EXPECT_GT(testing::compareImages(px2, px3, 8).differing, 500u);

  // 4. A GLSL error on a known line: reported once, no image, still running;
  // a second edit with the same error adds no report.
  const int bad_line = lineOf(frag1, "out_color = vec4(1.0 - base.rgb");
  ASSERT_GT(bad_line, 0);
  const std::string frag_bad = replaced(frag1, "out_color = vec4(1.0 - base.rgb * tone * tint(), 1.0);",
                                        "out_color = vec4(1.0 - base.rgb * tone * tint(), 1.0) + no_such_thing;");
  writeText(frag_, frag_bad);
  const std::string glsl_prefix = fs::absolute(frag_).string() + ":" + std::to_string(bad_line) + ":";
  EXPECT_TRUE(awaitErrorOnce(view, glsl_prefix, 4));
  writeText(frag_, frag_bad + "// the same error again\n");
  EXPECT_TRUE(quiet(view, 4)) << "the same error again is not reported again";
  // The fix: the look before the break.
  writeText(frag_, frag1);
  ASSERT_TRUE(awaitImage(view, 4, px4));
  EXPECT_EQ(testing::compareImages(px3, px4, 0).differing, 0u) << "the fix draws as before the break";

  // 5. An unknown key in the style file, on its last line.
  const std::string toml_bad = toml_blue + "no_such_key = 1\n";
  writeText(toml_, toml_bad);
  const int key_line = lineOf(toml_bad, "no_such_key");
  EXPECT_TRUE(awaitErrorOnce(view, fs::absolute(toml_).string() + ":" + std::to_string(key_line) + ":", 5));

  // 6. A param out of its range (line_width max 12): another error, reported.
  const std::string toml_range = replaced(toml_blue, "default = 2.5, min = 0.5", "default = 50.0, min = 0.5");
  writeText(toml_, toml_range);
  const int range_line = lineOf(toml_range, "default = 50.0");
  EXPECT_TRUE(awaitErrorOnce(view, fs::absolute(toml_).string() + ":" + std::to_string(range_line) + ":", 5));

  // The fix.
  replaceByRename(toml_, toml_blue);
  ASSERT_TRUE(awaitImage(view, 5, px5));
  EXPECT_EQ(testing::compareImages(px4, px5, 0).differing, 0u);

  // 7. A missing include (moved away), then back.
  const std::string moved = style_dir_ + "/tint.glsl.away";
  fs::rename(include_, moved);
  const int include_line = lineOf(frag1, "#include \"tint.glsl\"");
  EXPECT_TRUE(awaitErrorOnce(view, fs::absolute(frag_).string() + ":" + std::to_string(include_line) + ":", 6));
  fs::rename(moved, include_);
  ASSERT_TRUE(awaitImage(view, 6, px6));
  EXPECT_EQ(testing::compareImages(px5, px6, 0).differing, 0u);

  const int st = view.stop(SIGINT);
  ASSERT_NE(st, -1) << "SIGINT did not end the view\n" << view.both();
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "status " << st << "\n" << view.both();
}

TEST_F(ViewE2E, ExitAfterAndNoDisplay) {
  // No --out and no DISPLAY (the children never inherit it): a reason, exit 2.
  const ProcResult no_out = run({binPath("restyle"), "view", scene("demo.rsf"), "--style", "toon"}, testEnvironment(), 30);
  EXPECT_EQ(no_out.exit_code, 2) << no_out.describe();
  EXPECT_NE(no_out.err.find("--out DIR"), std::string::npos) << no_out.err;

  const ProcResult once = run({binPath("restyle"), "view", scene("gears.rsf"), "--style", "toon", "--out", out_dir_,
                               "--exit-after", "1", "--size", "96x96"},
                              testEnvironment(), 60);
  EXPECT_TRUE(once.ok()) << once.describe() << "\n" << once.err;
  EXPECT_TRUE(fileExists(image(0)));
  EXPECT_FALSE(fileExists(image(1)));

  const ProcResult missing = run({binPath("restyle"), "view", scene("demo.rsf"), "--style", tmp_.file("nope.toml"),
                                  "--out", out_dir_},
                                 testEnvironment(), 30);
  EXPECT_EQ(missing.exit_code, 2) << missing.describe();
}

TEST_F(ViewE2E, OrbitTurnsTheCameraPerImage) {
  ASSERT_NO_FATAL_FAILURE(copyToon());
  Background view({binPath("restyle"), "view", scene("demo.rsf"), "--style", toml_, "--out", out_dir_, "--size",
                   "160x120", "--orbit", "30", "--exit-after", "2"},
                  testEnvironment(), tmp_.path());
  vk::Pixels a, b;
  ASSERT_TRUE(awaitImage(view, 0, a));
  writeText(include_, "vec3 tint() { return vec3(1.0); } // a comment: same SPIR-V, a new image\n");
  ASSERT_TRUE(awaitImage(view, 1, b));
  EXPECT_GT(testing::compareImages(a, b, 8).differing, 1000u) << "the camera moved";
  ASSERT_TRUE(waitFor([&] { return !view.alive(); })) << "--exit-after 2 did not end it";
}

// ================================================================ the window form under Xvfb

class ViewWindowE2E : public ViewE2E {
 protected:
  static void SetUpTestSuite() { x_.start(); }
  static void TearDownTestSuite() { x_.stop(); }
  void SetUp() override {
    ViewE2E::SetUp();
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
    dpy_ = XOpenDisplay(x_.display().c_str());
    ASSERT_NE(dpy_, nullptr) << "cannot open " << x_.display();
  }
  void TearDown() override {
    if (dpy_) XCloseDisplay(dpy_);
    ViewE2E::TearDown();
  }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    return e;
  }
  // The screen's top-left w x h pixels (where the unmanaged window sits).
  vk::Pixels screen(uint32_t w, uint32_t h) {
    vk::Pixels px;
    XImage* img = XGetImage(dpy_, DefaultRootWindow(dpy_), 0, 0, w, h, AllPlanes, ZPixmap);
    if (!img) return px;
    px.width = w;
    px.height = h;
    px.rgba.resize(size_t(w) * h * 4);
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const unsigned long v = XGetPixel(img, int(x), int(y));
        uint8_t* p = &px.rgba[(size_t(y) * w + x) * 4];
        p[0] = uint8_t(v >> 16), p[1] = uint8_t(v >> 8), p[2] = uint8_t(v), p[3] = 255;
      }
    XDestroyImage(img);
    return px;
  }
  // The rows from `from` down of both images.
  static vk::Pixels rowsFrom(const vk::Pixels& p, uint32_t from) {
    vk::Pixels out;
    out.width = p.width;
    out.height = p.height > from ? p.height - from : 0;
    out.rgba.assign(p.rgba.begin() + long(size_t(from) * p.width * 4), p.rgba.end());
    return out;
  }
  // Waits until the screen shows want (rows from `from`), at most a few
  // pixels off by a little.
  ::testing::AssertionResult awaitScreen(Background& view, const vk::Pixels& want, uint32_t from = 0) {
    testing::ImageDifference d;
    const bool ok = waitFor([&] {
      d = testing::compareImages(rowsFrom(screen(want.width, want.height), from), rowsFrom(want, from), 2);
      return (d.same_size && d.differing <= want.width * want.height / 1000) || !view.alive();
    });
    if (ok && view.alive()) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "the window does not show the image: " << d.differing
                                         << " pixels differ\n" << view.both();
  }
  ::testing::AssertionResult renderRef(const std::string& png, vk::Pixels& px) {
    const ProcResult r = run({binPath("restyle"), "render", scene("demo.rsf"), "--style", toml_, "--size", "320x240",
                              "-o", png},
                             testEnvironment(), 60);
    if (!r.ok()) return ::testing::AssertionFailure() << "restyle render: " << r.describe() << "\n" << r.err;
    if (!loadPng(png, px)) return ::testing::AssertionFailure() << png << " does not read";
    return ::testing::AssertionSuccess();
  }

  Display* dpy_ = nullptr;
  static SuiteXvfb x_;
};
SuiteXvfb ViewWindowE2E::x_;

TEST_F(ViewWindowE2E, ShowsEditsBannersErrorsTurnsOnDragAndEndsOnQ) {
  ASSERT_NO_FATAL_FAILURE(copyToon());
  vk::Pixels ref, ref_blue;
  ASSERT_TRUE(renderRef(tmp_.file("ref.png"), ref));
  Background view({binPath("restyle"), "view", scene("demo.rsf"), "--style", toml_, "--size", "320x240"}, env(),
                  tmp_.path());
  ASSERT_TRUE(view.started());
  ASSERT_TRUE(awaitScreen(view, ref));
  EXPECT_NE(view.out().find("restyle: view toon in a window 320x240"), std::string::npos) << view.out();

  // An edit.
  const std::string toml0 = readText(toml_);
  const std::string toml_blue =
      replaced(toml0, "background = [1.0, 1.0, 1.0, 1.0]", "background = [0.1, 0.2, 0.9, 1.0]");
  replaceByRename(toml_, toml_blue);
  ASSERT_TRUE(renderRef(tmp_.file("ref-blue.png"), ref_blue));
  ASSERT_TRUE(awaitScreen(view, ref_blue));

  // A broken edit: the error once, a red banner over the last good image.
  writeText(toml_, toml_blue + "no_such_key = 1\n");
  const std::string prefix = fs::absolute(toml_).string() + ":" + std::to_string(lineOf(toml_blue + "no_such_key", "no_such_key")) + ":";
  ASSERT_TRUE(waitFor([&] { return linesStartingWith(view.err(), prefix) == 1 || !view.alive(); })) << view.both();
  EXPECT_TRUE(waitFor([&] {
    const auto p = pixelAt(screen(320, 240), 300, 2);
    return p[0] > 150 && p[1] < 60 && p[2] < 60;
  })) << "no red banner";
  EXPECT_TRUE(awaitScreen(view, ref_blue, 40)) << "below the banner: the last good image";

  // The fix takes the banner away.
  writeText(toml_, toml_blue);
  ASSERT_TRUE(awaitScreen(view, ref_blue));
  EXPECT_EQ(linesStartingWith(view.err(), prefix), 1u) << view.both();

  // A drag turns the camera.
  XTestFakeMotionEvent(dpy_, -1, 100, 120, 0);
  XTestFakeButtonEvent(dpy_, 1, True, 0);
  for (int x = 110; x <= 220; x += 10) XTestFakeMotionEvent(dpy_, -1, x, 120, 10);
  XTestFakeButtonEvent(dpy_, 1, False, 0);
  XFlush(dpy_);
  EXPECT_TRUE(waitFor([&] { return testing::compareImages(screen(320, 240), ref_blue, 8).differing > 2000; }))
      << "the drag did not turn the view";

  // q ends it.
  const KeyCode q = XKeysymToKeycode(dpy_, XK_q);
  XTestFakeKeyEvent(dpy_, q, True, 0);
  XTestFakeKeyEvent(dpy_, q, False, 0);
  XFlush(dpy_);
  ASSERT_TRUE(waitFor([&] { return !view.alive(); })) << "q did not end the view\n" << view.both();
  const int st = view.stop(SIGKILL);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "status " << st << "\n" << view.both();
}

// ================================================================ restyle run --watch

std::string lastCompleteLine(const std::string& text) {
  const size_t end = text.rfind('\n');
  if (end == std::string::npos) return "";
  const size_t start = text.rfind('\n', end - 1);
  return text.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1));
}

TEST_F(ViewE2E, RunWatchSwapsTheEditedStyleWhileFramesComeAndKeepsGoingOnABrokenEdit) {
  ASSERT_TRUE(fileExists(binPath("restyle-demo"))) << "restyle-demo is not built";
  ASSERT_NO_FATAL_FAILURE(copyToon());
  const std::string stats = out_dir_ + "/s.jsonl";
  Background live({binPath("restyle"), "run", "--present", "headless", "--watch", "--style", toml_, "--out", out_dir_,
                   "--stats", stats, "--", binPath("restyle-demo"), "--size", "96x72", "--frames", "100000", "--out",
                   tmp_.file("demo.png")},
                  testEnvironment(), tmp_.path());
  ASSERT_TRUE(live.started());
  // The background of the latest image, and how many images there are.
  auto latest = [&](std::array<int, 3>& colour, size_t& images) {
    const std::string s = readText(stats);
    images = size_t(std::count(s.begin(), s.end(), '\n'));
    const std::string line = lastCompleteLine(s);
    const size_t at = line.find("\"image\":\"");
    if (at == std::string::npos) return false;
    const std::string name = line.substr(at + 9, line.find('"', at + 9) - at - 9);
    vk::Pixels px;
    if (!loadPng(out_dir_ + "/" + name, px)) return false;
    colour = pixelAt(px, 1, 1);
    return true;
  };
  std::array<int, 3> c{};
  size_t n = 0;
  auto bluish = [](const std::array<int, 3>& v) { return v[2] > v[0] + 60 && v[2] > v[1] + 30; };
  auto greenish = [](const std::array<int, 3>& v) { return v[1] > v[0] + 60 && v[1] > v[2] + 60; };
  ASSERT_TRUE(waitFor([&] { return (latest(c, n) && n >= 3) || !live.alive(); })) << live.both();
  ASSERT_TRUE(live.alive()) << live.both();
  EXPECT_GE(std::min({c[0], c[1], c[2]}), 250) << "white first";

  const std::string toml0 = readText(toml_);
  const std::string toml_blue =
      replaced(toml0, "background = [1.0, 1.0, 1.0, 1.0]", "background = [0.1, 0.2, 0.9, 1.0]");
  replaceByRename(toml_, toml_blue);
  EXPECT_TRUE(waitFor([&] { return (latest(c, n) && bluish(c)) || !live.alive(); }) && live.alive())
      << "the edit did not show: " << c[0] << "," << c[1] << "," << c[2] << "\n" << live.both();

  // Broken: logged once, frames keep coming, still blue.
  const std::string toml_bad = toml_blue + "no_such_key = 1\n";
  writeText(toml_, toml_bad);
  const std::string prefix = fs::absolute(toml_).string() + ":" + std::to_string(lineOf(toml_bad, "no_such_key")) + ":";
  ASSERT_TRUE(waitFor([&] { return live.err().find(prefix) != std::string::npos || !live.alive(); })) << live.both();
  size_t at_break = 0;
  latest(c, at_break);
  EXPECT_TRUE(waitFor([&] { return (latest(c, n) && n >= at_break + 10) || !live.alive(); }))
      << "frames stopped after the broken edit\n" << live.both();
  EXPECT_TRUE(live.alive()) << live.both();
  EXPECT_TRUE(bluish(c)) << c[0] << "," << c[1] << "," << c[2];
  EXPECT_EQ(countOf(live.err(), prefix), 1u) << live.both();

  // Fixed, and green.
  replaceByRename(toml_, replaced(toml0, "background = [1.0, 1.0, 1.0, 1.0]", "background = [0.1, 0.8, 0.1, 1.0]"));
  EXPECT_TRUE(waitFor([&] { return (latest(c, n) && greenish(c)) || !live.alive(); }) && live.alive())
      << "the fix did not show: " << c[0] << "," << c[1] << "," << c[2] << "\n" << live.both();
  EXPECT_NE(live.stop(SIGTERM), -1) << "restyle run did not end on SIGTERM\n" << live.both();
}

}  // namespace
}  // namespace restyle::e2e
