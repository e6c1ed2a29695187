#include "vk/watch.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "vk/pipeline.h"
#include "vk/restyler.h"

namespace restyle::vk {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string normal(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  return a.lexically_normal().string();
}

// As pipeline.cpp finds fullscreen.vert for fullscreen passes without a vertex shader.
std::string findShader(const std::vector<std::string>& dirs, const char* name) {
  std::error_code ec;
  for (const auto& d : dirs) {
    fs::path p = fs::path(d) / name;
    if (fs::exists(p, ec)) return p.string();
  }
  return name;
}

// Names whose appearance may fix a style that failed (a missing shader or
// include created, a style file renamed back).
bool styleLikeName(const std::string& name) {
  static const char* const kExt[] = {".toml", ".glsl", ".vert", ".frag", ".geom", ".comp",
                                     ".tesc", ".tese", ".h",    ".inc",  ".hlsl"};
  for (const char* e : kExt)
    if (name.size() > std::strlen(e) && name.ends_with(e)) return true;
  return false;
}

void addUnique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

// FNV-1a over every file's path and content ("missing" when unreadable).
uint64_t contentHash(const std::vector<std::string>& files) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const char* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(p[i])) * 1099511628211ull;
  };
  for (const auto& f : files) {
    mix(f.data(), f.size() + 1);
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      mix("\1missing", 8);
      continue;
    }
    char buf[8192];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) mix(buf, size_t(in.gcount()));
  }
  return h;
}

}  // namespace

bool compileStyleShaders(ShaderCompiler& compiler, const std::vector<std::string>& dirs, const styles::Style& style,
                         std::vector<std::string>& files, std::string& error) {
  std::vector<std::string> lines;
  const std::string fullscreen_vert = findShader(dirs, "fullscreen.vert");
  for (const auto& pass : style.passes) {
    const std::string preamble = passPreamble(style, pass);
    struct Stage {
      ShaderStage stage;
      const char* define;
      std::string path;
    };
    std::vector<Stage> stages;
    stages.push_back({ShaderStage::Vertex, "RS_STAGE_VERTEX",
                      pass.source == styles::Source::Fullscreen && pass.vertex.empty() ? fullscreen_vert : pass.vertex});
    if (!pass.geometry.empty()) stages.push_back({ShaderStage::Geometry, "RS_STAGE_GEOMETRY", pass.geometry});
    stages.push_back({ShaderStage::Fragment, "RS_STAGE_FRAGMENT", pass.fragment});
    for (const auto& st : stages) {
      CompileRequest req;
      req.stage = st.stage;
      req.path = st.path;
      req.preamble = preamble + "#define " + st.define + " 1\n";
      req.include_dirs = dirs;
      CompileResult res;
      std::string e;
      const bool ok = compiler.compile(req, res, e);
      addUnique(files, normal(st.path));
      for (const auto& f : res.files) addUnique(files, normal(f));
      if (ok) continue;
      std::istringstream in(e);
      std::string line;
      while (std::getline(in, line))
        if (!line.empty()) addUnique(lines, line);
    }
  }
  error.clear();
  for (const auto& l : lines) error += (error.empty() ? "" : "\n") + l;
  return lines.empty();
}

struct StyleWatcher::Impl {
  WatchOptions o;
  std::string style_path;
  OnReload on_reload;
  OnError on_error;
  std::unique_ptr<ShaderCompiler> own_compiler;
  ShaderCompiler* compiler = nullptr;
  int ifd = -1, stop_fd = -1;
  std::thread thread;

  mutable std::mutex mutex;  // files and attempts, for the accessors
  std::vector<std::string> files;
  uint64_t attempts = 0;

  // The thread's own state.
  std::map<int, std::string> wd_dir;  // inotify watch -> directory
  std::set<std::string> known;        // files (and their resolved forms) that matter
  bool failed = false;
  std::string last_error;
  uint64_t last_hash = 0;
  bool have_hash = false;

