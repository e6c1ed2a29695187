// The restyle command: run a GL program under the layer, capture its frames,
// inspect captures.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/render.h"
#include "scene/frame.h"
#include "scene/rsf.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using restyle::scene::Stream;

constexpr const char* kVersion = "0.1.0";

constexpr const char* kEnvironmentHelp = R"(
The layer (librestyle.so) can also be preloaded by hand; it reads:
  RESTYLE_CAPTURE=FILE.rsf   write the captured frames to FILE.rsf
  RESTYLE_FRAMES=N           capture N frames, then stop recording (0: until exit)
  RESTYLE_SKIP=K             skip the first K frames
  RESTYLE_FINISH=auto|always|never
                             does glFinish end a frame (auto: single-buffered and
                             OSMesa contexts)
  RESTYLE_MAX_VERTICES=N     frames with more vertices are not recorded (32000000)
  RESTYLE_RECORD=1           build every frame's Stream even without a capture
  RESTYLE_PRESENT=passthrough
                             the only presentation mode of this build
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

nlohmann::json frameJson(const Stream& s, const restyle::scene::Frame& f) {
  using namespace restyle::scene;
  const StreamStats st = statsOf(s);
  nlohmann::json prims = nlohmann::json::object(), sources = nlohmann::json::object();
  for (uint32_t p = 0; p < kPrimitiveCount; ++p) prims[primitiveName(Primitive(p))] = st.primitives[p];
  for (uint32_t k = 0; k < kSourceKindCount; ++k) sources[sourceKindName(SourceKind(k))] = st.batches_by_source[k];
  nlohmann::json batches = nlohmann::json::array();
  for (const auto& b : s.batches) {
    batches.push_back({{"primitive", primitiveName(b.primitive)},
                       {"vertices", b.vertex_count},
                       {"indices", b.index_count},
                       {"attribs", b.attribs},
                       {"transform", b.transform},
                       {"state", b.state},
                       {"source", {{"kind", sourceKindName(b.source.kind)}, {"id", b.source.id}, {"version", b.source.version}}}});
  }
  nlohmann::json modelviews = nlohmann::json::array();
  for (const auto& t : s.transforms) modelviews.push_back(t.modelview);
  auto when = [&](uint32_t need, uint64_t value) -> nlohmann::json {
    return (f.computed & need) ? nlohmann::json(value) : nlohmann::json(nullptr);
  };
  nlohmann::json computed = nlohmann::json::array(), times = nlohmann::json::object(), ids = nlohmann::json::array();
  for (uint32_t k = 0; k < kNeedCount; ++k)
    if (f.computed & (1u << k)) computed.push_back(needName(k));
  for (const auto& t : f.times) times[t.step] = t.ms;
  for (const auto& o : f.objects) ids.push_back(o.id);
  return {{"frame", s.frame},
          {"context", s.context},
          {"end", frameEndName(s.end)},
          {"clear_color", s.cleared ? nlohmann::json(s.clear_color) : nlohmann::json(nullptr)},
          {"batches", st.batches},
          {"vertices", when(kNeedLocations, f.vertices.size())},
          {"locations", when(kNeedLocations, f.locations.size())},
          {"triangles", when(kNeedLocations, f.triangles.size())},
          {"degenerate", when(kNeedLocations, f.degenerate)},
          {"dropped", when(kNeedLocations, f.dropped)},
          {"lines", when(kNeedLocations, f.segments.size())},
          {"points", when(kNeedLocations, f.points.size())},
          {"edges", when(kNeedEdges, f.edges.size())},
          {"boundary", when(kNeedEdges, f.boundary)},
          {"nonmanifold", when(kNeedEdges, f.nonmanifold)},
          {"silhouettes", when(kNeedSilhouettes, f.silhouettes)},
          {"creases", when(kNeedCreases, f.creases)},
          {"objects", when(kNeedObjects, f.objects.size())},
          {"object_ids", (f.computed & kNeedObjects) ? ids : nlohmann::json(nullptr)},
          {"cache_hits", f.cache_hits},
          {"computed", computed},
          {"times_ms", times},
          {"stream_vertices", st.vertices},
          {"primitives", prims},
          {"sources", sources},
          {"distinct_transforms", st.distinct_transforms},
          {"distinct_modelviews", st.distinct_modelviews},
          {"distinct_states", st.distinct_states},
          {"transforms", modelviews},
          {"batch_list", batches}};
}

