// The restyle command: run a GL program under the layer, capture its frames,
// inspect captures.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/ctl.h"
#include "cli/export.h"
#include "cli/render.h"
#include "scene/frame.h"
#include "scene/info.h"
#include "cli/sheet.h"
#include "cli/view.h"
#include "scene/rsf.h"
#include "vk/restyler.h"
#include "styles/style.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using restyle::scene::Stream;

constexpr const char* kVersion = "0.1.0";

constexpr const char* kEnvironmentHelp = R"(
The layer (librestyle.so) can also be preloaded by hand; it reads:
  RESTYLE_CAPTURE=FILE.rsf   write the captured frames to FILE.rsf
  RESTYLE_CAPTURE_IMAGE=1    each captured frame also stores the program's own pixels,
                             read at the frame's end (capture --with-image)
  RESTYLE_FRAMES=N           capture N frames, then stop recording (0: until exit)
  RESTYLE_SKIP=K             skip the first K frames
  RESTYLE_FINISH=auto|always|never
                             does glFinish end a frame (auto: single-buffered and
                             OSMesa contexts)
  RESTYLE_MAX_VERTICES=N     frames with more vertices are not recorded (32000000)
  RESTYLE_MAX_TEXTURE_MB=N   memory the mirrored textures may hold (512); over it a texture is drawn untextured
  RESTYLE_FOV=DEGREES        draws captured after a GLSL vertex shader whose projection is
                             not among the program's uniforms: the vertical field of view
                             their eye space assumes (60; screen positions are exact anyway)
  RESTYLE_RECORD=1           build every frame's Stream even without a capture
  RESTYLE_PRESENT=passthrough|headless|inplace|overlay
                             headless: draw each frame in RESTYLE_STYLE with Vulkan
                             into RESTYLE_OUT/frame-NNNNN.png (what run --present
                             headless sets); RESTYLE_FRAMES then counts images;
                             inplace: write the styled frame into the program's own
                             back buffer before its swap (OSMesa and single-buffered:
                             its buffer, before glFinish), GL state left as it was;
                             compatibility, core-profile and OpenGL ES contexts. The RESTYLE_STYLE,
                             _SIZE, _MSAA, _EVERY, _DEVICE, _STATS settings apply to it too;
                             overlay: a borderless window of its own over each program
                             window (GLX, or EGL on X11), following its moves and resizes, never taking
                             focus or clicks; keys F9/F10 next/previous style, F11 restyle
                             on/off, F12 capture the next frame to $XDG_RUNTIME_DIR (or
                             the working directory)/restyle-capture-N.rsf (or .glb,
                             .gltf, .ply, .obj: RESTYLE_F12_FORMAT). Without such
                             a window it logs why and passes the program through
  RESTYLE_STYLE=FILE         the style file, for every mode but passthrough (default passthrough)
  RESTYLE_OUT=DIR            headless: where the images go (restyle-out)
  RESTYLE_STATS=FILE         one JSON line of statistics per image drawn
  RESTYLE_SIZE=WxH           image size (default: the program's window)
  RESTYLE_MSAA=1|4           samples per pixel
  RESTYLE_EVERY=K            draw every K-th frame
  RESTYLE_DEVICE=NAME|INDEX  the Vulkan device (default lavapipe)
  RESTYLE_VALIDATE=1         Vulkan validation layers on
  RESTYLE_FAULT=device|pipeline|render|slow|refuse-draws
                             (tests) make that step fail: the presenter logs one line
                             and the program's own image is passed through; slow:
                             each styled frame takes 100 ms longer; refuse-draws: no
                             draw is captured (each frame is empty, as one of a
                             program drawn with GLSL programs today)
  RESTYLE_F12_FORMAT=rsf|glb|gltf|ply|obj
                             overlay: what F12 writes, a capture or a mesh (run --f12-format)
  RESTYLE_SKIP_APP_DRAWS=1   overlay, inplace: the program's own draws of what restyle
                             redraws into its window are not rasterized (run
                             --skip-app-draws)
  RESTYLE_WATCH=1            reload the style when its file, shaders or
                             includes change (run --watch); a broken edit logs its
                             file:line: message once and the last good style stays
  RESTYLE_FOLLOW_CHILDREN=1  programs it execs get the layer too, with the same
                             settings (run --follow-children), each with its own
                             control socket and output names with .PID; without it
                             they run without the layer (it takes itself out of
                             LD_PRELOAD and removes the RESTYLE_* variables)
  RESTYLE_SHADER_DIR=DIR, RESTYLE_STYLE_DIR=DIR
                             where built-in shaders and styles are found
  RESTYLE_LOG=FILE           write the layer's messages to FILE, not stderr
  RESTYLE_DISABLE=1          load but do nothing except forward calls
  RESTYLE_NOTIFY_FD=N        (set by restyle capture) told when the capture is written
A frame ends at glXSwapBuffers or eglSwapBuffers, and where the program reads
the finished image (glReadPixels, glCopyPixels, glCopyTex[Sub]Image*) or, for
single-buffered and OSMesa contexts, at glFinish.
)";

