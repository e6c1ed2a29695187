// vk/compiler.h: GLSL -> SPIR-V with includes, a preamble, file:line errors
// and the memory + disk cache. Every shader is written into a fresh temporary
// directory by the test that uses it.
#include "vk/compiler.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <spirv-tools/libspirv.hpp>
#include <string>
#include <thread>
#include <vector>

namespace restyle::vk {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("restyle-compiler-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // Writes `text` to `relative` (creating folders) and returns its absolute path.
  std::string write(const std::string& relative, const std::string& text) const {
    fs::path p = path_ / relative;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
    return p.string();
  }
  std::string path(const std::string& relative = "") const {
    return relative.empty() ? path_.string() : (path_ / relative).lexically_normal().string();
  }

 private:
  fs::path path_;
};

// Valid for Vulkan 1.2 per SPIRV-Tools, not just the right first word.
::testing::AssertionResult validSpirv(const std::vector<uint32_t>& words) {
  if (words.size() < 5) return ::testing::AssertionFailure() << "only " << words.size() << " words";
  if (words[0] != 0x07230203u) return ::testing::AssertionFailure() << "magic " << std::hex << words[0];
  if (words[1] != 0x00010500u) return ::testing::AssertionFailure() << "version " << std::hex << words[1];
  std::string messages;
  spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_2);
  tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t&, const char* m) {
    messages += m;
    messages += '\n';
  });
  if (!tools.Validate(words)) return ::testing::AssertionFailure() << "spirv-val: " << messages;
  return ::testing::AssertionSuccess();
}

// The execution model of the module's (single) OpEntryPoint.
int executionModel(const std::vector<uint32_t>& words) {
  for (size_t i = 5; i < words.size() && (words[i] >> 16) != 0; i += words[i] >> 16)
    if ((words[i] & 0xffff) == 15 /* OpEntryPoint */) return static_cast<int>(words[i + 1]);
  return -1;
}

struct Compiled {
  bool ok = false;
  CompileResult result;
  std::string error;
};

Compiled compile(ShaderCompiler& compiler, const CompileRequest& request) {
  Compiled c;
  c.ok = compiler.compile(request, c.result, c.error);
  return c;
}

CompileRequest request(ShaderStage stage, const std::string& path, std::string preamble = "",
                       std::vector<std::string> include_dirs = {}) {
  CompileRequest r;
  r.stage = stage;
  r.path = path;
  r.preamble = std::move(preamble);
  r.include_dirs = std::move(include_dirs);
  return r;
}

const char* const kFragment = R"(#version 450
layout(location = 0) in vec3 normal;
layout(location = 0) out vec4 colour;
void main() { colour = vec4(normalize(normal) * 0.5 + 0.5, 1.0); }
)";

TEST(ShaderCompilerTest, EveryStageCompilesToValidSpirv) {
  TempDir dir;
  const std::string vert = dir.write("a.vert", R"(#version 450
layout(location = 0) in vec3 position;
layout(push_constant) uniform Push { mat4 mvp; } push;
void main() { gl_Position = push.mvp * vec4(position, 1.0); }
)");
  const std::string geom = dir.write("a.geom", R"(#version 450
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
void main() {
  for (int i = 0; i < 4; ++i) {
    gl_Position = gl_in[i / 2].gl_Position + vec4(0.0, float(i % 2) * 0.01, 0.0, 0.0);
    EmitVertex();
  }
  EndPrimitive();
}
)");
  const std::string frag = dir.write("a.frag", kFragment);
  const std::string comp = dir.write("a.comp", R"(#version 450
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) buffer Data { float values[]; };
void main() { values[gl_GlobalInvocationID.x] *= 2.0; }
)");
  ShaderCompiler compiler;
  const struct {
    ShaderStage stage;
    std::string path;
    int model;  // SPIR-V ExecutionModel
  } cases[] = {{ShaderStage::Vertex, vert, 0},
               {ShaderStage::Geometry, geom, 3},
               {ShaderStage::Fragment, frag, 4},
               {ShaderStage::Compute, comp, 5}};
  for (const auto& c : cases) {
    Compiled out = compile(compiler, request(c.stage, c.path));
    ASSERT_TRUE(out.ok) << c.path << "\n" << out.error;
    EXPECT_EQ(out.error, "");
    EXPECT_TRUE(validSpirv(out.result.spirv)) << c.path;
    EXPECT_EQ(executionModel(out.result.spirv), c.model) << c.path;
    EXPECT_EQ(out.result.files, std::vector<std::string>{c.path});
    EXPECT_FALSE(out.result.from_cache);
  }
}

