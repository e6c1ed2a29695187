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
  bool compile(const CompileRequest& request, CompileResult& result, std::string& error);

  // The default cache directory: $XDG_CACHE_HOME/restyle/spirv, else
  // ~/.cache/restyle/spirv, else "" (no disk cache).
  static std::string defaultCacheDir();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace restyle::vk
