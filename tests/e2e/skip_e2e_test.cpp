// End-to-end tests of `restyle run --skip-app-draws` (intercept/skip.h).
//   - overlay under a private Xvfb, app_skip_read reading its back buffer
//     with glReadPixels: every frame, or only at chosen frames. Each read
//     must see exactly the pixels (and the GL state) it sees without the
//     layer, except the one documented case: the read that stops skipping,
//     after skipping engaged, misses the geometry skipped before it in its
//     frame. The read stops skipping with one log line.
//   - a program that never reads gets its draws skipped (the counters of
//     the stats lines, which `restyle ctl status` shows too), and GL state
//     it reads back (current colour, normal, shade model set inside a
//     skipped display list; glGetError) is its own.
//   - inplace on restyle-demo (OSMesa): the buffer shows the same styled
//     image, byte for byte, with and without --skip-app-draws.
//   - the overlay's mailbox (present.cpp): with restyle slower than the
//     program (RESTYLE_FAULT=slow), the program never waits; each frame is
//     either drawn or replaced by a newer one, and the last is drawn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/e2e/process.h"

namespace restyle::e2e {
namespace {

constexpr double kTimeout = 60.0;
constexpr int kWarmup = 30;  // skip::kWarmupFrames

// "frame F hash ..." lines of app_skip_read, by frame.
std::map<int, std::string> readsOf(const std::string& out) {
  std::map<int, std::string> r;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    int f = 0;
    if (std::sscanf(line.c_str(), "frame %d ", &f) == 1) r[f] = line;
  }
  return r;
}

// The last stats line (JSON) of a run.
nlohmann::json lastStats(const std::string& path) {
  std::string text;
  if (!readFile(path, text)) return {};
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? nlohmann::json() : nlohmann::json::parse(last, nullptr, false);
}

class SkipE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { x_.start(); }
  static void TearDownTestSuite() { x_.stop(); }
  void SetUp() override {
    if (!x_.skip.empty()) GTEST_SKIP() << x_.skip;
    ASSERT_TRUE(x_.failure.empty()) << x_.failure;
    ASSERT_FALSE(tmp_.path().empty());
  }
  void TearDown() override {
    if (HasFailure()) tmp_.keep();
  }
  std::vector<EnvVar> env() const {
    std::vector<EnvVar> e = testEnvironment();
    e.push_back({"DISPLAY", x_.display()});
    return e;
  }
  ProcResult native(const std::vector<std::string>& argv) const { return run(argv, env(), kTimeout); }
  // restyle run --present MODE --style toon [--skip-app-draws] --stats FILE -- argv
  ProcResult restyled(const std::string& mode, bool skip, const std::vector<std::string>& argv,
                      const std::string& stats) const {
    std::vector<std::string> a = {binPath("restyle"), "run", "--present", mode, "--style", "toon", "--stats", stats};
    if (skip) a.push_back("--skip-app-draws");
    a.push_back("--");
    a.insert(a.end(), argv.begin(), argv.end());
    return run(a, env(), kTimeout);
  }
  std::vector<std::string> app(int frames, const std::string& spec) const {
    return {binPath("app_skip_read"), std::to_string(frames), spec};
  }

  static SuiteXvfb x_;
  TempDir tmp_;
};
SuiteXvfb SkipE2E::x_;

TEST_F(SkipE2E, ReadingEveryFrameSeesItsOwnPixelsAndNothingIsSkipped) {
  const ProcResult own = native(app(45, "every"));
  ASSERT_TRUE(own.ok()) << own.describe() << "\n" << own.err;
  const ProcResult r = restyled("overlay", true, app(45, "every"), tmp_.file("stats.jsonl"));
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const auto a = readsOf(own.out), b = readsOf(r.out);
  ASSERT_EQ(a.size(), 45u);
  EXPECT_EQ(a, b);
  // The first read (frame 0) stops skipping before it ever engaged.
  EXPECT_NE(r.err.find("--skip-app-draws: glReadPixels read the window's pixels"), std::string::npos) << r.err;
  // The layer ends these frames at the read; the overlay shows them on the
  // window swapped after each, from the second frame on, the last included.
  const nlohmann::json s = lastStats(tmp_.file("stats.jsonl"));
  ASSERT_TRUE(s.is_object()) << r.err;
  EXPECT_EQ(s.value("frame", -1), 44);
  EXPECT_EQ(s.value("end", ""), "readpixels");
}

TEST_F(SkipE2E, TheOverlayNeverMakesTheProgramWait) {
  const int frames = 40;
  const std::string stats = tmp_.file("stats.jsonl");
  std::vector<std::string> a = {binPath("restyle"), "run", "--present", "overlay", "--style", "toon", "--stats", stats, "--"};
  const auto program = app(frames, "none");
  a.insert(a.end(), program.begin(), program.end());
  std::vector<EnvVar> e = env();
  e.push_back({"RESTYLE_FAULT", "slow"});  // 100 ms more per styled frame
  const ProcResult r = run(a, e, kTimeout);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  std::string text;
  ASSERT_TRUE(readFile(stats, text));
  std::istringstream in(text);
  std::string line;
  std::vector<int> drawn;
  int64_t replaced = -1;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << line;
    drawn.push_back(j.value("frame", -1));
    replaced = j.value("frames_replaced", int64_t(-1));
  }
  ASSERT_FALSE(drawn.empty());
  // Every frame is drawn or replaced, newest last; with 100 ms a frame the
  // program ran ahead (it never waited), so some were replaced.
  EXPECT_EQ(int64_t(drawn.size()) + replaced, frames);
  EXPECT_GT(replaced, 0);
  EXPECT_TRUE(std::is_sorted(drawn.begin(), drawn.end()) && std::adjacent_find(drawn.begin(), drawn.end()) == drawn.end());
  EXPECT_EQ(drawn.front(), 0);
  EXPECT_EQ(drawn.back(), frames - 1);
}