TEST(ShaderCompilerTest, WrongStageIsAnError) {
  TempDir dir;
  const std::string frag =
      dir.write("a.frag", "#version 450\nvoid main() {\n  if (gl_FragCoord.x > 1.0) discard;\n}\n");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Vertex, frag));
  EXPECT_FALSE(out.ok);
  EXPECT_TRUE(out.result.spirv.empty());
  EXPECT_EQ(out.error.rfind(frag + ":3: 'gl_FragCoord' : undeclared identifier", 0), 0u) << out.error;
}

// src/main.frag
//   #include "local.h"          -> src/local.h (beside the includer)
//   #include "common/lib.glsl"  -> inc/common/lib.glsl (include_dirs)
//        #include "inner.h"      -> inc/common/inner.h (beside lib.glsl)
//   #include <sys.h>            -> inc/sys.h (include_dirs only)
TEST(ShaderCompilerTest, IncludesRelativeNestedAndThroughIncludeDirs) {
  TempDir dir;
  const std::string main = dir.write("src/main.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require
#include "local.h"
#include "common/lib.glsl"
#include <sys.h>
layout(location = 0) out vec4 colour;
void main() { colour = vec4(kLocal, lib(), kSys, 1.0); }
)");
  const std::string local = dir.write("src/local.h", "const float kLocal = 0.25;\n");
  const std::string lib = dir.write("inc/common/lib.glsl", "#include \"inner.h\"\nfloat lib() { return kInner; }\n");
  const std::string inner = dir.write("inc/common/inner.h", "const float kInner = 0.5;\n");
  const std::string sys = dir.write("inc/sys.h", "const float kSys = 0.75;\n");
  // A sys.h beside main.frag must not be taken for <sys.h>.
  dir.write("src/sys.h", "#error wrong sys.h\n");

  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main, "", {dir.path("inc")}));
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_TRUE(validSpirv(out.result.spirv));
  EXPECT_EQ(out.result.files, (std::vector<std::string>{main, local, lib, inner, sys}));
}

TEST(ShaderCompilerTest, IncludeDirectiveEnabledByThePreambleAlone) {
  TempDir dir;
  const std::string main = dir.write("main.frag", R"(#version 450
#include "value.h"
layout(location = 0) out vec4 colour;
void main() { colour = vec4(kValue); }
)");
  const std::string value = dir.write("value.h", "const float kValue = 1.0;\n");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main,
                                           "#extension GL_GOOGLE_include_directive : require\n#define UNUSED 1\n"));
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_TRUE(validSpirv(out.result.spirv));
  EXPECT_EQ(out.result.files, (std::vector<std::string>{main, value}));

  // Without the extension anywhere, #include is refused at its line.
  out = compile(compiler, request(ShaderStage::Fragment, main));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error.rfind(main + ":2: '#include' : required extension not requested", 0), 0u) << out.error;
}

TEST(ShaderCompilerTest, PreambleDefinesReachTheShader) {
  TempDir dir;
  const std::string main = dir.write("main.frag", R"(#version 450
#ifndef LINE_WIDTH
#error LINE_WIDTH must come from the preamble
#endif
layout(location = 0) out vec4 colour;
void main() { colour = vec4(LINE_WIDTH); }
)");
  ShaderCompiler compiler;
  Compiled one = compile(compiler, request(ShaderStage::Fragment, main, "#define LINE_WIDTH 1.0\n"));
  Compiled two = compile(compiler, request(ShaderStage::Fragment, main, "#define LINE_WIDTH 2.0\n"));
  ASSERT_TRUE(one.ok) << one.error;
  ASSERT_TRUE(two.ok) << two.error;
  EXPECT_FALSE(two.result.from_cache);  // another define, another key
  EXPECT_NE(one.result.spirv, two.result.spirv);

  Compiled none = compile(compiler, request(ShaderStage::Fragment, main));
  EXPECT_FALSE(none.ok);
  EXPECT_EQ(none.error.substr(0, none.error.find('\n')),
            main + ":3: '#error' : LINE_WIDTH must come from the preamble");
}

