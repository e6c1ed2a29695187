#include "intercept/control.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "intercept/log.h"
#include "intercept/present.h"
#include "styles/style.h"
#include "vk/restyler.h"

namespace restyle::intercept {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr size_t kMaxClients = 16;
constexpr size_t kMaxPendingOutput = 1 << 20;        // a client that does not read its replies is dropped
constexpr auto kIdleTimeout = std::chrono::seconds(60);  // a silent connection is closed
constexpr auto kStyleWait = std::chrono::seconds(10);     // "style" answers "pending" after this
constexpr auto kCaptureWait = std::chrono::seconds(10);
constexpr int kMaxDepth = 16;                              // JSON nesting a request may have

// Never destroyed: the program's exit may run while the thread serves.
struct Server {
  std::string path;
  pid_t owner = 0;
  int listen_fd = -1;
  int wake_fd = -1;
  std::mutex mutex;
  std::condition_variable cv;
  bool stopping = false, stopped = false;
};

std::atomic<bool> g_started{false};
std::atomic<Server*> g_server{nullptr};

json errorReply(const std::string& message) { return {{"ok", false}, {"error", message}}; }

bool ensurePrivateDir(const std::string& dir, std::string& why) {
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    why = dir + ": " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    why = dir + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    why = dir + " is not a directory";
    return false;
  }
  if (st.st_uid != ::getuid()) {
    why = dir + " belongs to uid " + std::to_string(st.st_uid);
    return false;
  }
  if ((st.st_mode & 0777) != 0700 && ::chmod(dir.c_str(), 0700) != 0) {
    why = dir + ": chmod 0700: " + std::strerror(errno);
    return false;
  }
  return true;
}

// Sockets left by processes that are gone.
void removeStaleSockets(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (dirent* e = ::readdir(d)) {
    const char* name = e->d_name;
    char* end = nullptr;
    const long pid = std::strtol(name, &end, 10);
    if (end == name || std::strcmp(end, ".sock") != 0 || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) ::unlink((dir + "/" + name).c_str());
  }
  ::closedir(d);
}

// Binds and listens on dir/<pid>.sock; fd >= 0 on success.
int listenIn(const std::string& dir, std::string& path, std::string& why) {
  path = dir + "/" + std::to_string(::getpid()) + ".sock";
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    why = path + ": too long for a socket path";
    return -1;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return -1;
  }
  ::fchmod(fd, 0600);  // the mode bind gives the file (the directory is private anyway)
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) ::unlink(path.c_str());  // an earlier process with our pid
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    why = path + ": bind: " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  if (::chmod(path.c_str(), 0600) != 0 || ::listen(fd, 16) != 0) {
    why = path + ": " + std::strerror(errno);
    ::unlink(path.c_str());
    ::close(fd);
    return -1;
  }
  return fd;
}

// --- requests -----------------------------------------------------------

// A reply that waits for the frame thread: a style switch to be applied,
// a capture to be written.
struct Pending {
  enum Kind { Style, Capture } kind = Style;
  Clock::time_point deadline;
  std::string file, name;           // style: its file and name; capture: the path
  std::string error_before;         // last_error when the request was queued
  uint64_t frames_before = 0;
  bool same = false;                // style: the active style's file already
  bool existed = false;             // capture: the file was there before
  ino_t ino = 0;
  int64_t mtime_ns = 0;
};

struct Outcome {
  json reply;                      // when answered at once
  std::optional<Pending> pending;  // when the answer waits
};

std::string str(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}
uint64_t frames(const json& status) {
  auto it = status.find("frames");
  return it != status.end() && it->is_number_unsigned() ? it->get<uint64_t>() : 0;
}

// Nesting depth of a JSON text (strings skipped), without parsing it.
int nestingDepth(const std::string& text) {
  int depth = 0, most = 0;
  bool in_string = false, escaped = false;
  for (char ch : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (ch == '\\') escaped = true;
      else if (ch == '"') in_string = false;
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      most = std::max(most, ++depth);
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
  return most;
}

// The presenter cannot take requests: no frame yet is fine, a failed one is not.
std::optional<std::string> presenterDown(const json& status) {
  if (status.value("failed", false)) {
    const std::string e = str(status, "last_error");
    return "restyle has stopped in this process (the program's own image is shown)" +
           (e.empty() ? std::string() : "; last error: " + e);
  }
  return std::nullopt;
}

bool statFile(const std::string& path, ino_t& ino, int64_t& mtime_ns) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  ino = st.st_ino;
  mtime_ns = int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return true;
}

