// Where the built-in style files are, and their names.
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "styles/style.h"

namespace restyle::styles {

namespace fs = std::filesystem;

std::string builtinStyleDir() {
  if (const char* dir = std::getenv("RESTYLE_STYLE_DIR"); dir && *dir) return dir;
  std::error_code ec;
  // Run from a build tree: the source tree's files, so edits show at once.
  const fs::path source = fs::path(RESTYLE_SOURCE_DIR) / "styles";
  if (fs::is_directory(source, ec)) return source.string();
  // Installed: <prefix>/bin/restyle next to <prefix>/share/restyle/styles.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return (exe.parent_path() / ".." / "share" / "restyle" / "styles").lexically_normal().string();
}

std::vector<std::string> builtinStyleNames() {
  return {"passthrough",         "wireframe", "wireframe-features", "depth-cued", "sketch",    "colored-pencil",
          "colored-pencil-2001", "pencil",    "hatching",           "toon",       "blueprint", "high-contrast"};
}

std::string resolveStylePath(const std::string& name_or_path) {
  if (name_or_path.empty()) return {};
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  // Something written as a path is never taken for a built-in name.
  const bool path_like =
      name_or_path.find('/') != std::string::npos || (name_or_path.size() >= 5 && name_or_path.ends_with(".toml"));
  if (path_like) return {};
  const std::string dir = builtinStyleDir();
  if (dir.empty()) return {};
  const fs::path builtin = fs::path(dir) / (name_or_path + ".toml");
  if (fs::is_regular_file(builtin, ec)) return builtin.string();
  return {};
}

}  // namespace restyle::styles
