// Built-in style names, the directory they are found in, and name-or-path
// resolution.
#include <gtest/gtest.h>

#include <cstdlib>

#include "style_testing.h"

namespace restyle::styles {
namespace {

using testing::TempDir;

// Sets RESTYLE_STYLE_DIR for the scope of a test.
struct StyleDirEnv {
  explicit StyleDirEnv(const std::string& dir) {
    if (const char* old = std::getenv("RESTYLE_STYLE_DIR")) saved = old, had = true;
    setenv("RESTYLE_STYLE_DIR", dir.c_str(), 1);
  }
  ~StyleDirEnv() {
    if (had)
      setenv("RESTYLE_STYLE_DIR", saved.c_str(), 1);
    else
      unsetenv("RESTYLE_STYLE_DIR");
  }
  std::string saved;
  bool had = false;
};

TEST(BuiltinTest, NamesInListingOrder) {
  const std::vector<std::string> expected = {"passthrough", "wireframe",      "wireframe-features",  "depth-cued",
                                             "sketch",      "colored-pencil", "colored-pencil-2001", "pencil",
                                             "hatching",    "toon",           "blueprint",           "high-contrast"};
  EXPECT_EQ(builtinStyleNames(), expected);
}

TEST(BuiltinTest, DirFromTheEnvironmentElseTheSourceTree) {
  {
    StyleDirEnv env("/some/where");
    EXPECT_EQ(builtinStyleDir(), "/some/where");
  }
  const char* old = std::getenv("RESTYLE_STYLE_DIR");
  if (old) GTEST_SKIP() << "RESTYLE_STYLE_DIR is set in the test environment";
  EXPECT_EQ(builtinStyleDir(), std::string(RESTYLE_SOURCE_DIR) + "/styles");
}

TEST(BuiltinTest, ResolvesNamesAndPaths) {
  TempDir dir;
  const std::string toon = dir.write("toon.toml", "");
  const std::string mine = dir.write("mine.toml", "");
  StyleDirEnv env(dir.str());
  EXPECT_EQ(resolveStylePath("toon"), toon);
  EXPECT_EQ(resolveStylePath("nosuch"), "");
  EXPECT_EQ(resolveStylePath(""), "");
  // Paths as given, when they exist.
  EXPECT_EQ(resolveStylePath(mine), mine);
  EXPECT_EQ(resolveStylePath(dir.str() + "/missing.toml"), "");
  // A path-like name is never looked up as a built-in.
  EXPECT_EQ(resolveStylePath("mine.toml"), "");
  EXPECT_EQ(resolveStylePath("x/toon"), "");
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir.path());
  const std::string relative = resolveStylePath("mine.toml");
  const std::string dotted = resolveStylePath("./toon.toml");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(relative, "mine.toml");
  EXPECT_EQ(dotted, "./toon.toml");
  // A folder named like a style is not a style file.
  std::filesystem::create_directory(dir.path() / "sketch");
  EXPECT_EQ(resolveStylePath((dir.path() / "sketch").string()), "");
}

// Every built-in style file that exists in the source tree loads with the
// source tree's shaders/ (the files are added style by style).
TEST(BuiltinTest, BuiltinStyleFilesLoad) {
  const std::string dir = std::string(RESTYLE_SOURCE_DIR) + "/styles";
  int found = 0;
  for (const std::string& name : builtinStyleNames()) {
    const std::string file = dir + "/" + name + ".toml";
    if (!std::filesystem::exists(file)) continue;
    ++found;
    Style s;
    LoadError e;
    EXPECT_TRUE(loadStyle(file, {std::string(RESTYLE_SOURCE_DIR) + "/shaders"}, s, e)) << e.str();
    EXPECT_EQ(s.name, name);
  }
  if (found == 0) GTEST_SKIP() << "no built-in style files yet in " << dir;
}

}  // namespace
}  // namespace restyle::styles