  ~Impl() {
    if (ifd >= 0) ::close(ifd);
    if (stop_fd >= 0) ::close(stop_fd);
  }

  std::vector<std::string> currentFiles() {
    std::lock_guard lock(mutex);
    return files;
  }

  void setFiles(std::vector<std::string> f) {
    known.clear();
    for (const auto& p : f) {
      known.insert(p);
      std::error_code ec;
      const fs::path c = fs::weakly_canonical(p, ec);
      if (!ec) known.insert(c.lexically_normal().string());
    }
    std::lock_guard lock(mutex);
    files = std::move(f);
  }

  // Watches exactly the directories of the known files (and the style's).
  void syncWatches() {
    std::set<std::string> want;
    want.insert(fs::path(style_path).parent_path().string());
    for (const auto& f : known) want.insert(fs::path(f).parent_path().string());
    for (auto it = wd_dir.begin(); it != wd_dir.end();) {
      if (!want.count(it->second)) {
        ::inotify_rm_watch(ifd, it->first);
        it = wd_dir.erase(it);
      } else {
        ++it;
      }
    }
    std::set<std::string> have;
    for (const auto& [wd, d] : wd_dir) have.insert(d);
    for (const auto& d : want) {
      if (have.count(d)) continue;
      const int wd = ::inotify_add_watch(ifd, d.c_str(),
                                         IN_CLOSE_WRITE | IN_MODIFY | IN_MOVED_TO | IN_MOVED_FROM | IN_CREATE |
                                             IN_DELETE | IN_ATTRIB | IN_DELETE_SELF | IN_MOVE_SELF | IN_ONLYDIR);
      if (wd >= 0 && !wd_dir.count(wd)) wd_dir[wd] = d;  // a second name of a watched directory keeps the first
    }
  }

  void report(const std::string& error) {
    failed = true;
    if (error == last_error) return;
    last_error = error;
    if (on_error) on_error(error);
  }

  // Loads, validates and compiles the style; initial: no on_reload call.
  void attempt(bool initial) {
    const uint64_t h = contentHash(currentFiles());
    if (!initial && !failed && have_hash && h == last_hash) return;  // nothing that matters changed
    last_hash = h;
    have_hash = true;
    {
      std::lock_guard lock(mutex);
      if (!initial) ++attempts;
    }
    std::vector<std::string> f = {style_path};
    styles::Style style;
    styles::LoadError le;
    std::string error;
    bool ok = styles::loadStyle(style_path, o.shader_dirs, style, le);
    if (!ok) error = le.str();
    else ok = compileStyleShaders(*compiler, o.shader_dirs, style, f, error);
    if (!ok) {
      // Keep watching what the last good style read, and what this try read.
      for (const auto& p : currentFiles()) addUnique(f, p);
    }
    setFiles(std::move(f));
    syncWatches();
    if (!ok) {
      report(error);
      return;
    }
    failed = false;
    last_error.clear();
    if (!initial && on_reload) on_reload(style);
  }

  // True when the event may change what the style loads.
  bool relevant(const inotify_event& e) {
    if (e.mask & IN_Q_OVERFLOW) return true;
    auto it = wd_dir.find(e.wd);
    if (it == wd_dir.end()) return false;
    if (e.mask & (IN_IGNORED | IN_DELETE_SELF | IN_MOVE_SELF)) {
      if (e.mask & IN_IGNORED) wd_dir.erase(it);
      return true;  // the directory went: look again
    }
    if (!e.len || !e.name[0]) return false;
    const std::string name = e.name;
    const std::string path = (fs::path(it->second) / name).lexically_normal().string();
    if (known.count(path)) return true;
    return failed && styleLikeName(name);
  }

