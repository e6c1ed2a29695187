// Fault injection: whatever fails inside restyle, the program's output is
// byte for byte what it is without the layer, and restyle says so in one
// line. restyle-demo (OSMesa, 320x240, 3 frames) writes its last frame as
// PNG; it runs once with no layer, then under `restyle run --present
// inplace --style toon` with:
//   - RESTYLE_FAULT=device: Vulkan device creation fails;
//   - RESTYLE_FAULT=pipeline: the style's pipelines fail to build;
//   - RESTYLE_FAULT=render: the first frame's render fails (device lost);
//   - RESTYLE_MAX_VERTICES=10: every frame is over the size cap.
// Each time the PNG must be identical to the program's own, the program
// must exit 0, and stderr must hold exactly one "restyle:" line about the
// fallback (for the cap, the layer's line about frames not recorded).
#include <gtest/gtest.h>

#include <cstdlib>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/e2e/process.h"

namespace restyle::e2e {
namespace {

constexpr double kTimeout = 30.0;

// The build's child environment, without stray injected faults or caps
// from the caller's environment.
std::vector<EnvVar> faultTestEnvironment() {
  std::vector<EnvVar> env = testEnvironment();
  env.push_back({"RESTYLE_FAULT", std::nullopt});
  env.push_back({"RESTYLE_MAX_VERTICES", std::nullopt});
  return env;
}

std::vector<std::string> linesContaining(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("restyle: ", 0) == 0 && line.find(what) != std::string::npos) out.push_back(line);
  return out;
}

struct Fault {
  const char* name;
  EnvVar var;
  const char* line;   // what the one fallback line says
  const char* cause;  // the cause, named in exactly one line (the same one or the line before)
  bool started;       // the presenter started (and said so) before the failure
};

void PrintTo(const Fault& f, std::ostream* os) { *os << f.name; }

class FaultE2E : public ::testing::TestWithParam<Fault> {
 protected:
  void SetUp() override {
    ASSERT_FALSE(tmp_.path().empty());
    ASSERT_TRUE(fileExists(binPath("restyle"))) << binPath("restyle") << " is not built";
  }
  void TearDown() override {
    if (HasFailure()) {
      tmp_.keep();
      std::printf("restyle fault e2e: files kept in %s\n", tmp_.path().c_str());
    }
  }
  std::vector<std::string> demo(const std::string& png) const {
    return {binPath("restyle-demo"), "--size", "320x240", "--frames", "3", "--out", png};
  }
  TempDir tmp_;
};

TEST_P(FaultE2E, ProgramOutputIsByteIdenticalToPassthrough) {
  const Fault& f = GetParam();
  const std::string own_png = tmp_.file("own.png"), faulty_png = tmp_.file("faulty.png");
  const ProcResult own = run(demo(own_png), faultTestEnvironment(), kTimeout);
  ASSERT_TRUE(own.ok()) << own.describe() << "\n" << own.err;

  std::vector<EnvVar> env = faultTestEnvironment();
  env.push_back(f.var);
  std::vector<std::string> args = {binPath("restyle"), "run", "--present", "inplace", "--style", "toon", "--"};
  const std::vector<std::string> program = demo(faulty_png);
  args.insert(args.end(), program.begin(), program.end());
  const ProcResult r = run(args, env, kTimeout);
  ASSERT_TRUE(r.ok()) << "the program must keep running: " << r.describe() << "\nstderr:\n" << r.err;

  std::string a, b;
  ASSERT_TRUE(readFile(own_png, a)) << own_png;
  ASSERT_TRUE(readFile(faulty_png, b)) << faulty_png << " was not written";
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "the program's PNG differs from its own without the layer";

  const std::vector<std::string> lines = linesContaining(r.err, f.line);
  EXPECT_EQ(lines.size(), 1u) << "one line with \"" << f.line << "\"; stderr:\n" << r.err;
  EXPECT_EQ(linesContaining(r.err, f.cause).size(), 1u) << "one line naming " << f.cause << "; stderr:\n" << r.err;
  EXPECT_EQ(linesContaining(r.err, "style toon on").size(), f.started ? 1u : 0u) << r.err;
}

constexpr const char* kFallback = "passing the program's rendering through";

INSTANTIATE_TEST_SUITE_P(
    Faults, FaultE2E,
    ::testing::Values(Fault{"device", {"RESTYLE_FAULT", "device"}, kFallback, "RESTYLE_FAULT=device", false},
                      Fault{"pipeline", {"RESTYLE_FAULT", "pipeline"}, kFallback, "RESTYLE_FAULT=pipeline", false},
                      Fault{"render", {"RESTYLE_FAULT", "render"}, kFallback, "RESTYLE_FAULT=render", true},
                      Fault{"frame_cap", {"RESTYLE_MAX_VERTICES", "10"}, "RESTYLE_MAX_VERTICES", "not recorded",
                            false}),
    [](const ::testing::TestParamInfo<Fault>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace restyle::e2e