fs::path selfDir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}

std::string layerPath() {
  if (const char* p = std::getenv("RESTYLE_LAYER"); p && *p) return p;
  return (selfDir().parent_path() / "lib" / "librestyle.so").string();
}

int fail(const std::string& message, int code = 2) {
  std::fprintf(stderr, "restyle: %s\n", message.c_str());
  return code;
}

volatile sig_atomic_t g_child_group = 0;

void forwardSignal(int sig) {
  if (g_child_group > 0) ::kill(-g_child_group, sig);
}

struct Launch {
  std::vector<std::string> argv;
  std::vector<std::pair<std::string, std::string>> env;  // set for the program only
  int keep_fd = -1;                                       // inherited by the program
};

// Starts the program in its own process group with the layer preloaded into
// it alone (never into restyle itself), as `env LD_PRELOAD=... PROGRAM` would.
pid_t launch(const Launch& l, std::string& error) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    bool replaced = false;
    for (const auto& [k, v] : l.env)
      if (std::strncmp(*e, k.c_str(), k.size()) == 0 && (*e)[k.size()] == '=') replaced = true;
    if (!replaced) env_strings.emplace_back(*e);
  }
  for (const auto& [k, v] : l.env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp, argv;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = l.argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);

  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) { error = std::strerror(errno); return -1; }
  const pid_t pid = ::fork();
  if (pid < 0) { error = std::strerror(errno); return -1; }
  if (pid == 0) {
    ::setpgid(0, 0);
    if (l.keep_fd >= 0) ::fcntl(l.keep_fd, F_SETFD, 0);
    ::execvpe(argv[0], argv.data(), envp.data());
    const int e = errno;
    const ssize_t ignored = ::write(err_pipe[1], &e, sizeof e);
    (void)ignored;
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  ::close(err_pipe[1]);
  int child_errno = 0;
  const ssize_t n = ::read(err_pipe[0], &child_errno, sizeof child_errno);
  ::close(err_pipe[0]);
  if (n == sizeof child_errno) {
    int status;
    ::waitpid(pid, &status, 0);
    error = l.argv[0] + ": " + std::strerror(child_errno);
    return -1;
  }
  g_child_group = pid;
  struct sigaction sa {};
  sa.sa_handler = forwardSignal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGHUP, &sa, nullptr);
  return pid;
}

int exitCodeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

// Ends the program: SIGTERM to its process group, SIGKILL after the grace period.
int terminate(pid_t pid, double grace_s) {
  ::kill(-pid, SIGTERM);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    ::usleep(10000);
  }
  ::kill(-pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return status;
}

std::vector<std::pair<std::string, std::string>> preloadEnv(const std::string& layer) {
  std::string preload = layer;
#ifdef RESTYLE_ASAN_RUNTIME
  // A sanitizer build of the layer needs the ASan runtime loaded before it.
  preload = std::string(RESTYLE_ASAN_RUNTIME) + ":" + preload;
#endif
  if (const char* old = std::getenv("LD_PRELOAD"); old && *old) preload += std::string(":") + old;
  return {{"LD_PRELOAD", preload}};
}

// --- info ---------------------------------------------------------------

struct InfoOptions {
  bool json = false;
  restyle::scene::BuildOptions build;
};