Outcome handleStyle(const json& req) {
  const std::string name = req["name"].get<std::string>();
  const std::string path = styles::resolveStylePath(name);
  if (path.empty())
    return {errorReply("no style '" + name + "' (built-in styles: restyle styles; or the absolute path of a .toml file)")};
  styles::Style style;
  styles::LoadError le;
  if (!styles::loadStyle(path, {vk::builtinShaderDir()}, style, le)) return {errorReply(le.str())};
  const json status = presentStatus();
  if (auto down = presenterDown(status)) return {errorReply(*down)};
  requestStyle(path);
  if (!status.value("enabled", true))
    return {json{{"ok", true}, {"style", style.name}, {"file", style.file}, {"pending", true},
                 {"note", "restyle is off; the style is applied at the next frame"}}};
  Pending p;
  p.kind = Pending::Style;
  p.deadline = Clock::now() + kStyleWait;
  p.file = style.file;
  p.name = style.name;
  p.error_before = str(status, "last_error");
  p.frames_before = frames(status);
  p.same = str(status, "style_file") == style.file;
  return {json(), p};
}

Outcome handleParam(const json& req) {
  const std::string name = req["name"].get<std::string>();
  const json& value = req["value"];
  std::array<float, 4> v{};
  size_t n = 0;
  auto component = [](const json& x, float& out) {
    if (x.is_boolean()) {
      out = x.get<bool>() ? 1.0f : 0.0f;
      return true;
    }
    if (!x.is_number()) return false;
    const double d = x.get<double>();
    if (!std::isfinite(d) || std::fabs(d) > 3.0e38) return false;
    out = float(d);
    return true;
  };
  if (value.is_array()) {
    if (value.empty() || value.size() > 4) return {errorReply("'value' must be a number or an array of 1 to 4 numbers")};
    for (const json& x : value)
      if (!component(x, v[n++])) return {errorReply("'value' must be a number or an array of 1 to 4 numbers")};
  } else if (component(value, v[0])) {
    n = 1;
  } else {
    return {errorReply("'value' must be a number or an array of 1 to 4 numbers")};
  }
  const json status = presentStatus();
  if (auto down = presenterDown(status)) return {errorReply(*down)};
  auto params = status.find("params");
  if (params != status.end() && params->is_object()) {
    auto it = params->find(name);
    if (it == params->end()) {
      std::string names;
      for (auto p = params->begin(); p != params->end(); ++p) names += (names.empty() ? "" : ", ") + p.key();
      return {errorReply("the style " + str(status, "style") + " has no param '" + name + "'" +
                         (names.empty() ? " (it has none)" : " (its params: " + names + ")"))};
    }
    // Components not given keep the param's value.
    if (it->is_array())
      for (size_t k = n; k < 4 && k < it->size(); ++k)
        if ((*it)[k].is_number()) v[k] = (*it)[k].get<float>();
  }
  requestParam(name, v);
  return {json{{"ok", true}, {"param", name}, {"value", v}}};
}

Outcome handleCapture(const json& req) {
  const std::string path = req["path"].get<std::string>();
  if (path.empty() || path[0] != '/') return {errorReply("'path' must be an absolute path")};
  if (path.back() == '/') return {errorReply(path + " is a directory")};
  const std::string parent = path.substr(0, path.find_last_of('/'));
  struct stat st {};
  if (!parent.empty() && (::stat(parent.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)))
    return {errorReply("no directory " + parent)};
  const json status = presentStatus();
  if (auto down = presenterDown(status)) return {errorReply(*down)};
  Pending p;
  p.kind = Pending::Capture;
  p.deadline = Clock::now() + kCaptureWait;
  p.file = path;
  p.error_before = str(status, "last_error");
  p.existed = statFile(path, p.ino, p.mtime_ns);
  requestCapture(path);
  return {json(), p};
}