TEST_F(SkipE2E, ReadingOnlyAtChosenFramesSeesItsOwnPixels) {
  // Frame 10 comes before skipping engages (30 frames), frame 60 after the
  // read at 10 stopped it: both exact.
  const std::string spec = "at:10,60";
  const ProcResult own = native(app(62, spec));
  ASSERT_TRUE(own.ok()) << own.describe() << "\n" << own.err;
  const ProcResult r = restyled("overlay", true, app(62, spec), tmp_.file("stats.jsonl"));
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  const auto a = readsOf(own.out), b = readsOf(r.out);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a, b);
}

TEST_F(SkipE2E, TheReadThatStopsSkippingIsTheOnlyOneThatCanDiffer) {
  // Skipping engaged at frame 30; the read at frame 40 is the first: the
  // documented limit (its frame's draws before it were not rasterized; GL
  // state is still the program's own). From then on every draw is drawn.
  const std::string spec = "at:40,41,50";
  const ProcResult own = native(app(52, spec));
  ASSERT_TRUE(own.ok()) << own.describe() << "\n" << own.err;
  const std::string stats = tmp_.file("stats.jsonl");
  const ProcResult r = restyled("overlay", true, app(52, spec), stats);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  auto a = readsOf(own.out), b = readsOf(r.out);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(a[41], b[41]);
  EXPECT_EQ(a[50], b[50]);
  // Frame 40: the pixels differ (skipping had engaged), the state does not.
  const auto tail = [](const std::string& l) { return l.substr(l.find(" color ")); };
  EXPECT_NE(a[40], b[40]) << "skipping never engaged";
  EXPECT_EQ(tail(a[40]), tail(b[40]));
  size_t lines = 0;
  for (size_t at = 0; (at = r.err.find("--skip-app-draws:", at)) != std::string::npos; ++at) ++lines;
  EXPECT_EQ(lines, 1u) << r.err;
  EXPECT_GT(lastStats(stats).value("app_draws_skipped", 0), 0);
}

TEST_F(SkipE2E, AProgramThatNeverReadsHasItsDrawsSkipped) {
  const int frames = 60;
  const std::string stats = tmp_.file("stats.jsonl");
  const ProcResult r = restyled("overlay", true, app(frames, "none"), stats);
  ASSERT_TRUE(r.ok()) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.out.find("glGetError end: 0x0000"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("--skip-app-draws:"), std::string::npos) << r.err;
  const nlohmann::json s = lastStats(stats);
  ASSERT_TRUE(s.is_object());
  // Three candidate draws a frame (the list, the fan, the triangle); the
  // last stats line is written at the end of the last frame.
  const int skipped = s.value("app_draws_skipped", 0), forwarded = s.value("app_draws_forwarded", 0);
  std::printf("skipped %d, forwarded %d\n", skipped, forwarded);
  EXPECT_EQ(s.value("skip_app_draws", ""), "skipping");
  EXPECT_EQ(forwarded, 3 * kWarmup);
  EXPECT_EQ(skipped, 3 * (frames - kWarmup));
  // Without the option nothing is skipped or counted.
  const ProcResult plain = restyled("overlay", false, app(5, "none"), tmp_.file("plain.jsonl"));
  ASSERT_TRUE(plain.ok()) << plain.describe() << "\n" << plain.err;
  EXPECT_FALSE(lastStats(tmp_.file("plain.jsonl")).contains("app_draws_skipped"));
}

TEST_F(SkipE2E, InplaceShowsTheSameStyledImageWithAndWithoutSkipping) {
  // restyle-demo draws 40 frames into its OSMesa buffer and writes the
  // last one: under inplace the styled image replaces it either way.
  std::vector<std::string> with, without;
  const auto demo = [&](const std::string& png) {
    return std::vector<std::string>{binPath("restyle-demo"), "--size", "160x120", "--frames", "40", "--out", png};
  };
  const std::string a = tmp_.file("skip.png"), b = tmp_.file("noskip.png"), own = tmp_.file("own.png");
  const ProcResult r1 = restyled("inplace", true, demo(a), tmp_.file("skip.jsonl"));
  ASSERT_TRUE(r1.ok()) << r1.describe() << "\n" << r1.err;
  const ProcResult r2 = restyled("inplace", false, demo(b), tmp_.file("noskip.jsonl"));
  ASSERT_TRUE(r2.ok()) << r2.describe() << "\n" << r2.err;
  const ProcResult r3 = native(demo(own));
  ASSERT_TRUE(r3.ok()) << r3.describe() << "\n" << r3.err;
  std::string pa, pb, po;
  ASSERT_TRUE(readFile(a, pa));
  ASSERT_TRUE(readFile(b, pb));
  ASSERT_TRUE(readFile(own, po));
  EXPECT_TRUE(pa == pb) << "the styled images differ with --skip-app-draws";
  EXPECT_TRUE(pa != po) << "inplace left the program's own image";
  const nlohmann::json s = lastStats(tmp_.file("skip.jsonl"));
  EXPECT_EQ(s.value("skip_app_draws", ""), "skipping") << s.dump();
  EXPECT_GT(s.value("app_draws_skipped", 0), 0) << s.dump();
}

}  // namespace
}  // namespace restyle::e2e