  void run() {
    bool dirty = false;
    Clock::time_point first{}, last{};
    alignas(inotify_event) char buf[16384];
    for (;;) {
      int timeout = -1;
      if (dirty) {
        const auto deadline = std::min(last + std::chrono::milliseconds(o.debounce_ms),
                                       first + std::chrono::milliseconds(o.max_delay_ms));
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        timeout = int(std::max<long long>(0, left + 1));
      }
      pollfd p[2] = {{stop_fd, POLLIN, 0}, {ifd, POLLIN, 0}};
      const int r = ::poll(p, 2, timeout);
      if (r < 0 && errno != EINTR) return;
      if (p[0].revents) return;
      if (r > 0 && (p[1].revents & POLLIN)) {
        for (;;) {
          const ssize_t n = ::read(ifd, buf, sizeof buf);
          if (n <= 0) break;
          for (ssize_t off = 0; off < n;) {
            const auto* e = reinterpret_cast<const inotify_event*>(buf + off);
            off += ssize_t(sizeof(inotify_event) + e->len);
            if (!relevant(*e)) continue;
            const auto now = Clock::now();
            if (!dirty) first = now;
            last = now;
            dirty = true;
          }
        }
      }
      if (dirty) {
        const auto now = Clock::now();
        if (now >= last + std::chrono::milliseconds(o.debounce_ms) ||
            now >= first + std::chrono::milliseconds(o.max_delay_ms)) {
          dirty = false;
          try {
            attempt(false);
          } catch (const std::exception& ex) {
            report(std::string("style reload: ") + ex.what());
          } catch (...) {
            report("style reload: internal error");
          }
        }
      }
    }
  }
};

StyleWatcher::StyleWatcher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

StyleWatcher::~StyleWatcher() {
  if (impl_->thread.joinable()) {
    const uint64_t one = 1;
    const ssize_t ignored = ::write(impl_->stop_fd, &one, sizeof one);
    (void)ignored;
    impl_->thread.join();
  }
}

std::unique_ptr<StyleWatcher> StyleWatcher::start(const WatchOptions& options, OnReload on_reload, OnError on_error,
                                                  std::string& error) {
  auto impl = std::make_unique<Impl>();
  impl->o = options;
  if (impl->o.shader_dirs.empty()) impl->o.shader_dirs = {builtinShaderDir()};
  impl->style_path = normal(options.path);
  impl->on_reload = std::move(on_reload);
  impl->on_error = std::move(on_error);
  if (options.compiler) {
    impl->compiler = options.compiler;
  } else {
    impl->own_compiler = std::make_unique<ShaderCompiler>(options.spirv_cache);
    impl->compiler = impl->own_compiler.get();
  }
  impl->ifd = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (impl->ifd < 0) {
    error = std::string("inotify: ") + std::strerror(errno);
    return nullptr;
  }
  impl->stop_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (impl->stop_fd < 0) {
    error = std::string("eventfd: ") + std::strerror(errno);
    return nullptr;
  }
  // Watch the style's directory before the first load, so that no edit made
  // during it is missed; the shaders' directories follow once they are known.
  impl->setFiles({impl->style_path});
  impl->syncWatches();
  if (impl->wd_dir.empty()) {
    error = "inotify: cannot watch " + fs::path(impl->style_path).parent_path().string() + ": " + std::strerror(errno);
    return nullptr;
  }
  impl->attempt(true);
  impl->last_hash = contentHash(impl->currentFiles());

  // The thread takes no signals: they stay with the program's own threads.
  sigset_t all, old;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &old);
  try {
    Impl* raw = impl.get();
    impl->thread = std::thread([raw] { raw->run(); });
  } catch (const std::exception& ex) {
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    error = std::string("cannot start the watcher thread: ") + ex.what();
    return nullptr;
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return std::unique_ptr<StyleWatcher>(new StyleWatcher(std::move(impl)));
}

std::vector<std::string> StyleWatcher::files() const { return impl_->currentFiles(); }

uint64_t StyleWatcher::attempts() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->attempts;
}

}  // namespace restyle::vk