int runInfo(const std::string& path, const InfoOptions& o) {
  using namespace restyle::scene;
  std::vector<Stream> frames;
  std::vector<FrameExtras> extras;
  std::string error;
  if (!loadCapture(path, frames, error, &extras)) return fail(error);
  // Frames are built in order with one cache, as a live program's would be.
  FrameCache cache;
  std::vector<Frame> built(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) buildFrame(frames[i], o.build, built[i], &cache);
  if (o.json) {
    nlohmann::json out = {{"file", path}, {"version", kRsfVersion}, {"frames", nlohmann::json::array()}};
    for (size_t i = 0; i < frames.size(); ++i) {
      nlohmann::json f = restyle::scene::frameJson(frames[i], built[i]);
      const FrameImage& im = extras[i].image;
      f["program_image"] = im.empty() ? nlohmann::json() : nlohmann::json{{"width", im.width}, {"height", im.height}};
      out["frames"].push_back(std::move(f));
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  auto count = [](const Frame& f, uint32_t need, uint64_t v) {
    return (f.computed & need) ? std::to_string(v) : std::string("-");
  };
  std::printf("%s: %zu frame%s\n", path.c_str(), frames.size(), frames.size() == 1 ? "" : "s");
  for (size_t i = 0; i < frames.size(); ++i) {
    const Stream& s = frames[i];
    const Frame& f = built[i];
    const auto st = statsOf(s);
    std::printf("frame %llu (context %u, ended by %s)\n", static_cast<unsigned long long>(s.frame), s.context,
                frameEndName(s.end));
    std::printf("  stream      %llu batches, %llu vertices: %llu points, %llu lines, %llu triangles\n",
                static_cast<unsigned long long>(st.batches), static_cast<unsigned long long>(st.vertices),
                static_cast<unsigned long long>(st.primitives[0]), static_cast<unsigned long long>(st.primitives[1]),
                static_cast<unsigned long long>(st.primitives[2]));
    std::printf("  sources    ");
    for (uint32_t k = 0; k < kSourceKindCount; ++k)
      std::printf(" %s %llu", sourceKindName(SourceKind(k)), static_cast<unsigned long long>(st.batches_by_source[k]));
    std::printf(" (batches)\n");
    std::printf("  matrices    %llu distinct transforms, %llu distinct modelviews; %llu distinct states\n",
                static_cast<unsigned long long>(st.distinct_transforms),
                static_cast<unsigned long long>(st.distinct_modelviews),
                static_cast<unsigned long long>(st.distinct_states));
    std::printf("  scene       %zu locations, %zu vertices, %zu triangles (%llu degenerate), %zu lines, %zu points\n",
                f.locations.size(), f.vertices.size(), f.triangles.size(), static_cast<unsigned long long>(f.degenerate),
                f.segments.size(), f.points.size());
    std::printf("  edges       %s (boundary %s, non-manifold %s), silhouettes %s, creases %s\n",
                count(f, kNeedEdges, f.edges.size()).c_str(), count(f, kNeedEdges, f.boundary).c_str(),
                count(f, kNeedEdges, f.nonmanifold).c_str(), count(f, kNeedSilhouettes, f.silhouettes).c_str(),
                count(f, kNeedCreases, f.creases).c_str());
    std::printf("  objects     %zu (%llu from the cache)\n", f.objects.size(),
                static_cast<unsigned long long>(f.cache_hits));
    std::array<uint64_t, kEyeSpaceCount> eye{};
    for (const Batch& b : s.batches) eye[uint32_t(b.eye_space)]++;
    if (eye[0] != s.batches.size()) {
      std::printf("  eye space  ");
      for (uint32_t e = 0; e < kEyeSpaceCount; ++e)
        if (eye[e]) std::printf(" %s %llu", eyeSpaceName(EyeSpace(e)), static_cast<unsigned long long>(eye[e]));
      std::printf(" (batches)\n");
    }
    if (!s.textures.empty()) {
      uint64_t bytes = 0;
      for (const ProgramTexture& t : s.textures) bytes += t.rgba ? t.rgba->size() : 0;
      std::printf("  textures    %zu (%llu KiB):", s.textures.size(), static_cast<unsigned long long>((bytes + 1023) / 1024));
      for (const ProgramTexture& t : s.textures)
        std::printf(" %u %ux%u %s", t.name, t.width, t.height, textureFormatName(t.base_format).c_str());
      std::printf("\n");
    }
    if (s.not_captured.total())
      std::printf("  not captured %s (%llu vertices)\n", describeNotCaptured(s.not_captured).c_str(),
                  static_cast<unsigned long long>(s.not_captured.vertices));
    if (const std::string why = emptyReason(s); !why.empty()) std::printf("  empty       %s\n", why.c_str());
    if (const FrameImage& im = extras[i].image; !im.empty())
      std::printf("  image       %ux%u, the program's own (render --compare)\n", im.width, im.height);
  }
  return 0;
}

// --- capture and run ----------------------------------------------------

struct CaptureOptions {
  std::string out;
  uint64_t frames = 0, skip = 0;
  bool keep_running = false;
  bool with_image = false;
  double grace = 2.0;
};

// Starts the program with the notification pipe and waits for it: when
// the layer says "done" (its frame count is reached) the program is ended
// unless keep_running. ended_by_us tells which happened.
int supervise(Launch& l, bool keep_running, double grace, bool& ended_by_us) {
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return fail(std::strerror(errno));
  l.env.push_back({"RESTYLE_NOTIFY_FD", std::to_string(pipe_fds[1])});
  l.keep_fd = pipe_fds[1];
  std::string error;
  const pid_t pid = launch(l, error);
  ::close(pipe_fds[1]);
  if (pid < 0) {
    ::close(pipe_fds[0]);
    return fail(error, 127);
  }
  int status = 0;
  bool done = false;
  std::string said;
  ended_by_us = false;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) break;
    struct pollfd p = {pipe_fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, 50);
    if (r > 0 && (p.revents & POLLIN)) {
      char buf[64];
      const ssize_t n = ::read(pipe_fds[0], buf, sizeof buf);
      if (n > 0) said.append(buf, size_t(n));
      if (said.find("done") != std::string::npos) done = true;
    }
    if (done && !keep_running) {
      status = terminate(pid, grace);
      ended_by_us = true;
      break;
    }
  }
  ::close(pipe_fds[0]);
  return exitCodeOf(status);
}