int runInfo(const std::string& path, const InfoOptions& o) {
  using namespace restyle::scene;
  std::vector<Stream> frames;
  std::string error;
  if (!loadCapture(path, frames, error)) return fail(error);
  // Frames are built in order with one cache, as a live program's would be.
  FrameCache cache;
  std::vector<Frame> built(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) buildFrame(frames[i], o.build, built[i], &cache);
  if (o.json) {
    nlohmann::json out = {{"file", path}, {"version", kRsfVersion}, {"frames", nlohmann::json::array()}};
    for (size_t i = 0; i < frames.size(); ++i) out["frames"].push_back(frameJson(frames[i], built[i]));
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
  }
  return 0;
}

// --- capture and run ----------------------------------------------------

struct CaptureOptions {
  std::string out;
  uint64_t frames = 0, skip = 0;
  bool keep_running = false;
  double grace = 2.0;
};

int runCapture(const CaptureOptions& o, const std::vector<std::string>& program) {
  if (program.empty()) return fail("capture: no program given (restyle capture -o FILE.rsf -- PROGRAM ARGS...)");
  const std::string layer = layerPath();
  if (!fs::exists(layer)) return fail("the layer is missing: " + layer + " (set RESTYLE_LAYER)");
  std::error_code ec;
  fs::path out = fs::absolute(o.out, ec);
  fs::remove(out, ec);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return fail(std::strerror(errno));
  Launch l;
  l.argv = program;
  l.env = preloadEnv(layer);
  l.env.push_back({"RESTYLE_CAPTURE", out.string()});
  l.env.push_back({"RESTYLE_FRAMES", std::to_string(o.frames)});
  l.env.push_back({"RESTYLE_SKIP", std::to_string(o.skip)});
  l.env.push_back({"RESTYLE_NOTIFY_FD", std::to_string(pipe_fds[1])});
  l.keep_fd = pipe_fds[1];
  std::string error;
  const pid_t pid = launch(l, error);
  ::close(pipe_fds[1]);
  if (pid < 0) return fail(error, 127);

  int status = 0;
  bool done = false, ended_by_us = false;
  std::string said;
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
    if (done && !o.keep_running) {
      status = terminate(pid, o.grace);
      ended_by_us = true;
      break;
    }
  }
  ::close(pipe_fds[0]);

  std::vector<Stream> frames;
  if (!restyle::scene::loadCapture(out.string(), frames, error))
    return fail("no capture was written (" + error + ")", ended_by_us ? 1 : std::max(1, exitCodeOf(status)));
  std::fprintf(stderr, "restyle: captured %zu frame%s to %s\n", frames.size(), frames.size() == 1 ? "" : "s",
               out.c_str());
  if (ended_by_us) return 0;
  if (o.frames && frames.size() < o.frames)
    std::fprintf(stderr, "restyle: the program ended after %zu of %llu frames\n", frames.size(),
                 static_cast<unsigned long long>(o.frames));
  return exitCodeOf(status);
}

int runProgram(const std::string& present, bool record, const std::vector<std::string>& program) {
  if (program.empty()) return fail("run: no program given (restyle run -- PROGRAM ARGS...)");
  if (present != "passthrough") return fail("--present " + present + ": only passthrough is available in this build");
  const std::string layer = layerPath();
  if (!fs::exists(layer)) return fail("the layer is missing: " + layer + " (set RESTYLE_LAYER)");
  Launch l;
  l.argv = program;
  l.env = preloadEnv(layer);
  l.env.push_back({"RESTYLE_PRESENT", present});
  if (record) l.env.push_back({"RESTYLE_RECORD", "1"});
  std::string error;
  const pid_t pid = launch(l, error);
  if (pid < 0) return fail(error, 127);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return exitCodeOf(status);
}

