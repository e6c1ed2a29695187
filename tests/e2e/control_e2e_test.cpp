// End-to-end tests of `restyle ctl` and the layer's control socket
// (intercept/control.h): glxgears runs under a private Xvfb with `restyle run
// --present headless --style toon --stats ...`, a private XDG_RUNTIME_DIR,
// and the tests talk to it with the built `restyle ctl` and with raw
// requests on its socket:
//   - status shows the running style, pid and socket; --pid finds it too;
//   - `ctl style wireframe` switches: every image after the reply is
//     wireframe (stats lines and pixels);
//   - params: a known one is set, an unknown one is an error reply (exit 1);
//   - a style file with an unknown key: exit 1 with "file:line:", and the
//     frames keep coming in the old style;
//   - malformed raw requests (garbage, unknown cmd, missing and wrongly typed
//     fields, deep nesting, a 100 KiB line) each get {"ok":false,...} and the
//     status is unchanged;
//   - the socket is 0600 in a 0700 directory, and another uid is refused
//     (as root: a child that becomes nobody; skipped otherwise);
//   - `ctl capture` (relative path) writes a loadable one-frame capture;
//   - enable off/on; no program, several programs and stale sockets.
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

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

extern char** environ;

namespace restyle::e2e {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kTimeout = 30.0;  // hard limit for every child, seconds

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(line);
  return out;
}

// Polls until pred() holds or timeout_s passes.
bool waitFor(const std::function<bool()>& pred, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pred();
}