// The answer to a pending request, once there is one.
std::optional<json> check(const Pending& p, Clock::time_point now) {
  const json status = presentStatus();
  const std::string error = str(status, "last_error");
  const bool new_error = !error.empty() && error != p.error_before;
  if (p.kind == Pending::Capture) {
    ino_t ino = 0;
    int64_t mtime = 0;
    if (statFile(p.file, ino, mtime) && (!p.existed || ino != p.ino || mtime != p.mtime_ns)) {
      json r = {{"ok", true}, {"path", p.file}};
      return r;
    }
    if (new_error && error.rfind("capture", 0) == 0) return errorReply(error);
    if (auto down = presenterDown(status)) return errorReply(*down);
    if (now >= p.deadline) return errorReply("no frame ended within 10 s; the capture is made at the next frame");
    return std::nullopt;
  }
  // Style: applied once two frames have started since it was queued (the
  // first may have taken the queue just before), sooner when it shows.
  const bool active = str(status, "style_file") == p.file;
  const bool applied = frames(status) >= p.frames_before + 2;
  const json ok = {{"ok", true}, {"style", p.name}, {"file", p.file}};
  if (new_error) return errorReply(error);
  if (auto down = presenterDown(status)) return errorReply(*down);
  if (active && error.empty() && (!p.same || applied)) return ok;
  if (applied) return error.empty() ? ok : errorReply(error);
  if (now >= p.deadline) {
    json r = ok;
    r["pending"] = true;
    r["note"] = "no frame has ended yet; the style is applied at the next frame";
    return r;
  }
  return std::nullopt;
}

Outcome handleLine(const std::string& line, const Server& s) {
  if (nestingDepth(line) > kMaxDepth) return {errorReply("the request is nested too deeply")};
  json req;
  try {
    req = json::parse(line);
  } catch (const json::exception& e) {
    std::string what = e.what();
    if (what.size() && what[0] == '[') what.erase(0, what.find("] ") == std::string::npos ? 0 : what.find("] ") + 2);
    return {errorReply("not JSON: " + what)};
  }
  if (!req.is_object()) return {errorReply("a request is a JSON object {\"cmd\": ...}")};
  auto cmd_it = req.find("cmd");
  if (cmd_it == req.end() || !cmd_it->is_string())
    return {errorReply("missing \"cmd\" (a string: style, param, capture, status or enable)")};
  const std::string cmd = cmd_it->get<std::string>();
  struct Field {
    const char* name;
    const char* type;  // string, value, bool
  };
  std::vector<Field> fields;
  if (cmd == "style") fields = {{"name", "string"}};
  else if (cmd == "param") fields = {{"name", "string"}, {"value", "value"}};
  else if (cmd == "capture") fields = {{"path", "string"}};
  else if (cmd == "enable") fields = {{"on", "bool"}};
  else if (cmd != "status") return {errorReply("unknown cmd '" + cmd + "' (style, param, capture, status or enable)")};
  for (auto it = req.begin(); it != req.end(); ++it) {
    if (it.key() == "cmd") continue;
    bool known = false;
    for (const Field& f : fields) known |= it.key() == f.name;
    if (!known) return {errorReply("unknown field '" + it.key() + "' for " + cmd)};
  }
  for (const Field& f : fields) {
    auto it = req.find(f.name);
    const std::string type = f.type;
    const char* what = type == "string" ? "a string" : type == "bool" ? "true or false" : "a number or an array of numbers";
    if (it == req.end()) return {errorReply(cmd + ": missing field '" + f.name + "' (" + what + ")")};
    const bool good = type == "string" ? it->is_string() && !it->get<std::string>().empty()
                      : type == "bool" ? it->is_boolean()
                                       : it->is_number() || it->is_boolean() || it->is_array();
    if (!good) return {errorReply(cmd + ": '" + f.name + "' must be " + (type == "string" ? "a non-empty string" : what))};
  }
  if (cmd == "style") return handleStyle(req);
  if (cmd == "param") return handleParam(req);
  if (cmd == "capture") return handleCapture(req);
  if (cmd == "enable") {
    const bool on = req["on"].get<bool>();
    requestEnabled(on);
    return {json{{"ok", true}, {"enabled", on}}};
  }
  json r = {{"ok", true}};
  const json status = presentStatus();
  if (status.is_object())
    for (auto it = status.begin(); it != status.end(); ++it) r[it.key()] = it.value();
  r["pid"] = int64_t(::getpid());
  r["socket"] = s.path;
  return {r};
}

// --- the server thread ----------------------------------------------------