TEST(ShaderCompilerTest, ErrorInMainFileHasItsOwnLineDespiteAMultiLinePreamble) {
  TempDir dir;
  const std::string main = dir.write("main.frag", R"(#version 450
layout(location = 0) out vec4 colour;

void main() {
  colour = vec4(1.0);
  colour.x = undeclared_thing;
}
)");
  ShaderCompiler compiler;
  Compiled out =
      compile(compiler, request(ShaderStage::Fragment, main, "#define A 1\n#define B 2\n#define C 3\n#define D 4\n"));
  EXPECT_FALSE(out.ok);
  EXPECT_TRUE(out.result.spirv.empty());
  EXPECT_EQ(out.error, main + ":6: 'undeclared_thing' : undeclared identifier");
  EXPECT_EQ(out.result.files, std::vector<std::string>{main});
}

TEST(ShaderCompilerTest, ErrorsInsideAndAfterAnIncludeNameTheirFileAndLine) {
  TempDir dir;
  const std::string header = dir.write("lib/helpers.glsl", R"(// helpers
float helper() {
  return missing_in_header;
}
)");
  const std::string main = dir.write("main.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require
#include "lib/helpers.glsl"
layout(location = 0) out vec4 colour;
void main() { colour = vec4(helper()); }
)");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main, "#define A 1\n#define B 2\n"));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error.substr(0, out.error.find('\n')), header + ":3: 'missing_in_header' : undeclared identifier");

  // Line numbers of the includer resume correctly after the include.
  const std::string after = dir.write("after.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require
#include "ok.h"

layout(location = 0) out vec4 colour;
void main() { colour = vec4(kOk) + not_here; }
)");
  dir.write("ok.h", "// one\n// two\nconst float kOk = 1.0;\n// four\n");
  out = compile(compiler, request(ShaderStage::Fragment, after));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error, after + ":6: 'not_here' : undeclared identifier");
}

TEST(ShaderCompilerTest, MissingIncludeNamesTheIncludingFileAndLine) {
  TempDir dir;
  const std::string header = dir.write("a.h", "// a\n\n#include \"nowhere.h\"\n");
  const std::string main = dir.write("main.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require

#include "a.h"
layout(location = 0) out vec4 colour;
void main() { colour = vec4(1.0); }
)");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main, "", {dir.path("inc")}));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error, header + ":3: '#include' : file not found in " + dir.path() + ", " + dir.path("inc") +
                           " for header name: nowhere.h");
  EXPECT_EQ(out.result.files, (std::vector<std::string>{main, header}));

  const std::string sys = dir.write("sys.frag",
                                    "#version 450\n#extension GL_GOOGLE_include_directive : require\n"
                                    "#include <none.h>\nvoid main() {}\n");
  out = compile(compiler, request(ShaderStage::Fragment, sys));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error, sys + ":3: '#include' : file not found (no include directories) for header name: none.h");
}

TEST(ShaderCompilerTest, RecursiveIncludeIsAnErrorNotAHang) {
  TempDir dir;
  const std::string loop = dir.write("loop.h", "#include \"loop.h\"\n");
  const std::string main = dir.write("main.frag",
                                     "#version 450\n#extension GL_GOOGLE_include_directive : require\n"
                                     "#include \"loop.h\"\nvoid main() {}\n");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main));
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.error.find(loop + ":1: '#include' : includes nested deeper than"), std::string::npos) << out.error;
}

TEST(ShaderCompilerTest, MissingMainFileIsAClearError) {
  TempDir dir;
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, dir.path("nope.frag")));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error, dir.path("nope.frag") + ":0: cannot read shader source: no such file");
  EXPECT_EQ(out.result.files, std::vector<std::string>{dir.path("nope.frag")});

  // A relative path is reported absolute.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  out = compile(compiler, request(ShaderStage::Fragment, "sub/../also-missing.frag"));
  fs::current_path(cwd);
  EXPECT_EQ(out.error, dir.path("also-missing.frag") + ":0: cannot read shader source: no such file");
}

TEST(ShaderCompilerTest, PreambleAndLinkErrorsAreReported) {
  TempDir dir;
  const std::string main = dir.write("main.frag", kFragment);
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main, "#define A 1\nconst float k = nothing;\n"));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error.substr(0, out.error.find('\n')), "<preamble>:2: 'nothing' : undeclared identifier");

  const std::string no_main = dir.write("nomain.frag", "#version 450\nfloat f() { return 1.0; }\n");
  out = compile(compiler, request(ShaderStage::Fragment, no_main));
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error.rfind(no_main + ":0: Linking fragment stage: Missing entry point", 0), 0u) << out.error;
}

