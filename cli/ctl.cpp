#include "cli/ctl.h"

#include <dirent.h>
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "intercept/control.h"

namespace restyle::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kCtlHelp = R"(
A program run with a present mode other than passthrough (restyle run
--present headless ...) serves a control socket,
$XDG_RUNTIME_DIR/restyle/PID.sock (or /tmp/restyle-UID/PID.sock), mode
0600 in a 0700 directory; connections from other users are refused.
Without --pid, ctl talks to the only such socket of this user (it lists
them when there are several).

  restyle ctl style NAME|FILE      switch style at the next frame; a file that
                                   does not load is reported as file:line: message
                                   and the running style stays
  restyle ctl param NAME VALUE...  set a param of the running style (1 to 4 numbers;
                                   components not given keep their value)
  restyle ctl capture FILE.rsf     write the next frame's Stream to FILE.rsf
                                   (FILE.glb|.gltf|.ply|.obj: the frame as a mesh,
                                   as restyle export writes it)
  restyle ctl status               the presenter's state as JSON: style, params,
                                   enabled, frames, fps, the last frame's stats,
                                   last_error, pid, socket
  restyle ctl enable on|off        restyle on, or the program's own image

Exit status: 0 done, 1 the program refused the request (the reason is
printed), 2 a usage error or no program to talk to.

The protocol, for scripts (e.g. socat - UNIX-CONNECT:PATH): one JSON object
per line, one reply line each:
  {"cmd":"style","name":"toon"}    {"cmd":"style","name":"/abs/my.toml"}
  {"cmd":"param","name":"line_width","value":3.0}   ("value": [r,g,b,a] too)
  {"cmd":"capture","path":"/abs/x.rsf"}   {"cmd":"status"}   {"cmd":"enable","on":false}
-> {"ok":true,...} or {"ok":false,"error":"..."}. Malformed requests (not
JSON, unknown cmd or field, wrong types, missing fields, lines over 64 KiB)
get an error reply and change nothing.)";

int usage(const std::string& message) {
  std::fprintf(stderr, "restyle: ctl: %s\n", message.c_str());
  return 2;
}

std::string programName(long pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  std::getline(f, name);
  return name;
}

// Connects to path; -1 with errno set when nobody listens there.
int connectTo(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    errno = ENAMETOOLONG;
    return -1;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

struct Found {
  long pid;
  std::string path;
};

// The live sockets of this user; stale ones (their process is gone) are
// removed on the way.
std::vector<Found> liveSockets() {
  std::vector<Found> found;
  for (const std::string& dir : intercept::controlSocketDirs()) {
    DIR* d = ::opendir(dir.c_str());
    if (!d) continue;
    while (dirent* e = ::readdir(d)) {
      char* end = nullptr;
      const long pid = std::strtol(e->d_name, &end, 10);
      if (end == e->d_name || std::strcmp(end, ".sock") != 0 || pid <= 0) continue;
      const std::string path = dir + "/" + e->d_name;
      const int fd = connectTo(path);
      if (fd >= 0) {
        ::close(fd);
        bool dup = false;
        for (const Found& f : found) dup |= f.pid == pid;
        if (!dup) found.push_back({pid, path});
      } else if (errno == ECONNREFUSED && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
        ::unlink(path.c_str());
      }
    }
    ::closedir(d);
  }
  return found;
}

std::string dirsText() {
  std::string s;
  for (const std::string& d : intercept::controlSocketDirs()) s += (s.empty() ? "" : ", ") + d;
  return s;
}

bool parseNumber(const std::string& s, double& v) {
  if (s == "true" || s == "on") return v = 1, true;
  if (s == "false" || s == "off") return v = 0, true;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == 0 && errno == 0 && std::isfinite(v);
}

// Reads one line from fd within timeout_s; false with a reason otherwise.
bool readLine(int fd, double timeout_s, std::string& line, std::string& why) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string buf;
  char chunk[65536];
  for (;;) {
    const size_t nl = buf.find('\n');
    if (nl != std::string::npos) {
      line = buf.substr(0, nl);
      return true;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      why = "no reply within " + std::to_string(int(timeout_s)) + " s";
      return false;
    }
    pollfd p = {fd, POLLIN, 0};
    const int r = ::poll(&p, 1, int(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      why = n == 0 ? "the program closed the connection without a reply" : std::strerror(errno);
      if (!buf.empty()) {
        line = buf;
        return true;
      }
      return false;
    }
    buf.append(chunk, size_t(n));
  }
}

}  // namespace

