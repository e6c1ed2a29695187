#include "tests/e2e/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace restyle::e2e {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<std::string> childEnvironment(const std::vector<EnvVar>& changes) {
  std::vector<std::string> env;
  auto nameOf = [](const std::string& kv) { return kv.substr(0, kv.find('=')); };
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    const std::string name = nameOf(kv);
    if (name == "LD_PRELOAD" || name == "DISPLAY") continue;
    env.push_back(kv);
  }
  for (const EnvVar& c : changes) {
    std::erase_if(env, [&](const std::string& kv) { return nameOf(kv) == c.name; });
    if (c.value) env.push_back(c.name + "=" + *c.value);
  }
  return env;
}

std::vector<char*> cStrings(std::vector<std::string>& v) {
  std::vector<char*> p;
  for (std::string& s : v) p.push_back(s.data());
  p.push_back(nullptr);
  return p;
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

#ifndef RESTYLE_BIN_DIR
#error "RESTYLE_BIN_DIR must be defined (the build's bin directory)"
#endif
#ifndef RESTYLE_E2E_CHILD_ENV
#define RESTYLE_E2E_CHILD_ENV ""
#endif

std::string binPath(const std::string& name) { return std::string(RESTYLE_BIN_DIR) + "/" + name; }
std::string cliPath() { return binPath("restyle"); }

std::vector<EnvVar> testEnvironment() {
  std::vector<EnvVar> env;
  std::istringstream lines(RESTYLE_E2E_CHILD_ENV);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t eq = line.find('=');
    if (eq != std::string::npos && eq > 0) env.push_back({line.substr(0, eq), line.substr(eq + 1)});
  }
#if defined(__SANITIZE_ADDRESS__)
  // Sanitizer builds: Mesa's own leaks are not ours, and the preloaded layer
  // comes before the ASan runtime in the library list.
  if (!std::getenv("ASAN_OPTIONS")) env.push_back({"ASAN_OPTIONS", "detect_leaks=0:verify_asan_link_order=0"});
#endif
  return env;
}

bool Child::start(const std::vector<std::string>& argv, const std::vector<EnvVar>& env, const std::string& dir) {
  out_ = dir + "/child.out";
  err_ = dir + "/child.err";
  std::vector<std::string> envs;
  auto nameOf = [](const std::string& kv) { return kv.substr(0, kv.find('=')); };
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    if (nameOf(kv) != "LD_PRELOAD" && nameOf(kv) != "DISPLAY") envs.push_back(kv);
  }
  for (const EnvVar& c : env) {
    std::erase_if(envs, [&](const std::string& kv) { return nameOf(kv) == c.name; });
    if (c.value) envs.push_back(c.name + "=" + *c.value);
  }
  std::vector<std::string> args = argv;
  std::vector<char*> cargs, cenv;
  for (auto& s : args) cargs.push_back(s.data());
  cargs.push_back(nullptr);
  for (auto& s : envs) cenv.push_back(s.data());
  cenv.push_back(nullptr);
  const int out = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  pid_ = ::fork();
  if (pid_ == 0) {
    ::setpgid(0, 0);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::execve(cargs[0], cargs.data(), cenv.data());
    ::_exit(127);
  }
  ::close(out);
  ::close(err);
  if (pid_ > 0) ::setpgid(pid_, pid_);
  return pid_ > 0;
}

bool Child::wait(double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (pid_ > 0 && Clock::now() < until) {
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
      pid_ = -1;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pid_ <= 0;
}

void Child::stop(double grace_s) {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  if (!wait(grace_s)) {
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    pid_ = -1;
  }
}

int Child::exitCode() const { return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_); }

std::string Child::out() const {
  std::string s;
  readFile(out_, s);
  return s;
}

std::string Child::err() const {
  std::string s;
  readFile(err_, s);
  return s;
}

std::string ProcResult::describe() const {
  std::ostringstream s;
  if (!started) {
    s << "did not start: " << err;
    return s.str();
  }
  if (exited) s << "exit " << exit_code;
  else s << "signal " << term_signal << " (" << strsignal(term_signal) << ")";
  if (timed_out) s << ", killed after the timeout";
  s << ", " << seconds << " s";
  return s.str();
}