TEST(ShaderCompilerTest, WarningsAreNotErrors) {
  TempDir dir;
  const std::string main = dir.write("main.frag", R"(#version 450
#extension GL_EXT_no_such_extension : warn
layout(location = 0) out vec4 colour;
void main() { colour = vec4(1.0); }
)");
  ShaderCompiler compiler;
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main));
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_EQ(out.error, "");
  EXPECT_TRUE(validSpirv(out.result.spirv));
}

// The files in `dir` whose name ends in `extension` ("" = all).
std::vector<fs::path> filesIn(const std::string& dir, const std::string& extension = "") {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (extension.empty() || entry.path().extension() == extension) files.push_back(entry.path());
  return files;
}

TEST(ShaderCompilerTest, CacheInMemoryThenOnDisk) {
  TempDir dir;
  const std::string main = dir.write("main.frag", kFragment);
  const std::string cache = dir.path("cache/spirv");  // created on first use
  CompileRequest req = request(ShaderStage::Fragment, main);

  ShaderCompiler first(cache);
  Compiled a = compile(first, req);
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_FALSE(a.result.from_cache);
  Compiled b = compile(first, req);
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_TRUE(b.result.from_cache);
  EXPECT_EQ(b.result.spirv, a.result.spirv);
  EXPECT_EQ(b.result.files, std::vector<std::string>{main});

  // One <32 hex>.spv file and its request's manifest, no temporaries left behind.
  ASSERT_EQ(filesIn(cache).size(), 2u);
  std::vector<fs::path> files = filesIn(cache, ".spv");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].stem().string().size(), 32u);
  EXPECT_EQ(fs::file_size(files[0]), a.result.spirv.size() * 4);
  ASSERT_EQ(filesIn(cache, ".dep").size(), 1u);

  ShaderCompiler second(cache);
  Compiled c = compile(second, req);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_TRUE(c.result.from_cache);
  EXPECT_EQ(c.result.spirv, a.result.spirv);

  // Same source for another stage is another key.
  const std::string comp = dir.write("main.comp", "#version 450\nlayout(local_size_x = 1) in;\nvoid main() {}\n");
  Compiled d = compile(second, request(ShaderStage::Compute, comp));
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_FALSE(d.result.from_cache);
  EXPECT_EQ(filesIn(cache, ".spv").size(), 2u);

  // Without a cache directory only memory caches.
  ShaderCompiler memory_only;
  EXPECT_FALSE(compile(memory_only, req).result.from_cache);
  EXPECT_TRUE(compile(memory_only, req).result.from_cache);
}

TEST(ShaderCompilerTest, EditingAnIncludedFileRecompilesEditingACommentDoesNot) {
  TempDir dir;
  const std::string main = dir.write("main.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require
#include "colour.h"
layout(location = 0) out vec4 colour;
void main() { colour = kColour; }
)");
  dir.write("colour.h", "const vec4 kColour = vec4(1.0, 0.0, 0.0, 1.0);\n");
  const std::string cache = dir.path("cache");
  CompileRequest req = request(ShaderStage::Fragment, main);
  ShaderCompiler compiler(cache);
  Compiled red = compile(compiler, req);
  ASSERT_TRUE(red.ok) << red.error;

  dir.write("colour.h", "const vec4 kColour = vec4(0.0, 1.0, 0.0, 1.0);\n");
  Compiled green = compile(compiler, req);
  ASSERT_TRUE(green.ok) << green.error;
  EXPECT_FALSE(green.result.from_cache);
  EXPECT_NE(green.result.spirv, red.result.spirv);

  dir.write("colour.h", "const vec4 kColour = vec4(0.0, 1.0, 0.0, 1.0);  // green now\n");
  Compiled commented = compile(compiler, req);
  ASSERT_TRUE(commented.ok) << commented.error;
  EXPECT_TRUE(commented.result.from_cache);
  EXPECT_EQ(commented.result.spirv, green.result.spirv);

  // And back: the first version is still cached on disk for a new compiler.
  dir.write("colour.h", "const vec4 kColour = vec4(1.0, 0.0, 0.0, 1.0);\n");
  ShaderCompiler fresh(cache);
  Compiled again = compile(fresh, req);
  EXPECT_TRUE(again.result.from_cache);
  EXPECT_EQ(again.result.spirv, red.result.spirv);
}

