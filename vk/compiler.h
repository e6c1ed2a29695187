// GLSL -> SPIR-V at run time with glslang (linked statically, as Debian
// ships it), with #include (GL_GOOGLE_include_directive), a preamble of
// generated #defines, errors as "file:line: message", and a SPIR-V cache
// keyed by the preprocessed source.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace restyle::vk {

enum class ShaderStage : uint8_t { Vertex, Geometry, Fragment, Compute };

struct CompileRequest {
  ShaderStage stage = ShaderStage::Vertex;
  std::string path;      // the main source file (its #version line comes first)
  std::string preamble;  // inserted after #version: #defines, #extension lines
  std::vector<std::string> include_dirs;  // searched after the including file's own directory
};

struct CompileResult {
  std::vector<uint32_t> spirv;
  std::vector<std::string> files;  // every file read (main source first, then includes), absolute
  bool from_cache = false;
};

class ShaderCompiler {
 public:
  // cache_dir: where SPIR-V is kept between runs ("" = memory only). The
  // directory is created on first use; an unwritable one is skipped quietly.
  explicit ShaderCompiler(std::string cache_dir = "");
  ~ShaderCompiler();
  ShaderCompiler(const ShaderCompiler&) = delete;
  ShaderCompiler& operator=(const ShaderCompiler&) = delete;

  // Compiles one stage (Vulkan 1.2 target, SPIR-V 1.5). On failure returns
  // false and error holds one "file:line: message" line per problem
  // (absolute file paths, as glslang names the file the error is in,
  // includes too; line as in that file). Thread-safe.
  //
  // Details: line 0 means the whole file (unreadable main file, link
  // errors); an error in the preamble is reported as "<preamble>:LINE:".
  // Warnings are dropped. result.files is filled on failure too, with the
  // files read so far (so a caller can watch them and retry). "name"
  // includes are searched beside the including file, then in include_dirs;
  // <name> ones in include_dirs only.
  //
  // Cache: the key covers the glslang version, the stage and the
  // preprocessed text (the preamble and every include expanded, comments
  // gone): editing any file the shader reads recompiles it, editing a comment
  // does not. Files are <cache_dir>/<32 hex digits>.spv; one that is not a
  // whole SPIR-V 1.5 module is ignored and rewritten. Beside them, <32 hex>.dep
  // manifests (one per request: every path probed, with a hash of what was
  // there) let a repeated request skip preprocessing, so a warm start never
  // initialises glslang; a manifest that no longer matches the files is
  // ignored. Nothing is evicted, from memory or disk.
  bool compile(const CompileRequest& request, CompileResult& result, std::string& error);

  // The default cache directory: $XDG_CACHE_HOME/restyle/spirv, else
  // ~/.cache/restyle/spirv, else "" (no disk cache).
  static std::string defaultCacheDir();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace restyle::vk