struct Client {
  int fd = -1;
  std::string in, out;
  bool discarding = false;  // the rest of an over-long line
  bool eof = false;         // the client has finished sending
  bool dead = false;
  Clock::time_point last;
  std::optional<Pending> pending;
};

void sendReply(Client& c, const json& reply) {
  c.out += reply.dump(-1, ' ', false, json::error_handler_t::replace);
  c.out += '\n';
}

void flush(Client& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out.erase(0, size_t(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    c.dead = true;
    return;
  }
  if (c.out.size() > kMaxPendingOutput) c.dead = true;
}

void processLines(Client& c, const Server& s) {
  while (!c.pending && !c.dead) {
    const size_t nl = c.in.find('\n');
    if (c.discarding) {
      if (nl == std::string::npos) {
        c.in.clear();
        return;
      }
      c.in.erase(0, nl + 1);
      c.discarding = false;
      continue;
    }
    if (nl == std::string::npos) {
      if (c.in.size() > kControlMaxLine) {
        sendReply(c, errorReply("request longer than " + std::to_string(kControlMaxLine) + " bytes"));
        c.in.clear();
        c.discarding = true;
      }
      return;
    }
    std::string line = c.in.substr(0, nl);
    c.in.erase(0, nl + 1);
    if (line.size() > kControlMaxLine) {
      sendReply(c, errorReply("request longer than " + std::to_string(kControlMaxLine) + " bytes"));
      continue;
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank lines
    try {
      Outcome o = handleLine(line, s);
      if (o.pending) c.pending = std::move(o.pending);
      else sendReply(c, o.reply);
    } catch (const std::exception& e) {
      sendReply(c, errorReply(std::string("internal error: ") + e.what()));
    } catch (...) {
      sendReply(c, errorReply("internal error"));
    }
  }
}

void acceptClients(Server& s, std::vector<Client>& clients) {
  for (;;) {
    const int fd = ::accept4(s.listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      // Out of descriptors: the connection waits in the backlog; try again later.
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) ::usleep(100000);
      return;
    }
    ucred cred{};
    socklen_t len = sizeof cred;
    std::string refuse;
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0)
      refuse = std::string("refused: cannot tell who is connecting (") + std::strerror(errno) + ")";
    else if (cred.uid != ::getuid())
      refuse = "refused: uid " + std::to_string(cred.uid) + " is not the owner of process " +
               std::to_string(::getpid()) + " (uid " + std::to_string(::getuid()) + ")";
    else if (clients.size() >= kMaxClients)
      refuse = "refused: too many connections";
    if (!refuse.empty()) {
      const std::string line = errorReply(refuse).dump() + "\n";
      const ssize_t ignored = ::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      (void)ignored;
      ::close(fd);
      continue;
    }
    Client c;
    c.fd = fd;
    c.last = Clock::now();
    clients.push_back(std::move(c));
  }
}

void serve(Server* sp) {
  Server& s = *sp;
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  char buf[16384];
  for (;;) {
    {
      std::lock_guard lock(s.mutex);
      if (s.stopping) break;
    }
    bool waiting = false;
    fds.clear();
    fds.push_back({s.wake_fd, POLLIN, 0});
    fds.push_back({s.listen_fd, POLLIN, 0});
    for (const Client& c : clients) {
      short events = 0;
      if (!c.pending && !c.eof) events |= POLLIN;
      if (!c.out.empty()) events |= POLLOUT;
      waiting |= bool(c.pending);
      fds.push_back({c.fd, events, 0});
    }
    const int r = ::poll(fds.data(), nfds_t(fds.size()), waiting ? 20 : 1000);
    if (r < 0 && errno != EINTR) break;
    if (fds[0].revents & POLLIN) {
      uint64_t v;
      const ssize_t ignored = ::read(s.wake_fd, &v, sizeof v);
      (void)ignored;
      continue;
    }
    const auto now = Clock::now();
    for (size_t i = 0; i < clients.size(); ++i) {
      Client& c = clients[i];
      const short rev = fds[i + 2].revents;
      if (rev & POLLIN) {
        const ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n > 0) {
          c.in.append(buf, size_t(n));
          c.last = now;
        } else if (n == 0) {
          c.eof = true;
        } else if (errno != EAGAIN && errno != EINTR) {
          c.dead = true;
        }
      } else if (rev & (POLLERR | POLLNVAL)) {
        c.dead = true;
      } else if ((rev & POLLHUP) && !(fds[i + 2].events & POLLIN)) {
        c.dead = true;  // gone while its reply waits
      }
      if (c.pending) {
        if (auto reply = check(*c.pending, now)) {
          sendReply(c, *reply);
          c.pending.reset();
          c.last = now;
        }
      }
      processLines(c, s);
      flush(c);
      if (c.eof && !c.pending && c.out.empty()) {
        if (!c.in.empty() && !c.discarding) {  // a last request without its newline
          c.in += '\n';
          processLines(c, s);
          flush(c);
          if (c.pending || !c.out.empty()) continue;
        }
        c.dead = true;
      }
      if (!c.pending && now - c.last > kIdleTimeout) c.dead = true;
    }
    for (size_t i = clients.size(); i-- > 0;) {
      if (!clients[i].dead) continue;
      ::close(clients[i].fd);
      clients.erase(clients.begin() + long(i));
    }
    if (fds[1].revents & POLLIN) acceptClients(s, clients);
  }
  for (Client& c : clients) ::close(c.fd);
  std::lock_guard lock(s.mutex);
  s.stopped = true;
  s.cv.notify_all();
}

