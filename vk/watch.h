// Hot reload of a style: a thread that watches the style file, the shader
// files of its passes and every file they #include (inotify on their
// directories, since editors replace files by renaming a new one over
// them), waits until the edits settle (debounce), then loads and validates
// the style and compiles every pass's shaders off the caller's frame
// thread. A good result goes to on_reload (the caller swaps it in at its
// next frame boundary: the SPIR-V is in the compiler's cache by then, so
// only pipelines remain to build); a broken edit (bad TOML, bad GLSL, a
// missing file, a param out of range) goes to on_error as "file:line:
// message" lines, once per distinct error, and the caller keeps its last
// good style. Fixing the file reloads without a restart.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "styles/style.h"
#include "vk/compiler.h"

namespace restyle::vk {

// Compiles every stage of every pass of style exactly as the renderer does
// (vk/pipeline.h passPreamble, the same include dirs), so that a later
// Renderer::setStyle of the same style finds the SPIR-V in the cache. files
// gets every file read (shaders and their includes, absolute, without
// duplicates), on failure too. Returns false with the errors' "file:line:
// message" lines (each distinct line once) in error.
bool compileStyleShaders(ShaderCompiler& compiler, const std::vector<std::string>& shader_dirs,
                         const styles::Style& style, std::vector<std::string>& files, std::string& error);

struct WatchOptions {
  std::string path;                      // the style file
  std::vector<std::string> shader_dirs;  // empty: {builtinShaderDir()}
  // The compiler to warm (shared with the renderer, so that its memory cache
  // is hit too; must outlive the watcher). Null: the watcher's own, on
  // spirv_cache (the renderer's default disk cache).
  ShaderCompiler* compiler = nullptr;
  std::string spirv_cache = ShaderCompiler::defaultCacheDir();
  int debounce_ms = 100;  // after the last event of a burst
  int max_delay_ms = 1000;  // at most this long after a burst's first event
};

class StyleWatcher {
 public:
  // Called on the watcher's thread; must not block for long.
  using OnReload = std::function<void(const styles::Style& style)>;
  using OnError = std::function<void(const std::string& error)>;

  // Loads the style once to learn its files (no callback for that load
  // unless it fails: then on_error is told) and starts the thread. Null with
  // a reason when inotify or the thread cannot be had. The thread runs with
  // every signal blocked (it may live in someone else's process).
  static std::unique_ptr<StyleWatcher> start(const WatchOptions& options, OnReload on_reload, OnError on_error,
                                             std::string& error);
  ~StyleWatcher();  // stops and joins the thread
  StyleWatcher(const StyleWatcher&) = delete;
  StyleWatcher& operator=(const StyleWatcher&) = delete;

  // The files watched now (the style file first), absolute.
  std::vector<std::string> files() const;
  // Reload attempts made so far (successful or not; skipped ones, where no
  // watched file's content changed, do not count).
  uint64_t attempts() const;

 private:
  struct Impl;
  explicit StyleWatcher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace restyle::vk