// A child running in the background (its own process group), output to files.
class Background {
 public:
  ~Background() { stop(); }
  bool start(const std::vector<std::string>& argv, const std::vector<EnvVar>& changes, const std::string& log) {
    std::vector<std::string> env;
    auto nameOf = [](const std::string& kv) { return kv.substr(0, kv.find('=')); };
    for (char** e = environ; e && *e; ++e)
      if (nameOf(*e) != "LD_PRELOAD" && nameOf(*e) != "DISPLAY") env.emplace_back(*e);
    for (const EnvVar& c : changes) {
      std::erase_if(env, [&](const std::string& kv) { return nameOf(kv) == c.name; });
      if (c.value) env.push_back(c.name + "=" + *c.value);
    }
    std::vector<std::string> args = argv;
    std::vector<char*> cargv, cenv;
    for (auto& s : args) cargv.push_back(s.data());
    cargv.push_back(nullptr);
    for (auto& s : env) cenv.push_back(s.data());
    cenv.push_back(nullptr);
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out < 0) return false;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (null_fd >= 0) ::dup2(null_fd, 0);
      ::dup2(out, 1);
      ::dup2(out, 2);
      ::execve(cargv[0], cargv.data(), cenv.data());
      ::_exit(127);
    }
    ::close(out);
    if (pid_ > 0) ::setpgid(pid_, pid_);
    return pid_ > 0;
  }
  bool alive() {
    if (pid_ <= 0) return false;
    int status;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  // SIGTERM (restyle forwards it to the program), SIGKILL after 10 s.
  void stop(pid_t program = -1) {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (!waitFor([&] { return !alive(); }, 10.0)) {
      if (program > 0) ::kill(-program, SIGKILL);
      ::kill(-pid_, SIGKILL);
      int status;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }

 private:
  pid_t pid_ = -1;
};

// A connection to a control socket, for raw requests.
class Conn {
 public:
  explicit Conn(const std::string& path) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      error_ = std::strerror(errno);
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~Conn() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  void endInput() { ::shutdown(fd_, SHUT_WR); }
  const std::string& error() const { return error_; }
  // Sends text as is and reads one reply line (empty on timeout or EOF).
  std::string request(const std::string& text, double timeout_s = 15.0) {
    for (size_t off = 0; off < text.size();) {
      const ssize_t n = ::send(fd_, text.data() + off, text.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return "";
      off += size_t(n);
    }
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const size_t nl = buf_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) return "";
      pollfd p = {fd_, POLLIN, 0};
      if (::poll(&p, 1, int(left)) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return "";
      buf_.append(chunk, size_t(n));
    }
  }

 private:
  int fd_ = -1;
  std::string buf_, error_;
};

class ControlE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { x_.start({"glxgears"}); }
  static void TearDownTestSuite() { x_.stop(); }

  void SetUp() override {
    ASSERT_FALSE(tmp_.path().empty()) << "cannot create a temporary directory";
    ASSERT_TRUE(fileExists(cliPath())) << cliPath() << " is not built";
    if (needsX() && !x_.skip.empty()) GTEST_SKIP() << x_.skip;
    if (needsX()) {
      ASSERT_TRUE(x_.failure.empty()) << x_.failure;
    }
    runtime_ = tmp_.file("run");
    ASSERT_EQ(::mkdir(runtime_.c_str(), 0700), 0);
    ::chmod(tmp_.path().c_str(), 0755);  // nobody may reach run/ (itself 0700) for the other-user test
  }
  void TearDown() override {
    program_.stop(pid_);
    if (HasFailure()) {
      std::string log;
      readFile(tmp_.file("run.log"), log);
      std::printf("restyle run's output:\n%s\n", log.c_str());
      tmp_.keep();
      std::printf("restyle control e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }

  virtual bool needsX() const { return true; }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    if (x_.running()) e.push_back({"DISPLAY", x_.display()});
    e.push_back({"XDG_RUNTIME_DIR", runtime_});
    return e;
  }
  std::string socketDir() const { return runtime_ + "/restyle"; }
  std::string statsPath() const { return tmp_.file("out/s.jsonl"); }

  // Starts glxgears under restyle run and waits for its socket.
  void startProgram(const std::string& style = "toon", std::vector<std::string> program = {}) {
    const std::string out = tmp_.file("out");
    if (program.empty()) program = {findInPath("glxgears")};
    std::vector<std::string> argv = {cliPath(), "run", "--present", "headless", "--style", style, "--out", out,
                                     "--stats", statsPath(), "--"};
    argv.insert(argv.end(), program.begin(), program.end());
    ASSERT_TRUE(program_.start(argv, env(), tmp_.file("run.log")));
    ASSERT_TRUE(waitFor(
        [&] {
          std::error_code ec;
          for (const auto& e : fs::directory_iterator(socketDir(), ec)) {
            const std::string name = e.path().filename().string();
            if (name.ends_with(".sock")) {
              socket_ = e.path().string();
              pid_ = pid_t(std::stol(name));
              return true;
            }
          }
          return !program_.alive();
        },
        20.0));
    ASSERT_FALSE(socket_.empty()) << "no control socket in " << socketDir();
    // A first image, so that the status has the style's params.
    ASSERT_TRUE(waitFor([&] { return statsLines().size() >= 1; }, 20.0)) << "no frame drawn";
  }

  ProcResult ctl(std::vector<std::string> args) const {
    args.insert(args.begin(), {cliPath(), "ctl"});
    return run(args, env(), kTimeout);
  }
  std::vector<json> statsLines() const {
    std::string text;
    readFile(statsPath(), text);
    // The last line may be half written.
    if (!text.empty() && text.back() != '\n') text.erase(text.find_last_of('\n') + 1);
    std::vector<json> out;
    for (const std::string& l : splitLines(text)) out.push_back(json::parse(l, nullptr, false));
    return out;
  }
  json status() {
    const ProcResult r = ctl({"status"});
    EXPECT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
    return json::parse(r.out, nullptr, false);
  }
  // Waits for more images and returns the lines after the first `from`.
  std::vector<json> linesAfter(size_t from, size_t more) {
    std::vector<json> lines;
    waitFor(
        [&] {
          lines = statsLines();
          return lines.size() >= from + more;
        },
        20.0);
    EXPECT_GE(lines.size(), from + more) << "the frames stopped coming";
    return std::vector<json>(lines.begin() + long(std::min(from, lines.size())), lines.end());
  }

  TempDir tmp_;
  std::string runtime_, socket_;
  pid_t pid_ = -1;
  Background program_;
  static SuiteXvfb x_;
};
SuiteXvfb ControlE2E::x_;

TEST_F(ControlE2E, StatusShowsTheRunningStyle) {
  startProgram();
  const json s = status();
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("ok", false), true);
  EXPECT_EQ(s.value("style", ""), "toon");
  EXPECT_EQ(s.value("mode", ""), "headless");
  EXPECT_EQ(s.value("enabled", false), true);
  EXPECT_EQ(s.value("pid", 0), pid_);
  EXPECT_EQ(s.value("socket", ""), socket_);
  EXPECT_GT(s.value("frames", 0), 0);
  EXPECT_TRUE(s.contains("fps"));
  ASSERT_TRUE(s.contains("params") && s["params"].is_object());
  EXPECT_TRUE(s["params"].contains("line_width"));
  EXPECT_TRUE(s.contains("frame") && s["frame"].contains("triangles"));
  // --pid, before or after the command.
  ProcResult r = ctl({"--pid", std::to_string(pid_), "status"});
  EXPECT_TRUE(r.ok()) << r.err;
  r = ctl({"status", "--pid", std::to_string(pid_)});
  EXPECT_TRUE(r.ok()) << r.err;
  r = ctl({"--pid", "999999999", "status"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no restyle control socket for pid 999999999"), std::string::npos) << r.err;
  // Usage errors: exit 2.
  EXPECT_EQ(ctl({}).exit_code, 2);
  EXPECT_EQ(ctl({"bogus"}).exit_code, 2);
  EXPECT_EQ(ctl({"enable", "maybe"}).exit_code, 2);
  EXPECT_EQ(ctl({"param", "line_width", "1", "2", "3", "4", "5"}).exit_code, 2);
  EXPECT_EQ(ctl({"param", "line_width", "wide"}).exit_code, 2);
}

TEST_F(ControlE2E, StyleSwitchChangesTheNextFrame) {
  startProgram();
  ASSERT_EQ(statsLines().front().value("style", ""), "toon");
  const ProcResult r = ctl({"style", "wireframe"});
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const json reply = json::parse(r.out, nullptr, false);
  EXPECT_EQ(reply.value("style", ""), "wireframe") << r.out;
  EXPECT_FALSE(reply.contains("pending")) << "frames are coming: the reply waits for the switch: " << r.out;
  // Every image drawn after the reply is wireframe.
  const size_t before = statsLines().size();
  const std::vector<json> after = linesAfter(before, 3);
  ASSERT_FALSE(after.empty());
  for (const json& j : after) EXPECT_EQ(j.value("style", ""), "wireframe") << j.dump().substr(0, 200);
  // And looks it: dark lines on white, none of toon's red gear.
  const std::string image = tmp_.file("out/" + after.front().value("image", ""));
  vk::Pixels px;
  std::string error;
  ASSERT_TRUE(vk::readPng(image, px, error)) << image << ": " << error;
  uint64_t red = 0, dark = 0;
  for (size_t i = 0; i + 3 < px.rgba.size(); i += 4) {
    const int cr = px.rgba[i], cg = px.rgba[i + 1], cb = px.rgba[i + 2];
    if (cr >= 100 && 2 * cg < cr && 2 * cb < cr) ++red;
    if (cr < 80 && cg < 80 && cb < 80) ++dark;
  }
  const uint64_t total = uint64_t(px.width) * px.height;
  EXPECT_LT(red, total / 200) << image << ": toon's red gear is gone";
  EXPECT_GT(dark, total / 100) << image << ": wireframe lines";
  EXPECT_EQ(status().value("style", ""), "wireframe");
  // Back by file path, relative to ctl's directory.
  const ProcResult back = run({"/bin/sh", "-c", "cd " + std::string(RESTYLE_SOURCE_DIR) + " && exec " + cliPath() +
                                                    " ctl style styles/toon.toml"},
                              env(), kTimeout);
  EXPECT_TRUE(back.ok()) << back.describe() << "\n" << back.err;
  EXPECT_EQ(status().value("style", ""), "toon");
}

TEST_F(ControlE2E, ParamsAreSetAndUnknownOnesRefused) {
  startProgram();
  ProcResult r = ctl({"param", "line_width", "4"});
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  json reply = json::parse(r.out, nullptr, false);
  EXPECT_EQ(reply.value("param", ""), "line_width");
  ASSERT_TRUE(reply.contains("value") && reply["value"].is_array());
  EXPECT_EQ(reply["value"][0], 4.0);
  r = ctl({"param", "ink", "1", "0", "0"});  // a colour: alpha keeps its value
  ASSERT_TRUE(r.ok()) << r.err;
  reply = json::parse(r.out, nullptr, false);
  EXPECT_EQ(reply["value"], json::parse("[1.0, 0.0, 0.0, 1.0]")) << r.out;
  r = ctl({"param", "show_creases", "false"});
  EXPECT_TRUE(r.ok()) << r.err;
  r = ctl({"param", "no_such_param", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.describe();
  EXPECT_NE(r.err.find("no param 'no_such_param'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line_width"), std::string::npos) << "the reply lists the style's params: " << r.err;
  // Frames keep coming.
  linesAfter(statsLines().size(), 2);
}

TEST_F(ControlE2E, BrokenStyleFileIsReportedAndTheOldStyleStays) {
  startProgram();
  std::string toon;
  ASSERT_TRUE(readFile(std::string(RESTYLE_SOURCE_DIR) + "/styles/toon.toml", toon));
  // An unknown key on line 4 of an otherwise good copy.
  const size_t third = toon.find('\n', toon.find('\n', toon.find('\n') + 1) + 1);
  toon.insert(third + 1, "shininess = 3\n");
  const std::string bad = tmp_.file("bad.toml");
  std::ofstream(bad) << toon;
  const json before = status();
  const ProcResult r = ctl({"style", bad});
  EXPECT_EQ(r.exit_code, 1) << r.describe() << "\n" << r.out;
  EXPECT_NE(r.err.find(bad + ":4: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("shininess"), std::string::npos) << r.err;
  // A missing file and a made-up name: refused too.
  ProcResult missing = ctl({"style", tmp_.file("missing.toml")});
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  missing = ctl({"style", "no-such-style"});
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  EXPECT_NE(missing.err.find("no style 'no-such-style'"), std::string::npos) << missing.err;
  for (const json& j : linesAfter(statsLines().size(), 3)) EXPECT_EQ(j.value("style", ""), "toon");
  const json after = status();
  EXPECT_EQ(after.value("style", ""), "toon");
  EXPECT_EQ(after.value("last_error", ""), before.value("last_error", ""));
}

TEST_F(ControlE2E, MalformedRequestsGetAnErrorAndChangeNothing) {
  startProgram();
  Conn c(socket_);
  ASSERT_TRUE(c.ok()) << c.error();
  const json before = json::parse(c.request("{\"cmd\":\"status\"}\n"), nullptr, false);
  ASSERT_EQ(before.value("ok", false), true) << before.dump();
  const std::vector<std::string> bad = {
      "garbage\n",
      "{\"cmd\":\"nope\"}\n",
      "{\"cmd\":\"style\"}\n",
      "{\"cmd\":\"style\",\"name\":5}\n",
      "{\"cmd\":\"style\",\"name\":\"\"}\n",
      "{\"cmd\":\"style\",\"name\":\"wireframe\",\"extra\":1}\n",
      "{\"cmd\":\"param\",\"name\":\"line_width\"}\n",
      "{\"cmd\":\"param\",\"name\":\"line_width\",\"value\":\"wide\"}\n",
      "{\"cmd\":\"param\",\"name\":\"line_width\",\"value\":[1,2,3,4,5]}\n",
      "{\"cmd\":\"param\",\"name\":\"line_width\",\"value\":[]}\n",
      "{\"cmd\":\"capture\",\"path\":\"relative.rsf\"}\n",
      "{\"cmd\":\"capture\",\"path\":\"/no/such/dir/x.rsf\"}\n",
      "{\"cmd\":\"enable\",\"on\":\"yes\"}\n",
      "{\"cmd\":\"enable\"}\n",
      "{\"cmd\":7}\n",
      "{\"name\":\"toon\"}\n",
      "[\"style\",\"wireframe\"]\n",
      "\"status\"\n",
      "{\"cmd\":\"status\"\n",
      std::string(1000, '[') + std::string(1000, ']') + "\n",
      "{\"cmd\":\"style\",\"name\":\"" + std::string(100 * 1024, 'w') + "\"}\n",
      std::string(100 * 1024, 'x') + "\n",
  };
  for (const std::string& text : bad) {
    SCOPED_TRACE(text.substr(0, 60));
    const std::string line = c.request(text);
    const json reply = json::parse(line, nullptr, false);
    ASSERT_TRUE(reply.is_object()) << "reply: " << line;
    EXPECT_EQ(reply.value("ok", true), false) << line;
    EXPECT_FALSE(reply.value("error", "").empty()) << line;
  }
  // The same connection still works, and nothing changed.
  const json after = json::parse(c.request("{\"cmd\":\"status\"}\n"), nullptr, false);
  ASSERT_EQ(after.value("ok", false), true) << after.dump();
  for (const char* k : {"style", "style_file", "enabled", "failed", "last_error", "params", "mode"})
    EXPECT_EQ(after[k], before[k]) << k;
  EXPECT_GE(after.value("frames", 0), before.value("frames", 0));
  for (const json& j : linesAfter(statsLines().size(), 2)) EXPECT_EQ(j.value("style", ""), "toon");
  // A request without its newline, then end of input: still answered.
  Conn last(socket_);
  ASSERT_TRUE(last.ok());
  ASSERT_EQ(last.request("{\"cmd\":\"status\"}", 0.2), "") << "no reply before the line ends";
  last.endInput();
  EXPECT_EQ(json::parse(last.request(""), nullptr, false).value("ok", false), true);
}

TEST_F(ControlE2E, SocketIsPrivate) {
  startProgram();
  struct stat st {};
  ASSERT_EQ(::lstat(socket_.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(st.st_uid, ::getuid());
  EXPECT_EQ(fs::path(socket_).filename().string(), std::to_string(pid_) + ".sock");
  ASSERT_EQ(::lstat(socketDir().c_str(), &st), 0);
  EXPECT_TRUE(S_ISDIR(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_EQ(st.st_uid, ::getuid());
}

// The child's side of OtherUserIsRefused: becomes uid/gid 65534 (nobody),
// then connects (expected: the filesystem refuses), then, with
// CAP_DAC_OVERRIDE back in its effective set so that it reaches the
// socket, connects again: the server must refuse by SO_PEERCRED. Writes
// "<errno of the first connect> <reply line>" to fd.
[[noreturn]] void otherUserChild(const std::string& socket, int fd) {
  auto report = [&](const std::string& s) {
    (void)!::write(fd, s.data(), s.size());
    ::_exit(0);
  };
  if (::prctl(PR_SET_KEEPCAPS, 1) != 0) report("setup prctl");
  if (::setgroups(0, nullptr) != 0 || ::setresgid(65534, 65534, 65534) != 0 || ::setresuid(65534, 65534, 65534) != 0)
    report("setup setuid");
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", socket.c_str());
  int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  const int first = ::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 ? 0 : errno;
  ::close(s);
  __user_cap_header_struct h{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct d[2]{};
  if (::syscall(SYS_capget, &h, d) != 0) report("setup capget");
  d[0].effective |= 1u << CAP_DAC_OVERRIDE;
  if (::syscall(SYS_capset, &h, d) != 0) report("setup capset");
  s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    report(std::to_string(first) + " connect: " + std::strerror(errno));
  const char req[] = "{\"cmd\":\"enable\",\"on\":false}\n";
  (void)!::send(s, req, sizeof req - 1, MSG_NOSIGNAL);
  std::string line;
  char c;
  pollfd p = {s, POLLIN, 0};
  while (::poll(&p, 1, 10000) > 0 && ::read(s, &c, 1) == 1 && c != '\n') line += c;
  report(std::to_string(first) + " " + line);
  ::_exit(0);
}

TEST_F(ControlE2E, OtherUserIsRefused) {
  if (::getuid() != 0) GTEST_SKIP() << "needs root to run a client as another user";
  startProgram();
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    otherUserChild(socket_, fds[1]);
  }
  ::close(fds[1]);
  std::string said;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) said.append(buf, size_t(n));
  ::close(fds[0]);
  int child_status = 0;
  ::waitpid(child, &child_status, 0);
  if (said.rfind("setup", 0) == 0) GTEST_SKIP() << "cannot become another user here: " << said;
  const size_t sp = said.find(' ');
  ASSERT_NE(sp, std::string::npos) << said;
  EXPECT_EQ(std::stoi(said.substr(0, sp)), EACCES) << "the 0700 directory and 0600 socket keep other users out";
  const json reply = json::parse(said.substr(sp + 1), nullptr, false);
  ASSERT_TRUE(reply.is_object()) << said;
  EXPECT_EQ(reply.value("ok", true), false);
  EXPECT_NE(reply.value("error", "").find("refused: uid 65534"), std::string::npos) << said;
  EXPECT_EQ(status().value("enabled", false), true) << "the refused request changed nothing";
}

TEST_F(ControlE2E, CaptureWritesALoadableFile) {
  startProgram();
  // A relative path is made absolute by ctl (its directory, not the program's).
  const ProcResult r =
      run({"/bin/sh", "-c", "cd " + tmp_.path() + " && exec " + cliPath() + " ctl capture grab.rsf"}, env(), kTimeout);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const std::string rsf = tmp_.file("grab.rsf");
  EXPECT_EQ(json::parse(r.out, nullptr, false).value("path", ""), rsf) << r.out;
  // The reply comes once the file is written.
  std::vector<scene::Stream> frames;
  std::string error;
  ASSERT_TRUE(scene::loadCapture(rsf, frames, error)) << error;
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_GT(frames[0].batches.size(), 0u);
  // Over an existing file: replaced by a later frame.
  const ProcResult again = ctl({"capture", rsf});
  ASSERT_TRUE(again.ok()) << again.err;
  std::vector<scene::Stream> later;
  ASSERT_TRUE(scene::loadCapture(rsf, later, error)) << error;
  ASSERT_EQ(later.size(), 1u);
  EXPECT_GT(later[0].frame, frames[0].frame);
}

TEST_F(ControlE2E, EnableOffStopsTheImagesAndOnResumesThem) {
  startProgram();
  ProcResult r = ctl({"enable", "off"});
  ASSERT_TRUE(r.ok()) << r.err;
  ASSERT_TRUE(waitFor([&] { return status().value("enabled", true) == false; }, 10.0));
  // No image once it is off (one may have been on its way).
  const size_t off = statsLines().size();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_LE(statsLines().size(), off + 1);
  r = ctl({"enable", "on"});
  ASSERT_TRUE(r.ok()) << r.err;
  linesAfter(statsLines().size(), 2);
  EXPECT_EQ(status().value("enabled", false), true);
}

TEST_F(ControlE2E, NoProgramSeveralProgramsAndStaleSockets) {
  // None yet.
  ProcResult r = ctl({"status"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.err.find("no program is running under restyle"), std::string::npos) << r.err;
  // A stale socket (its process is gone) is ignored and removed.
  ASSERT_EQ(::mkdir(socketDir().c_str(), 0700), 0);
  const std::string stale = socketDir() + "/4194000.sock";  // above any pid in use here
  {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", stale.c_str());
    const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(s);
  }
  ASSERT_TRUE(::kill(4194000, 0) != 0 && errno == ESRCH);
  r = ctl({"status"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fileExists(stale)) << "ctl removes sockets of processes that are gone";
  // One program: found without --pid.
  startProgram();
  EXPECT_EQ(status().value("pid", 0), pid_);
  // Two: ctl lists them and asks for --pid.
  Background second;
  ASSERT_TRUE(second.start({cliPath(), "run", "--present", "headless", "--style", "wireframe", "--out",
                            tmp_.file("out2"), "--", findInPath("glxgears")},
                           env(), tmp_.file("run2.log")));
  pid_t second_pid = -1;
  ASSERT_TRUE(waitFor(
      [&] {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(socketDir(), ec))
          if (e.path().string() != socket_ && e.path().filename().string().ends_with(".sock"))
            second_pid = pid_t(std::stol(e.path().filename().string()));
        return second_pid > 0;
      },
      20.0));
  r = ctl({"status"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("2 programs are running under restyle"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--pid " + std::to_string(pid_)), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--pid " + std::to_string(second_pid)), std::string::npos) << r.err;
  r = ctl({"--pid", std::to_string(second_pid), "status"});
  ASSERT_TRUE(r.ok()) << r.err;
  const json s = json::parse(r.out, nullptr, false);
  EXPECT_EQ(s.value("pid", 0), second_pid);
  second.stop(second_pid);
}

// A program that forks (no exec) while it is served: the child has no
// server, and its exit leaves the parent's socket in place and answering.
// OSMesa, no X.
class ControlForkE2E : public ControlE2E {
 protected:
  bool needsX() const override { return false; }
};

TEST_F(ControlForkE2E, ForkedChildLeavesTheParentsSocketAlone) {
  startProgram("toon", {binPath("app_fork_loop"), tmp_.file("fork.ppm")});
  std::string log;
  ASSERT_TRUE(waitFor(
      [&] {
        readFile(tmp_.file("run.log"), log);
        return log.find("child exited") != std::string::npos;
      },
      20.0))
      << log;
  const size_t at = log.find("forked ");
  ASSERT_NE(at, std::string::npos) << log;
  const long child = std::stol(log.substr(at + 7));
  EXPECT_TRUE(fileExists(socket_)) << "the child's exit removed the parent's socket";
  EXPECT_FALSE(fileExists(socketDir() + "/" + std::to_string(child) + ".sock")) << "the child serves no socket";
  const json s = status();
  EXPECT_EQ(s.value("pid", 0), pid_);
  EXPECT_EQ(s.value("style", ""), "toon");
  const ProcResult r = ctl({"style", "wireframe"});
  EXPECT_TRUE(r.ok()) << r.err;
  for (const json& j : linesAfter(statsLines().size(), 2)) EXPECT_EQ(j.value("style", ""), "wireframe");
}

}  // namespace
}  // namespace restyle::e2e