void serveThread(Server* s) noexcept {
  try {
    serve(s);
  } catch (...) {
    log("control socket: internal error; restyle ctl stops for this process");
    ::unlink(s->path.c_str());
    std::lock_guard lock(s->mutex);
    s->stopped = true;
    s->cv.notify_all();
  }
}

// A forked child (no exec) has no server thread and must not touch the
// parent's socket: drop its copies of the descriptors.
void onForkChild() {
  Server* s = g_server.load();
  if (!s) return;
  if (s->listen_fd >= 0) ::close(s->listen_fd);
  if (s->wake_fd >= 0) ::close(s->wake_fd);
  s->listen_fd = s->wake_fd = -1;
}

void onExit() {
  Server* s = g_server.load();
  if (!s || ::getpid() != s->owner) return;
  ::unlink(s->path.c_str());
  try {
    std::unique_lock lock(s->mutex);
    s->stopping = true;
    const uint64_t one = 1;
    const ssize_t ignored = ::write(s->wake_fd, &one, sizeof one);
    (void)ignored;
    // Let a request being handled finish before the process's statics go.
    s->cv.wait_for(lock, std::chrono::milliseconds(300), [s] { return s->stopped; });
  } catch (...) {
  }
}

}  // namespace

std::string controlSocketPath() {
  Server* s = g_server.load();
  return s && s->owner == ::getpid() ? s->path : std::string();
}

void startControlServer() noexcept {
  if (g_started.exchange(true)) return;
  try {
    auto* s = new Server;  // never destroyed (see Server)
    s->owner = ::getpid();
    std::string why;
    for (const std::string& dir : controlSocketDirs()) {
      std::string reason;
      if (ensurePrivateDir(dir, reason)) {
        removeStaleSockets(dir);
        s->listen_fd = listenIn(dir, s->path, reason);
        if (s->listen_fd >= 0) break;
      }
      why += (why.empty() ? "" : "; ") + reason;
    }
    if (s->listen_fd < 0) {
      log("no control socket (%s); restyle ctl cannot reach this process", why.c_str());
      return;
    }
    s->wake_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (s->wake_fd < 0) {
      log("no control socket (eventfd: %s)", std::strerror(errno));
      ::unlink(s->path.c_str());
      ::close(s->listen_fd);
      return;
    }
    // The thread takes none of the program's signals.
    sigset_t all, old;
    ::sigfillset(&all);
    ::pthread_sigmask(SIG_SETMASK, &all, &old);
    try {
      std::thread t(serveThread, s);
      ::pthread_setname_np(t.native_handle(), "restyle-ctl");
      t.detach();
    } catch (...) {
      ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
      log("no control socket (cannot start its thread)");
      ::unlink(s->path.c_str());
      ::close(s->listen_fd);
      ::close(s->wake_fd);
      return;
    }
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    g_server.store(s);
    ::pthread_atfork(nullptr, nullptr, onForkChild);
    std::atexit(onExit);
    log("control socket %s (restyle ctl)", s->path.c_str());
  } catch (...) {
    log("no control socket (internal error)");
  }
}

}  // namespace restyle::intercept