std::string findInPath(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
  std::stringstream ss(dirs);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

ProcResult run(const std::vector<std::string>& argv_in, const std::vector<EnvVar>& env_changes,
               double timeout_s) {
  ProcResult r;
  if (argv_in.empty()) {
    r.err = "empty command line";
    return r;
  }
  const std::string exe = findInPath(argv_in[0]);
  if (exe.empty()) {
    r.err = argv_in[0] + ": not found or not executable";
    return r;
  }
  std::vector<std::string> argv = argv_in;
  std::vector<std::string> env = childEnvironment(env_changes);
  std::vector<char*> cargv = cStrings(argv), cenv = cStrings(env);

  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    r.err = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    r.err = std::string("pipe: ") + std::strerror(errno);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return r;
  }
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.err = std::string("fork: ") + std::strerror(errno);
    for (int fd : {out_pipe[0], out_pipe[1], err_pipe[0], err_pipe[1]}) ::close(fd);
    return r;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls from here on.
    ::setpgid(0, 0);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, 0);
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::execve(exe.c_str(), cargv.data(), cenv.data());
    static const char msg[] = "exec failed\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent, so the group exists before any kill
  r.started = true;
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  int fds[2] = {out_pipe[0], err_pipe[0]};
  std::string* sinks[2] = {&r.out, &r.err};

  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  Clock::time_point drain_deadline{};
  bool killed = false;
  int status = 0;
  bool reaped = false;
  while (fds[0] >= 0 || fds[1] >= 0) {
    const auto now = Clock::now();
    if (!killed && now >= deadline) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      killed = true;
      r.timed_out = true;
      drain_deadline = now + std::chrono::seconds(2);
    }
    // A grandchild that left the group may hold the pipes open: stop
    // reading shortly after the kill, and shortly after the child itself
    // has exited.
    if (!reaped && ::waitpid(pid, &status, WNOHANG) == pid) {
      reaped = true;
      if (drain_deadline == Clock::time_point{}) drain_deadline = now + std::chrono::seconds(5);
    }
    if (drain_deadline != Clock::time_point{} && now >= drain_deadline) break;
    pollfd p[2];
    int n = 0;
    int which[2];
    for (int i = 0; i < 2; ++i)
      if (fds[i] >= 0) {
        p[n] = {fds[i], POLLIN, 0};
        which[n++] = i;
      }
    const auto until = killed || reaped ? drain_deadline : deadline;
    const int wait_ms = int(std::max<int64_t>(
        1, std::min<int64_t>(100, std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count())));
    const int got = ::poll(p, nfds_t(n), wait_ms);
    if (got < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < n; ++k) {
      if (!(p[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[65536];
      const ssize_t m = ::read(p[k].fd, buf, sizeof buf);
      if (m > 0) sinks[which[k]]->append(buf, size_t(m));
      else if (m == 0 || (errno != EINTR && errno != EAGAIN)) closeFd(fds[which[k]]);
    }
  }
  closeFd(fds[0]);
  closeFd(fds[1]);
  if (!reaped) {
    // Wait for the child; it was either done writing or has been killed.
    while (true) {
      const pid_t w = ::waitpid(pid, &status, WNOHANG);
      if (w == pid) break;
      if (w < 0 && errno != EINTR) break;
      if (!killed && Clock::now() >= deadline) {
        ::kill(-pid, SIGKILL);
        ::kill(pid, SIGKILL);
        killed = true;
        r.timed_out = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  // Whatever is left of its process group goes too.
  ::kill(-pid, SIGKILL);
  r.seconds = secondsSince(t0);
  if (WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.term_signal = WTERMSIG(status);
  }
  return r;
}

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

bool readFile(const std::string& path, std::string& out) {
  out.clear();
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return !f.bad();
}

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/restyle-e2e-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) {
    tmpl = "/tmp/restyle-e2e-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) tmpl.clear();
  }
  path_ = tmpl;
}

TempDir::~TempDir() {
  if (!keep_ && !path_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
}

std::vector<std::string> TempDir::list() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(path_, ec)) names.push_back(e.path().filename().string());
  return names;
}

bool Xvfb::start(std::string& error) {
  stop();
  const std::string exe = findInPath("Xvfb");
  if (exe.empty()) {
    error = "Xvfb not found in PATH";
    return false;
  }
  for (int n = 90; n < 190; ++n) {
    const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
    const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n);
    if (fileExists(lock) || fileExists(sock)) continue;
    std::vector<std::string> argv = {exe, ":" + std::to_string(n), "-screen", "0", "1024x768x24", "-nolisten", "tcp"};
    std::vector<char*> cargv = cStrings(argv);
    const pid_t pid = ::fork();
    if (pid < 0) {
      error = std::string("fork: ") + std::strerror(errno);
      return false;
    }
    if (pid == 0) {
      ::setpgid(0, 0);
      const int null_fd = ::open("/dev/null", O_RDWR);
      if (null_fd >= 0) {
        ::dup2(null_fd, 0);
        ::dup2(null_fd, 1);
        ::dup2(null_fd, 2);
      }
      ::execve(exe.c_str(), cargv.data(), environ);
      ::_exit(127);
    }
    ::setpgid(pid, pid);
    const auto t0 = Clock::now();
    bool ready = false, died = false;
    while (secondsSince(t0) < 15.0) {
      int status;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        died = true;  // display taken meanwhile, or a broken server
        break;
      }
      std::string owner;
      if (fileExists(sock) && readFile(lock, owner) && std::atol(owner.c_str()) == long(pid)) {
        ready = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    if (ready) {
      pid_ = pid;
      number_ = n;
      return true;
    }
    if (!died) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      error = "Xvfb :" + std::to_string(n) + " did not come up within 15 s";
      return false;
    }
  }
  error = "no free X display number in 90..189";
  return false;
}

void Xvfb::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  const auto t0 = Clock::now();
  bool gone = false;
  while (secondsSince(t0) < 5.0) {
    const pid_t w = ::waitpid(pid_, nullptr, WNOHANG);
    if (w == pid_ || (w < 0 && errno == ECHILD)) {
      gone = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!gone) {
    ::kill(-pid_, SIGKILL);
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  pid_ = -1;
  number_ = -1;
}

void SuiteXvfb::start(const std::vector<std::string>& programs) {
  std::vector<std::string> needed = {"Xvfb"};
  needed.insert(needed.end(), programs.begin(), programs.end());
  for (const std::string& p : needed)
    if (findInPath(p).empty()) {
      skip = p + " is not installed";
      return;
    }
  server = std::make_unique<Xvfb>();
  std::string error;
  if (!server->start(error)) failure = "cannot start Xvfb: " + error;
}

}  // namespace restyle::e2e