int runCapture(const CaptureOptions& o, const std::vector<std::string>& program) {
  if (program.empty()) return fail("capture: no program given (restyle capture -o FILE.rsf -- PROGRAM ARGS...)");
  const std::string layer = layerPath();
  if (!fs::exists(layer)) return fail("the layer is missing: " + layer + " (set RESTYLE_LAYER)");
  std::error_code ec;
  fs::path out = fs::absolute(o.out, ec);
  fs::remove(out, ec);
  Launch l;
  l.argv = program;
  l.env = preloadEnv(layer);
  l.env.push_back({"RESTYLE_CAPTURE", out.string()});
  l.env.push_back({"RESTYLE_FRAMES", std::to_string(o.frames)});
  l.env.push_back({"RESTYLE_SKIP", std::to_string(o.skip)});
  if (o.with_image) l.env.push_back({"RESTYLE_CAPTURE_IMAGE", "1"});
  bool ended_by_us = false;
  const int rc = supervise(l, o.keep_running, o.grace, ended_by_us);
  if (rc == 127) return rc;

  std::vector<Stream> frames;
  std::string error;
  if (!restyle::scene::loadCapture(out.string(), frames, error))
    return fail("no capture was written (" + error + ")", ended_by_us ? 1 : std::max(1, rc));
  std::fprintf(stderr, "restyle: captured %zu frame%s to %s\n", frames.size(), frames.size() == 1 ? "" : "s",
               out.c_str());
  if (ended_by_us) return 0;
  if (o.frames && frames.size() < o.frames)
    std::fprintf(stderr, "restyle: the program ended after %zu of %llu frames\n", frames.size(),
                 static_cast<unsigned long long>(o.frames));
  return rc;
}

struct RunOptions {
  // overlay where there is a display (DISPLAY set), else passthrough
  std::string present = std::getenv("DISPLAY") && *std::getenv("DISPLAY") ? "overlay" : "passthrough";
  bool record = false;
  std::string style = "passthrough", out = "restyle-out", stats, size, device;
  uint64_t frames = 0, every = 1, skip = 0;
  uint32_t msaa = 1;
  bool validate = false;
  bool watch = false;
  bool skip_app_draws = false;
  bool follow_children = false;
  std::string f12_format = "rsf";
  double grace = 2.0;
};