TEST(ShaderCompilerTest, CorruptCacheFilesAreIgnoredAndRewritten) {
  TempDir dir;
  const std::string main = dir.write("main.frag", kFragment);
  const std::string cache = dir.path("cache");
  CompileRequest req = request(ShaderStage::Fragment, main);
  std::vector<uint32_t> good;
  {
    ShaderCompiler compiler(cache);
    Compiled out = compile(compiler, req);
    ASSERT_TRUE(out.ok) << out.error;
    good = out.result.spirv;
  }
  const fs::path file = filesIn(cache, ".spv").at(0);
  const std::string bytes(reinterpret_cast<const char*>(good.data()), good.size() * 4);
  std::string wrong_magic = bytes;
  wrong_magic[0] ^= 0x55;
  const std::string corruptions[] = {
      "",                                 // empty
      "not spir-v at all",                // size not a multiple of 4
      bytes.substr(0, 4),                 // magic only
      bytes.substr(0, bytes.size() - 7),  // cut mid-word
      bytes.substr(0, bytes.size() - 8),  // cut at a word boundary, mid-instruction
      wrong_magic,
  };
  for (const std::string& corrupt : corruptions) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << corrupt;
    ShaderCompiler compiler(cache);
    Compiled out = compile(compiler, req);
    ASSERT_TRUE(out.ok) << out.error;
    EXPECT_FALSE(out.result.from_cache) << "trusted a corrupt file of " << corrupt.size() << " bytes";
    EXPECT_EQ(out.result.spirv, good);
    EXPECT_EQ(fs::file_size(file), bytes.size());  // rewritten whole
  }
  // An unreadable entry (a directory where the file should be) is skipped too.
  fs::remove(file);
  fs::create_directory(file);
  ShaderCompiler compiler(cache);
  Compiled out = compile(compiler, req);
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_FALSE(out.result.from_cache);
  EXPECT_EQ(out.result.spirv, good);
}

// The manifest shortcut must see everything preprocessing would: a header
// appearing beside the includer shadows the include_dirs one it used to find.
TEST(ShaderCompilerTest, ANewFileThatShadowsAnIncludeRecompiles) {
  TempDir dir;
  const std::string main = dir.write("src/main.frag", R"(#version 450
#extension GL_GOOGLE_include_directive : require
#include "value.h"
layout(location = 0) out vec4 colour;
void main() { colour = vec4(kValue); }
)");
  const std::string far = dir.write("inc/value.h", "const float kValue = 0.25;\n");
  const std::string cache = dir.path("cache");
  CompileRequest req = request(ShaderStage::Fragment, main, "", {dir.path("inc")});
  ShaderCompiler compiler(cache);
  Compiled before = compile(compiler, req);
  ASSERT_TRUE(before.ok) << before.error;
  EXPECT_EQ(before.result.files, (std::vector<std::string>{main, far}));
  EXPECT_TRUE(compile(compiler, req).result.from_cache);

  const std::string near = dir.write("src/value.h", "const float kValue = 0.75;\n");
  for (int fresh = 0; fresh < 2; ++fresh) {
    ShaderCompiler other(cache);
    Compiled after = compile(fresh ? other : compiler, req);
    ASSERT_TRUE(after.ok) << after.error;
    EXPECT_EQ(after.result.files, (std::vector<std::string>{main, near})) << "fresh " << fresh;
    EXPECT_NE(after.result.spirv, before.result.spirv) << "fresh " << fresh;
  }

  // Gone again: back to the first header, and an error once neither exists.
  fs::remove(near);
  Compiled back = compile(compiler, req);
  ASSERT_TRUE(back.ok) << back.error;
  EXPECT_TRUE(back.result.from_cache);
  EXPECT_EQ(back.result.spirv, before.result.spirv);
  EXPECT_EQ(back.result.files, (std::vector<std::string>{main, far}));
  fs::remove(far);
  EXPECT_FALSE(compile(compiler, req).ok);
}

