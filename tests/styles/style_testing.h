// Helpers for the style tests: a temporary directory that style files and
// stub shaders are written into, removed when the test ends.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "styles/style.h"

namespace restyle::styles::testing {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "restyle-style-test-XXXXXX").string();
    if (!mkdtemp(pattern.data())) ADD_FAILURE() << "mkdtemp failed";
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }

  // Writes text to the relative path (creating folders) and returns the
  // absolute path.
  std::string write(const std::string& relative, const std::string& text) const {
    const std::filesystem::path p = path_ / relative;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

// A directory with stub shaders beside the style file (the loader only
// checks that they exist; vk/ compiles them).
struct StyleDir : TempDir {
  StyleDir() {
    for (const char* s : {"a.vert", "a.frag", "a.geom", "edge.vert", "edge.geom", "edge.frag", "post.frag"})
      write(s, "#version 450\nvoid main() {}\n");
  }
};

}  // namespace restyle::styles::testing