CLI::App* addCtlCommand(CLI::App& app, CtlOptions& o) {
  auto* ctl = app.add_subcommand("ctl", "Control a program running under restyle: switch style, set params, capture, status");
  ctl->footer(kCtlHelp);
  ctl->require_subcommand(1);
  ctl->fallthrough();  // --pid and --timeout after the command too
  ctl->add_option("--pid", o.pid, "The program's process id (default: the only restyle program of this user)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  ctl->add_option("--timeout", o.timeout, "Seconds to wait for the reply (default 20)")->check(CLI::Range(0.1, 3600.0));
  o.style_cmd = ctl->add_subcommand("style", "Switch to a built-in style or a style file at the next frame");
  o.style_cmd->add_option("style", o.style, "NAME|FILE")->required();
  o.param_cmd = ctl->add_subcommand("param", "Set a param of the running style (restyle ctl status lists them)");
  o.param_cmd->add_option("name", o.param, "NAME")->required();
  o.param_cmd->add_option("value", o.values, "VALUE... (1 to 4 numbers; true/false for bools)")->required();
  o.capture_cmd = ctl->add_subcommand("capture", "Write the next frame's Stream to FILE.rsf, or the frame as a mesh to FILE.glb|.gltf|.ply|.obj");
  o.capture_cmd->add_option("file", o.capture, "FILE.rsf|.glb|.gltf|.ply|.obj")->required();
  o.status_cmd = ctl->add_subcommand("status", "Print the presenter's state as JSON");
  o.enable_cmd = ctl->add_subcommand("enable", "Turn restyle on or off (off: the program's own image)");
  o.enable_cmd->add_option("on", o.enable, "on|off")->required()->check(
      CLI::IsMember({"on", "off", "true", "false", "1", "0"}));
  return ctl;
}

int runCtl(const CtlOptions& o) {
  json req;
  std::error_code ec;
  if (*o.style_cmd) {
    std::string name = o.style;
    // A file named here is found relative to this directory, not the program's.
    const bool path_like = name.find('/') != std::string::npos || name.ends_with(".toml");
    if (path_like || fs::is_regular_file(name, ec)) name = fs::absolute(name, ec).lexically_normal().string();
    req = {{"cmd", "style"}, {"name", name}};
  } else if (*o.param_cmd) {
    if (o.values.size() > 4) return usage("param " + o.param + ": 1 to 4 values");
    json values = json::array();
    for (const std::string& s : o.values) {
      double v;
      if (!parseNumber(s, v)) return usage("param " + o.param + ": '" + s + "' is not a number");
      values.push_back(v);
    }
    req = {{"cmd", "param"}, {"name", o.param}, {"value", values.size() == 1 ? values[0] : values}};
  } else if (*o.capture_cmd) {
    req = {{"cmd", "capture"}, {"path", fs::absolute(o.capture, ec).lexically_normal().string()}};
  } else if (*o.status_cmd) {
    req = {{"cmd", "status"}};
  } else if (*o.enable_cmd) {
    req = {{"cmd", "enable"}, {"on", o.enable == "on" || o.enable == "true" || o.enable == "1"}};
  } else {
    return usage("no command (style, param, capture, status, enable)");
  }

  std::string path;
  if (o.pid > 0) {
    for (const std::string& dir : intercept::controlSocketDirs()) {
      const std::string p = dir + "/" + std::to_string(o.pid) + ".sock";
      struct stat st {};
      if (::lstat(p.c_str(), &st) == 0) {
        path = p;
        break;
      }
    }
    if (path.empty())
      return usage("no restyle control socket for pid " + std::to_string(o.pid) + " (looked in " + dirsText() + ")");
  } else {
    const std::vector<Found> found = liveSockets();
    if (found.empty())
      return usage("no program is running under restyle for this user (no control socket in " + dirsText() +
                   "; passthrough programs have none)");
    if (found.size() > 1) {
      std::string list;
      for (const Found& f : found)
        list += "\n  --pid " + std::to_string(f.pid) + "  " + programName(f.pid) + "  (" + f.path + ")";
      return usage(std::to_string(found.size()) + " programs are running under restyle; choose one with --pid:" + list);
    }
    path = found[0].path;
  }

  ::signal(SIGPIPE, SIG_IGN);
  const int fd = connectTo(path);
  if (fd < 0) return usage("cannot connect to " + path + ": " + std::strerror(errno));
  const std::string line = req.dump() + "\n";
  for (size_t off = 0; off < line.size();) {
    const ssize_t n = ::write(fd, line.data() + off, line.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      return usage("cannot send to " + path + ": " + std::strerror(e));
    }
    off += size_t(n);
  }
  std::string reply_text, why;
  const bool got = readLine(fd, o.timeout, reply_text, why);
  ::close(fd);
  if (!got) return usage(path + ": " + why);
  const json reply = json::parse(reply_text, nullptr, false);
  if (!reply.is_object() || !reply.contains("ok") || !reply["ok"].is_boolean())
    return usage(path + ": not a reply: " + reply_text.substr(0, 200));
  if (!reply["ok"].get<bool>()) {
    std::fprintf(stderr, "restyle: %s\n", reply.value("error", std::string("refused")).c_str());
    return 1;
  }
  if (*o.status_cmd) std::printf("%s\n", reply.dump(2).c_str());
  else std::printf("%s\n", reply.dump().c_str());
  return 0;
}

}  // namespace restyle::cli