int runProgram(const RunOptions& o, const std::vector<std::string>& program) {
  if (program.empty()) return fail("run: no program given (restyle run -- PROGRAM ARGS...)");
  if (o.present != "passthrough" && o.present != "headless" && o.present != "inplace" && o.present != "overlay")
    return fail("--present " + o.present + ": this build has passthrough, headless, inplace and overlay");
  const std::string layer = layerPath();
  if (!fs::exists(layer)) return fail("the layer is missing: " + layer + " (set RESTYLE_LAYER)");
  Launch l;
  l.argv = program;
  l.env = preloadEnv(layer);
  l.env.push_back({"RESTYLE_PRESENT", o.present});
  if (o.record) l.env.push_back({"RESTYLE_RECORD", "1"});
  if (o.follow_children) l.env.push_back({"RESTYLE_FOLLOW_CHILDREN", "1"});
  if (o.present == "headless" || o.present == "inplace" || o.present == "overlay") {  // inplace: the same settings, no images written
    const std::string style = restyle::styles::resolveStylePath(o.style);
    if (style.empty()) return fail("--style " + o.style + ": no such built-in style or file (restyle styles)");
    uint32_t w = 0, h = 0;
    if (!o.size.empty() && !restyle::vk::parseImageSize(o.size, w, h)) return fail("--size " + o.size + ": expected WxH");
    std::error_code ec;
    l.env.push_back({"RESTYLE_STYLE", fs::absolute(style, ec).string()});
    l.env.push_back({"RESTYLE_OUT", fs::absolute(o.out, ec).string()});
    if (!o.stats.empty()) l.env.push_back({"RESTYLE_STATS", fs::absolute(o.stats, ec).string()});
    if (!o.size.empty()) l.env.push_back({"RESTYLE_SIZE", o.size});
    if (!o.device.empty()) l.env.push_back({"RESTYLE_DEVICE", o.device});
    l.env.push_back({"RESTYLE_MSAA", std::to_string(o.msaa)});
    l.env.push_back({"RESTYLE_EVERY", std::to_string(o.every)});
    l.env.push_back({"RESTYLE_FRAMES", std::to_string(o.frames)});
    l.env.push_back({"RESTYLE_SKIP", std::to_string(o.skip)});
    if (o.validate) l.env.push_back({"RESTYLE_VALIDATE", "1"});
    if (o.watch) l.env.push_back({"RESTYLE_WATCH", "1"});
    if (o.skip_app_draws) l.env.push_back({"RESTYLE_SKIP_APP_DRAWS", "1"});
    l.env.push_back({"RESTYLE_F12_FORMAT", o.f12_format});
  }
  bool ended_by_us = false;
  const int rc = supervise(l, false, o.grace, ended_by_us);
  return ended_by_us ? 0 : rc;
}