TEST(ShaderCompilerTest, CorruptManifestsAreIgnored) {
  TempDir dir;
  const std::string main = dir.write("main.frag", kFragment);
  const std::string cache = dir.path("cache");
  CompileRequest req = request(ShaderStage::Fragment, main);
  std::vector<uint32_t> good;
  {
    ShaderCompiler compiler(cache);
    Compiled out = compile(compiler, req);
    ASSERT_TRUE(out.ok) << out.error;
    good = out.result.spirv;
  }
  const fs::path manifest = filesIn(cache, ".dep").at(0);
  std::string text;
  {
    std::ifstream in(manifest);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_EQ(text.rfind("restyle-deps-1\n", 0), 0u) << text;
  std::string other_key = text;
  other_key[15] = other_key[15] == '0' ? '1' : '0';  // first digit of the SPIR-V key
  const std::string corruptions[] = {"", "garbage", text.substr(0, text.size() / 2), other_key,
                                     "restyle-deps-1\n" + std::string(32, 'z') + "\n"};
  for (const std::string& corrupt : corruptions) {
    std::ofstream(manifest, std::ios::binary | std::ios::trunc) << corrupt;
    ShaderCompiler compiler(cache);
    Compiled out = compile(compiler, req);
    ASSERT_TRUE(out.ok) << out.error;
    EXPECT_EQ(out.result.spirv, good);
    EXPECT_EQ(out.result.files, std::vector<std::string>{main});
  }
  // Rewritten whole by the compiles above.
  std::ifstream in(manifest);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), text);
}

TEST(ShaderCompilerTest, UnusableCacheDirectoryIsSkipped) {
  TempDir dir;
  const std::string main = dir.write("main.frag", kFragment);
  const std::string blocker = dir.write("not-a-dir", "a file");
  ShaderCompiler compiler(blocker + "/spirv");
  Compiled out = compile(compiler, request(ShaderStage::Fragment, main));
  ASSERT_TRUE(out.ok) << out.error;
  EXPECT_TRUE(validSpirv(out.result.spirv));
  EXPECT_TRUE(compile(compiler, request(ShaderStage::Fragment, main)).result.from_cache);  // memory still works
}

TEST(ShaderCompilerTest, ConcurrentCompilesFromManyThreads) {
  TempDir dir;
  const std::string cache = dir.path("cache");
  constexpr int kThreads = 8;
  std::vector<std::string> paths;
  for (int i = 0; i < kThreads; ++i)
    paths.push_back(dir.write(
        "s" + std::to_string(i) + ".frag",
        "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(" + std::to_string(i) + ".0); }\n"));
  ShaderCompiler shared(cache);
  std::vector<int> ok(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      ShaderCompiler own;  // instances of their own share glslang too
      for (int round = 0; round < 4; ++round) {
        CompileRequest req = request(ShaderStage::Fragment, paths[(t + round) % kThreads]);
        CompileResult result;
        std::string error;
        bool a = shared.compile(req, result, error) && validSpirv(result.spirv);
        bool b = own.compile(req, result, error) && validSpirv(result.spirv);
        ok[t] += a && b;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(ok[t], 4) << "thread " << t;
  EXPECT_EQ(filesIn(cache, ".spv").size(), static_cast<size_t>(kThreads));
  EXPECT_EQ(filesIn(cache, ".dep").size(), static_cast<size_t>(kThreads));
}

TEST(ShaderCompilerTest, DefaultCacheDirFollowsXdg) {
  const char* old_xdg = std::getenv("XDG_CACHE_HOME");
  const char* old_home = std::getenv("HOME");
  const std::string saved_xdg = old_xdg ? old_xdg : "", saved_home = old_home ? old_home : "";
  setenv("XDG_CACHE_HOME", "/tmp/xdg-cache", 1);
  EXPECT_EQ(ShaderCompiler::defaultCacheDir(), "/tmp/xdg-cache/restyle/spirv");
  setenv("XDG_CACHE_HOME", "relative", 1);  // invalid per XDG: ignored
  setenv("HOME", "/home/someone", 1);
  EXPECT_EQ(ShaderCompiler::defaultCacheDir(), "/home/someone/.cache/restyle/spirv");
  unsetenv("XDG_CACHE_HOME");
  unsetenv("HOME");
  EXPECT_EQ(ShaderCompiler::defaultCacheDir(), "");
  if (old_xdg) setenv("XDG_CACHE_HOME", saved_xdg.c_str(), 1);
  if (old_home) setenv("HOME", saved_home.c_str(), 1);
}

}  // namespace
}  // namespace restyle::vk
