// Helpers for the end-to-end tests: running a child process with a hard
// timeout, temporary directories, files, and a private Xvfb server.
#pragma once

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace restyle::e2e {

// One change to the environment a child inherits: set (value) or remove (nullopt).
struct EnvVar {
  std::string name;
  std::optional<std::string> value;
};

struct ProcResult {
  bool started = false;    // false when fork/exec failed (error in err)
  bool exited = false;     // exited normally (exit_code valid)
  int exit_code = -1;
  int term_signal = 0;     // the signal that ended it, when !exited
  bool timed_out = false;  // killed because it ran past the timeout
  double seconds = 0;      // wall time until it ended
  std::string out, err;    // everything it wrote to stdout and stderr
  // "exit 0", "signal 9 (timed out after 30 s)", ... for messages.
  std::string describe() const;
  bool ok() const { return started && exited && exit_code == 0 && !timed_out; }
};

// Runs argv[0] (a path; looked up in PATH when it has no '/') with argv,
// stdin from /dev/null, stdout and stderr captured, in its own process group.
// The child inherits this process's environment minus LD_PRELOAD and
// DISPLAY, then env is applied in order. If it runs longer than timeout_s
// the whole process group is killed with SIGKILL and timed_out is set.
ProcResult run(const std::vector<std::string>& argv, const std::vector<EnvVar>& env = {},
               double timeout_s = 30.0);

// The full path of an executable found in PATH, or "" when there is none.
std::string findInPath(const std::string& name);

bool fileExists(const std::string& path);
// Reads a whole file; false (and out empty) when it cannot be read.
bool readFile(const std::string& path, std::string& out);

// The build's programs: bin/NAME of the build tree (RESTYLE_BIN_DIR), and
// the restyle CLI.
std::string binPath(const std::string& name);
std::string cliPath();

// The environment the build asks every child to get (RESTYLE_E2E_CHILD_ENV:
// the test environment of tests/CMakeLists.txt), plus ASan options in
// sanitizer builds.
std::vector<EnvVar> testEnvironment();

// A child that runs while the test looks (an interactive program under
// restyle): stdout and stderr to DIR/child.out and DIR/child.err, stdin from
// /dev/null, its own process group, this process's environment minus
// LD_PRELOAD and DISPLAY with env applied. Stopped (SIGTERM, then SIGKILL)
// when destroyed.
class Child {
 public:
  ~Child() { stop(2.0); }
  bool start(const std::vector<std::string>& argv, const std::vector<EnvVar>& env, const std::string& dir);
  // Waits for it to end by itself; false on timeout.
  bool wait(double timeout_s);
  // SIGTERM (restyle passes it to the program), SIGKILL after grace_s.
  void stop(double grace_s);
  int exitCode() const;
  std::string out() const;
  std::string err() const;

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  std::string out_, err_;
};

// A fresh directory under $TMPDIR (or /tmp), removed with its contents on
// destruction unless keep() was called.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  void keep() { keep_ = true; }
  // Names of the entries of the directory.
  std::vector<std::string> list() const;

 private:
  std::string path_;
  bool keep_ = false;
};

// A private X server: `Xvfb :N -screen 0 1024x768x24 -nolisten tcp` on the
// first free display number from 90, retrying on the next number when
// another server takes one first. Ready once its socket /tmp/.X11-unix/XN
// exists and the display's lock file names our server's pid.
class Xvfb {
 public:
  Xvfb() = default;
  ~Xvfb() { stop(); }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;

  bool start(std::string& error);
  void stop();
  bool running() const { return pid_ > 0; }
  // ":N"
  std::string display() const { return ":" + std::to_string(number_); }

 private:
  pid_t pid_ = -1;
  int number_ = -1;
};

// One Xvfb for a whole test suite, started in SetUpTestSuite: skip says why
// the suite cannot run here (Xvfb or a program it needs is not installed),
// failure why the server did not start; both empty when it runs.
struct SuiteXvfb {
  std::unique_ptr<Xvfb> server;
  std::string skip, failure;
  // Starts the server, unless Xvfb or one of programs is not in PATH.
  void start(const std::vector<std::string>& programs = {});
  void stop() { server.reset(); }
  bool running() const { return server && server->running(); }
  std::string display() const { return server ? server->display() : std::string(); }
};

}  // namespace restyle::e2e