int runDemo(const std::string& out_dir, const std::string& size, uint64_t frames, bool validate) {
  const fs::path demo = selfDir() / "restyle-demo";
  if (!fs::exists(demo)) return fail("the demo program is missing: " + demo.string());
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const fs::path dir(out_dir);
  const std::string rsf = (dir / "demo.rsf").string();
  CaptureOptions o;
  o.out = rsf;
  o.frames = 1;
  o.skip = frames > 0 ? frames - 1 : 0;
  o.keep_running = true;
  const int rc = runCapture(o, {demo.string(), "--size", size, "--frames", std::to_string(frames), "--out",
                                (dir / "demo.png").string()});
  if (rc != 0) return rc;
  std::fprintf(stderr, "restyle: the demo's own image: %s\n", (dir / "demo.png").c_str());
  const int info_rc = runInfo(rsf, InfoOptions{});
  if (info_rc != 0) return info_rc;

  // Every built-in style on the captured frame, and a contact sheet.
  std::vector<Stream> captured;
  std::string error;
  if (!restyle::scene::loadCapture(rsf, captured, error) || captured.empty()) return fail(error);
  restyle::vk::RestylerOptions ro;
  ro.device.validate = validate;
  auto restyler = restyle::vk::Restyler::create(ro);
  if (!restyler) return fail("Vulkan: " + restyler.error().str(), 1);
  std::vector<std::pair<std::string, restyle::vk::Pixels>> tiles;
  restyle::vk::Pixels own;
  if (restyle::vk::readPng((dir / "demo.png").string(), own, error)) tiles.push_back({"the program (OSMesa)", own});
  int failures = 0;
  for (const auto& name : restyle::styles::builtinStyleNames()) {
    restyle::vk::Pixels px;
    restyle::vk::FrameTimes times;
    if (!(*restyler)->setStyle(name, error)) {
      std::fprintf(stderr, "restyle: style %s: %s\n", name.c_str(), error.c_str());
      ++failures;
      continue;
    }
    auto st = (*restyler)->render(captured.back(), restyle::vk::RenderSettings{}, px, &times);
    const std::string png = (dir / (name + ".png")).string();
    if (!st || !restyle::vk::writePng(png, px, error)) {
      std::fprintf(stderr, "restyle: style %s: %s\n", name.c_str(), st ? error.c_str() : st.error().str().c_str());
      ++failures;
      continue;
    }
    std::fprintf(stderr, "restyle: %-20s %s (build %.1f ms, draw %.1f ms)\n", name.c_str(), png.c_str(), times.build_ms,
                 times.render.draw_ms);
    tiles.push_back({name, std::move(px)});
  }
  const std::string sheet = (dir / "contact-sheet.png").string();
  if (!restyle::cli::writeContactSheet(tiles, 4, 320, sheet, error)) return fail(error, 1);
  std::fprintf(stderr, "restyle: contact sheet of %zu images: %s\n", tiles.size(), sheet.c_str());
  if (validate && (*restyler)->context().validationMessages())
    return fail(std::to_string((*restyler)->context().validationMessages()) + " Vulkan validation messages", 3);
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"restyle: change the visual style of OpenGL programs without touching their code"};
  app.footer(kEnvironmentHelp);
  app.set_version_flag("--version", std::string("restyle ") + kVersion);
  app.require_subcommand(1);

  std::vector<std::string> program;

  auto* run = app.add_subcommand("run", "Run a GL program under the layer, restyled (or passed through unchanged)");
  RunOptions rn;
  run->add_option("--present", rn.present,
                  "passthrough (the program unchanged), headless (each frame styled into DIR/frame-NNNNN.png), "
                  "inplace (each frame styled into the program's own window or OSMesa buffer) or overlay (a "
                  "window kept over the program's showing the styled frame; F9/F10 next/previous style, F11 "
                  "on/off, F12 capture; the default when DISPLAY is set)")
      ->check(CLI::IsMember({"passthrough", "headless", "inplace", "overlay"}));
  run->add_option("--style", rn.style, "A built-in style (restyle styles) or a style file (headless, inplace, overlay)");
  run->add_option("--out", rn.out, "headless: the directory for frame-NNNNN.png (default restyle-out)");
  run->add_option("--frames", rn.frames, "Frames to draw styled, then the program is ended (0: until it exits)");
  run->add_option("--every", rn.every, "Draw every K-th frame")->check(CLI::Range(1, 1000000));
  run->add_option("--skip", rn.skip, "Frames to skip first");
  run->add_option("--stats", rn.stats, "One JSON line per frame drawn (the info fields plus render_ms)");
  run->add_option("--size", rn.size, "Image size WxH (default: the program's window)");
  run->add_option("--msaa", rn.msaa, "Samples per pixel, 1 or 4")->check(CLI::IsMember({1, 4}));
  run->add_option("--device", rn.device, "Vulkan device, index or part of its name (default lavapipe)");
  run->add_flag("--validate", rn.validate, "Vulkan validation layers on (messages are logged)");
  run->add_flag("--watch", rn.watch,
                "hot reload: when the style file, its shaders or their includes change, reload it "
                "at the next frame (a broken edit logs file:line: message once; the last good style stays)");
  run->add_flag("--follow-children", rn.follow_children,
                "Programs it execs get the layer too, with the same settings (each its own control socket; "
                "output files and directories get .PID); without it they run without the layer. A fork "
                "without exec always passes its GL through");
  run->add_option("--f12-format", rn.f12_format,
                  "overlay: what F12 writes: rsf (a capture, the default) or a mesh of the frame (glb, gltf, "
                  "ply, obj; restyle export)")
      ->check(CLI::IsMember({"rsf", "glb", "gltf", "ply", "obj"}));
  run->add_flag("--skip-app-draws", rn.skip_app_draws,
                "overlay, inplace: the program's own draws of the geometry restyle redraws are not "
                "rasterized into its window (GL still runs them: state and errors stay its own), after 30 "
                "frames with no read of the window; the first read (glReadPixels, copies, blits, glAccum, "
                "selection) stops it for good. Draws into framebuffer objects, with queries or transform "
                "feedback, and clears are always drawn");
  run->add_flag("--record", rn.record, "Build every frame's Stream (measures the mirror's cost; nothing is written)");
  run->add_option("program", program, "PROGRAM ARGS... (after --)")->required();

  auto* capture = app.add_subcommand("capture", "Run a GL program and save the Streams of chosen frames");
  CaptureOptions co;
  capture->add_option("-o,--output", co.out, "The .rsf file to write")->required();
  capture->add_option("--frames", co.frames, "Frames to capture; then the program is ended (0: until it exits)");
  capture->add_option("--skip", co.skip, "Frames to skip before capturing");
  capture->add_flag("--keep-running", co.keep_running, "Let the program run on after the capture is written");
  capture->add_flag("--with-image", co.with_image,
                    "Each frame also stores the program's own pixels, read at the frame's end (render --compare)");
  capture->add_option("--grace", co.grace, "Seconds between SIGTERM and SIGKILL when ending the program")
      ->check(CLI::Range(0.0, 60.0));
  capture->add_option("program", program, "PROGRAM ARGS... (after --)")->required();

  auto* info = app.add_subcommand("info", "Describe a capture file");
  info->footer(R"(
Each frame's Stream is rebuilt as a scene (welded eye-space locations, edges
with their faces and flags, objects), computing only what --needs asks for;
frames are built in order with one cache, so unchanged geometry is reused.
--json prints one object {"file", "version", "frames": [...]}; each frame
has these fields (stable names; a count that was not computed is null):
  frame, context, end        the frame's number, GL context, what ended it
  clear_color                [r, g, b, a] in [0, 1]: the glClearColor in force
                             at the frame's first glClear of the colour
                             buffer; null when the frame was not cleared (and
                             in format version 1 captures, which lack it)
  batches                    batches in the Stream
  vertices, locations        distinct vertices (location + attributes) and
                             welded locations
  triangles, degenerate      triangles, and those without 3 distinct locations
  dropped                    primitives dropped for NaN/Inf positions
  lines, points              the program's line segments and points
  edges, boundary, nonmanifold
                             edges; with one face; with three or more
  silhouettes, creases       flagged edges (creases: --crease-deg, default 60)
  objects, object_ids        objects (split where the modelview changes) and
                             their ids, stable across frames
  cache_hits                 objects reused from earlier frames
  program_image              {width, height} of the program's own image stored
                             with the frame (capture --with-image), else null
  computed                   the steps computed, times_ms: step -> ms
  stream_vertices, primitives {points, lines, triangles}, sources
  {immediate, client_array, buffer_object, display_list} (batches),
  distinct_transforms, distinct_modelviews, distinct_states, transforms
  (modelviews), batch_list [{primitive, vertices, indices, attribs,
  transform, state, source {kind, id, version}}]: the Stream itself.)");
  std::string info_path, needs_list = "all";
  InfoOptions io;
  info->add_option("file", info_path, "FILE.rsf")->required();
  info->add_flag("--json", io.json, "Print JSON");
  info->add_option("--needs", needs_list,
                   "What to compute, comma-separated: all, locations, edges, face_normals, silhouettes, creases, "
                   "vertex_normals, smooth_normals, screen, objects (default: all)");
  info->add_option("--crease-deg", io.build.crease_degrees, "Crease threshold in degrees (default 60)")
      ->check(CLI::Range(0.0, 180.0));
  info->add_option("--weld-tolerance", io.build.weld_tolerance,
                   "Welding tolerance relative to the geometry's extent (default 1e-6)")
      ->check(CLI::Range(0.0, 0.1));

  auto* demo = app.add_subcommand("demo", "Run the bundled demo under the layer, capture its last frame, draw it in every built-in style");
  std::string demo_out = "demo-out", demo_size = "640x480";
  uint64_t demo_frames = 3;
  demo->add_option("--out", demo_out, "Directory for demo.png, demo.rsf, one PNG per style and contact-sheet.png");
  demo->add_option("--size", demo_size, "Image size WxH");
  demo->add_option("--frames", demo_frames, "Frames the demo draws")->check(CLI::Range(1, 1000));
  bool demo_validate = false;
  demo->add_flag("--validate", demo_validate, "Vulkan validation layers on (exit 3 on any message)");

  auto* render = app.add_subcommand("render", "Draw a captured frame in a style with Vulkan and write a PNG, or measure "
                                              "it against the program's own image (--compare)");
  restyle::cli::RenderOptions ro;
  render->add_option("file", ro.input, "FILE.rsf")->required();
  render->add_option("-o,--output", ro.output, "The PNG to write (needed unless --compare or --program-image)");
  render->add_option("--style", ro.style, "A built-in style (restyle styles) or a style file (default passthrough)");
  render->add_option("--frame", ro.frame, "Which frame of the file (from 0)");
  render->add_option("--size", ro.size, "Image size WxH (default: the program's window)");
  render->add_option("--msaa", ro.msaa, "Samples per pixel: 1 or 4")->check(CLI::IsMember({1, 4}));
  render->add_option("--device", ro.device, "Vulkan device: index or part of its name (restyle devices; default lavapipe)");
  render->add_flag("--validate", ro.validate, "Enable the Vulkan validation layers (exit 3 on any message)");
  render->add_option("--crease-deg", ro.crease_degrees, "Crease threshold in degrees (default 60)")
      ->check(CLI::Range(0.0, 180.0));
  render->add_flag("--compare", ro.compare,
                   "Measure the drawn frame against the program's own image stored with it (capture --with-image), "
                   "at that image's size: PSNR, mean error, share of pixels off by more than 8/255");
  render->add_flag("--json", ro.json, "With --compare: print the measures as one JSON object");
  render->add_option("--program-image", ro.program_image,
                     "Write the program's own image stored with the frame (capture --with-image) as PNG");
  render->footer(R"(
--compare prints one line on stdout:
  frame K, style S, against the program's image (WxH): PSNR P dB, mean error M/255, X% of pixels off by more than 8/255
and with --json one object {"file", "frame", "style", "width", "height",
"psnr_db" (null when the images are equal), "mean_abs_error" (0..255, over
R, G and B), "share_over_8" (0..1)}. Alpha is not compared.)");

  auto* view = app.add_subcommand("view", "Redraw a captured frame in a style as it is edited (hot reload)");
  view->footer(R"(
Watches the style file, its shaders and every file they #include; after
each edit settles (100 ms) the style is reloaded and compiled off the
drawing thread. With --out DIR: DIR/view-0000.png at start and
view-NNNN.png after every successful reload, one line per image on stdout
("restyle: reloaded STYLE -> DIR/view-0001.png"); a broken edit (bad
TOML, bad GLSL, a missing file, a param out of range) prints its
"file:line: message" once on stderr and the last good style stays; fixing
it reloads. Runs until SIGINT/SIGTERM (exit 0) or --exit-after N images.
Without --out: a window of its own on $DISPLAY, redrawn after every reload,
resize and mouse drag (the camera turns around the scene), a red banner
with the error while the style is broken; Esc, q or closing it ends.)");
  restyle::cli::ViewOptions vo;
  view->add_option("file", vo.input, "FILE.rsf")->required();
  view->add_option("--style", vo.style, "A built-in style (restyle styles) or a style file (default passthrough)");
  view->add_option("--frame", vo.frame, "Which frame of the file (from 0)");
  view->add_option("--out", vo.out, "Directory for view-NNNN.png (default: a window)");
  view->add_option("--exit-after", vo.exit_after, "End after N images (0: until interrupted)");
  view->add_option("--size", vo.size, "Image size WxH (default: the program's window)");
  view->add_option("--orbit", vo.orbit_degrees,
                   "Turn the camera around the scene's centre by DEG degrees per image (--out) or per second (window)");
  view->add_option("--msaa", vo.msaa, "Samples per pixel: 1 or 4")->check(CLI::IsMember({1, 4}));
  view->add_option("--device", vo.device, "Vulkan device: index or part of its name (default lavapipe)");

  app.add_subcommand("devices", "List the Vulkan devices and whether restyle can use them");
  auto* styles_cmd = app.add_subcommand("styles", "List the built-in styles");
  std::string style_path_of;
  styles_cmd->add_option("--path", style_path_of, "Print the file style NAME is loaded from");

  restyle::cli::ExportCommandOptions eo;
  auto* export_cmd = restyle::cli::addExportCommand(app, eo);

  restyle::cli::CtlOptions cto;
  auto* ctl = restyle::cli::addCtlCommand(app, cto);

  restyle::cli::SheetOptions so;
  auto* sheet_cmd = restyle::cli::addSheetCommand(app, so);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc != 0 && ctl->parsed() ? 2 : rc;  // ctl: 2 on a usage error
  }
  if (*run) return runProgram(rn, program);
  if (*ctl) return restyle::cli::runCtl(cto);
  if (*capture) return runCapture(co, program);
  if (*info) {
    std::string error;
    if (!restyle::scene::parseNeeds(needs_list, io.build.needs, error)) return fail("--needs: " + error);
    return runInfo(info_path, io);
  }
  if (*demo) return runDemo(demo_out, demo_size, demo_frames, demo_validate);
  if (*render) return restyle::cli::runRender(ro);
  if (*view) return restyle::cli::runView(vo);
  if (*export_cmd) return restyle::cli::runExport(eo);
  if (app.got_subcommand("devices")) return restyle::cli::runDevices();
  if (*styles_cmd) return restyle::cli::runStyles(style_path_of);
  if (*sheet_cmd) return restyle::cli::runSheet(so);
  return 0;
}