int runDemo(const std::string& out_dir, const std::string& size, uint64_t frames) {
  const fs::path demo = selfDir() / "restyle-demo";
  if (!fs::exists(demo)) return fail("the demo program is missing: " + demo.string());
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const std::string rsf = (fs::path(out_dir) / "demo.rsf").string();
  CaptureOptions o;
  o.out = rsf;
  o.frames = 1;
  o.skip = frames > 0 ? frames - 1 : 0;
  o.keep_running = true;
  const int rc = runCapture(o, {demo.string(), "--size", size, "--frames", std::to_string(frames), "--out",
                                (fs::path(out_dir) / "demo.png").string()});
  if (rc != 0) return rc;
  std::fprintf(stderr, "restyle: the demo's own image: %s\n", (fs::path(out_dir) / "demo.png").c_str());
  return runInfo(rsf, InfoOptions{});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"restyle: change the visual style of OpenGL programs without touching their code"};
  app.footer(kEnvironmentHelp);
  app.set_version_flag("--version", std::string("restyle ") + kVersion);
  app.require_subcommand(1);

  std::vector<std::string> program;

  auto* run = app.add_subcommand("run", "Run a GL program under the layer (passthrough: the program is unchanged)");
  std::string present = "passthrough";
  bool record = false;
  run->add_option("--present", present, "How the styled frames are shown (this build: passthrough)")
      ->check(CLI::IsMember({"passthrough", "headless", "inplace", "overlay"}));
  run->add_flag("--record", record, "Build every frame's Stream (measures the mirror's cost; nothing is written)");
  run->add_option("program", program, "PROGRAM ARGS... (after --)")->required();

  auto* capture = app.add_subcommand("capture", "Run a GL program and save the Streams of chosen frames");
  CaptureOptions co;
  capture->add_option("-o,--output", co.out, "The .rsf file to write")->required();
  capture->add_option("--frames", co.frames, "Frames to capture; then the program is ended (0: until it exits)");
  capture->add_option("--skip", co.skip, "Frames to skip before capturing");
  capture->add_flag("--keep-running", co.keep_running, "Let the program run on after the capture is written");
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

  auto* demo = app.add_subcommand("demo", "Run the bundled demo under the layer, capture its last frame, describe it");
  std::string demo_out = "demo-out", demo_size = "640x480";
  uint64_t demo_frames = 3;
  demo->add_option("--out", demo_out, "Directory for demo.png and demo.rsf");
  demo->add_option("--size", demo_size, "Image size WxH");
  demo->add_option("--frames", demo_frames, "Frames the demo draws")->check(CLI::Range(1, 1000));

  auto* render = app.add_subcommand("render", "Draw a captured frame in a style with Vulkan and write a PNG");
  restyle::cli::RenderOptions ro;
  render->add_option("file", ro.input, "FILE.rsf")->required();
  render->add_option("-o,--output", ro.output, "The PNG to write")->required();
  render->add_option("--style", ro.style, "A built-in style (restyle styles) or a style file (default passthrough)");
  render->add_option("--frame", ro.frame, "Which frame of the file (from 0)");
  render->add_option("--size", ro.size, "Image size WxH (default: the program's window)");
  render->add_option("--msaa", ro.msaa, "Samples per pixel: 1 or 4")->check(CLI::IsMember({1, 4}));
  render->add_option("--device", ro.device, "Vulkan device: index or part of its name (restyle devices; default lavapipe)");
  render->add_flag("--validate", ro.validate, "Enable the Vulkan validation layers (exit 3 on any message)");
  render->add_option("--crease-deg", ro.crease_degrees, "Crease threshold in degrees (default 60)")
      ->check(CLI::Range(0.0, 180.0));

  app.add_subcommand("devices", "List the Vulkan devices and whether restyle can use them");
  auto* styles_cmd = app.add_subcommand("styles", "List the built-in styles");
  std::string style_path_of;
  styles_cmd->add_option("--path", style_path_of, "Print the file style NAME is loaded from");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (*run) return runProgram(present, record, program);
  if (*capture) return runCapture(co, program);
  if (*info) {
    std::string error;
    if (!restyle::scene::parseNeeds(needs_list, io.build.needs, error)) return fail("--needs: " + error);
    return runInfo(info_path, io);
  }
  if (*demo) return runDemo(demo_out, demo_size, demo_frames);
  if (*render) return restyle::cli::runRender(ro);
  if (app.got_subcommand("devices")) return restyle::cli::runDevices();
  if (*styles_cmd) return restyle::cli::runStyles(style_path_of);
  return 0;
}
