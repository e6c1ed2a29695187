// GLSL -> SPIR-V at run time with glslang 12 (static, as Debian ships it).
//
// One compile() is: read the main file, preprocess it (with the preamble and
// the includer) to get the text that decides the output, hash that text into
// the cache key, look the key up in memory and then on disk, and only on a
// miss parse, link and translate to SPIR-V. Both glslang passes read the
// files through one snapshot, so the key always describes exactly what was
// compiled even if a file changes on disk in between.
//
// Preprocessing is not cheap on a fresh process: glslang builds its built-in
// symbol tables (~170 ms) before it preprocesses anything, which would make a
// disk-cache hit cost as much as a compile. So each successful compile also
// leaves a dependency manifest, keyed by the request (stage, main path,
// preamble, include dirs): every path the includer probed, whether it was a
// file, and a hash of its contents, plus the resulting key. When every probe
// still gives the same answer the preprocessed text cannot have changed, and
// the key is taken from the manifest without touching glslang.
#include "vk/compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <glslang/build_info.h>
#include <unistd.h>

#include <atomic>
#include <cassert>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <utility>

namespace restyle::vk {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kSpirvMagic = 0x07230203;
constexpr uint32_t kSpirvVersion15 = 0x00010500;
constexpr uint32_t kOpFunctionEnd = 56;
constexpr size_t kMaxIncludeDepth = 32;
constexpr int kDefaultGlslVersion = 450;
constexpr EShMessages kMessages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);

// Everything besides the preprocessed text that decides the SPIR-V bytes.
// Bump the leading tag whenever the options below change.
#define RESTYLE_STR2(x) #x
#define RESTYLE_STR(x) RESTYLE_STR2(x)
constexpr std::string_view kFormatTag = "restyle-spirv-1;glslang " RESTYLE_STR(GLSLANG_VERSION_MAJOR) "." RESTYLE_STR(
    GLSLANG_VERSION_MINOR) "." RESTYLE_STR(GLSLANG_VERSION_PATCH) GLSLANG_VERSION_FLAVOR
    ";glsl-vulkan100;vulkan1.2;spv1.5;nodebug;noopt;default-limits";

// glslang's process-wide state: initialised once, never finalised (other
// compilers may still be alive at exit, and the OS reclaims it). One lock for
// every use of glslang, shared by all ShaderCompiler instances: its symbol
// tables are process globals.
std::once_flag glslang_once;
std::mutex glslang_mutex;

EShLanguage toGlslang(ShaderStage stage) {
  switch (stage) {
    case ShaderStage::Vertex:
      return EShLangVertex;
    case ShaderStage::Geometry:
      return EShLangGeometry;
    case ShaderStage::Fragment:
      return EShLangFragment;
    case ShaderStage::Compute:
      return EShLangCompute;
  }
  assert(false && "unknown ShaderStage");
  return EShLangVertex;
}

std::string absolutePath(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(path), ec);
  if (ec) p = fs::path(path);
  return p.lexically_normal().string();
}

bool startsWith(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// Reads a whole regular file; on failure returns nullopt and says why.
std::optional<std::string> readFile(const std::string& path, std::string& why) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    why = "no such file";
    return std::nullopt;
  }
  if (!fs::is_regular_file(path, ec)) {
    why = "not a regular file";
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = std::string("cannot open (") + std::strerror(errno) + ")";
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    why = "read error";
    return std::nullopt;
  }
  return std::move(text).str();
}

// ---- hashing: two independent 64-bit hashes (FNV-1a and a MurmurHash64A
// variant) over the same bytes, 128 bits in all.

uint64_t fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

uint64_t murmur64(std::string_view bytes, uint64_t seed) {
  constexpr uint64_t m = 0xc6a4a7935bd1e995ull;
  constexpr int r = 47;
  uint64_t h = seed ^ (bytes.size() * m);
  size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    uint64_t k;
    std::memcpy(&k, bytes.data() + i, 8);
    k *= m;
    k ^= k >> r;
    k *= m;
    h ^= k;
    h *= m;
  }
  uint64_t tail = 0;
  for (size_t j = bytes.size(); j > i; --j) tail = (tail << 8) | static_cast<unsigned char>(bytes[j - 1]);
  if (bytes.size() > i) {
    h ^= tail;
    h *= m;
  }
  h ^= h >> r;
  h *= m;
  h ^= h >> r;
  return h;
}

struct Hash128 {
  uint64_t a = 0, b = 0;
  bool operator==(const Hash128&) const = default;

  static Hash128 of(std::string_view bytes) { return {fnv1a64(bytes), murmur64(bytes, 0x5bd1e9955bd1e995ull)}; }

  std::string hex() const {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s(32, '0');
    for (int i = 0; i < 16; ++i) {
      s[15 - i] = kDigits[(a >> (4 * i)) & 15];
      s[31 - i] = kDigits[(b >> (4 * i)) & 15];
    }
    return s;
  }

  static std::optional<Hash128> fromHex(std::string_view s) {
    if (s.size() != 32) return std::nullopt;
    Hash128 h;
    for (size_t i = 0; i < 32; ++i) {
      char c = s[i];
      int v = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
      if (v < 0) return std::nullopt;
      uint64_t& half = i < 16 ? h.a : h.b;
      half = (half << 4) | static_cast<uint64_t>(v);
    }
    return h;
  }
};

struct Hash128Hasher {
  size_t operator()(const Hash128& k) const { return static_cast<size_t>(k.a ^ (k.b * 0x9e3779b97f4a7c15ull)); }
};

// Length-prefixed fields, so no two field lists concatenate to the same bytes.
class KeyBuilder {
 public:
  KeyBuilder& add(std::string_view field) {
    material_ += std::to_string(field.size());
    material_ += ':';
    material_ += field;
    material_ += ';';
    return *this;
  }
  Hash128 key() const { return Hash128::of(material_); }

 private:
  std::string material_;
};

// The SPIR-V key: what decides the output bytes.
Hash128 spirvKey(ShaderStage stage, const std::string& preprocessed) {
  return KeyBuilder().add(kFormatTag).add(std::to_string(static_cast<int>(stage))).add(preprocessed).key();
}

// The manifest key: what one request names (not what it reads).
Hash128 requestKey(ShaderStage stage, const std::string& main_file, const std::string& preamble,
                   const std::vector<std::string>& include_dirs) {
  KeyBuilder b;
  b.add("restyle-request-1").add(kFormatTag).add(std::to_string(static_cast<int>(stage))).add(main_file).add(preamble);
  for (const std::string& dir : include_dirs) b.add(dir);
  return b.key();
}

// ---- cache files

// A cache file is trusted only if it is a whole SPIR-V 1.5 module: magic,
// version, a header, instruction word counts that tile the file exactly, and
// the last instruction closing a function (a module ends in its function
// bodies, so a file cut at an instruction boundary fails this too).
bool plausibleSpirv(const std::vector<uint32_t>& words) {
  if (words.size() < 6 || words[0] != kSpirvMagic || words[1] != kSpirvVersion15 || words[3] == 0 || words[4] != 0)
    return false;
  size_t i = 5;
  uint32_t last_opcode = 0;
  while (i < words.size()) {
    uint32_t count = words[i] >> 16;
    if (count == 0 || count > words.size() - i) return false;
    last_opcode = words[i] & 0xffff;
    i += count;
  }
  return last_opcode == kOpFunctionEnd;
}

std::optional<std::vector<uint32_t>> loadSpirvFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  std::streamoff size = in.tellg();
  if (size <= 0 || size % 4 != 0 || size > (64 << 20)) return std::nullopt;
  std::vector<uint32_t> words(static_cast<size_t>(size) / 4);
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(words.data()), size)) return std::nullopt;
  if (!plausibleSpirv(words)) return std::nullopt;
  return words;
}

// Written to a temporary name in the same directory and renamed, so a reader
// never sees half a file; failures are dropped (the cache is an optimisation).
void storeFile(const std::string& dir, const std::string& name, std::string_view bytes) {
  static std::atomic<uint64_t> counter{0};
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return;
  fs::path final_path = fs::path(dir) / name;
  fs::path temp_path = fs::path(dir) / (name + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  {
    std::ofstream out(temp_path, std::ios::binary | std::ios::trunc);
    if (!out) return;
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      fs::remove(temp_path, ec);
      return;
    }
  }
  fs::rename(temp_path, final_path, ec);
  if (ec) fs::remove(temp_path, ec);
}

std::string_view asBytes(const std::vector<uint32_t>& words) {
  return {reinterpret_cast<const char*>(words.data()), words.size() * 4};
}

// What one successful compile read: every path the includer probed (main
// file first) and what it found there, and the SPIR-V key that came out.
struct Manifest {
  struct Probe {
    std::string path;
    bool present = false;  // a regular file (else nothing was read there)
    uint64_t size = 0;
    Hash128 hash;  // of the contents, when present
  };
  Hash128 spirv_key;
  std::vector<Probe> probes;

  // Text: a tag line, the key, then "+ SIZE HASH PATH" or "- PATH" per probe.
  std::string serialize() const {
    std::string out = "restyle-deps-1\n" + spirv_key.hex() + "\n";
    for (const Probe& p : probes)
      out +=
          p.present ? "+ " + std::to_string(p.size) + " " + p.hash.hex() + " " + p.path + "\n" : "- " + p.path + "\n";
    return out;
  }

  static std::optional<Manifest> parse(const std::string& text) {
    std::istringstream in(text);
    std::string line;
    Manifest m;
    if (!std::getline(in, line) || line != "restyle-deps-1") return std::nullopt;
    if (!std::getline(in, line)) return std::nullopt;
    std::optional<Hash128> key = Hash128::fromHex(line);
    if (!key) return std::nullopt;
    m.spirv_key = *key;
    while (std::getline(in, line)) {
      Probe p;
      if (startsWith(line, "- ") && line.size() > 2) {
        p.path = line.substr(2);
      } else if (startsWith(line, "+ ")) {
        size_t size_end = line.find(' ', 2);
        if (size_end == std::string::npos || size_end == 2 || line.size() < size_end + 35) return std::nullopt;
        std::string size = line.substr(2, size_end - 2);
        if (size.find_first_not_of("0123456789") != std::string::npos || size.size() > 18) return std::nullopt;
        std::optional<Hash128> hash = Hash128::fromHex(std::string_view(line).substr(size_end + 1, 32));
        if (!hash || line[size_end + 33] != ' ') return std::nullopt;
        p.present = true;
        p.size = std::stoull(size);
        p.hash = *hash;
        p.path = line.substr(size_end + 34);
      } else {
        return std::nullopt;
      }
      if (p.path.empty() || p.path[0] != '/') return std::nullopt;
      m.probes.push_back(std::move(p));
    }
    if (m.probes.empty() || !m.probes[0].present) return std::nullopt;  // the main file comes first
    return m;
  }

  // True when every probe finds what it found before; then `files` gets the
  // files read, in the order the compile read them.
  bool stillHolds(std::vector<std::string>& files) const {
    files.clear();
    for (const Probe& p : probes) {
      std::error_code ec;
      if (fs::is_regular_file(p.path, ec) != p.present) return false;
      if (!p.present) continue;
      std::string why;
      std::optional<std::string> text = readFile(p.path, why);
      if (!text || text->size() != p.size || Hash128::of(*text) != p.hash) return false;
      files.push_back(p.path);
    }
    return true;
  }
};

// ---- sources and includes

// Every path one compile() probes and every file it reads, each read once:
// the preprocess pass and the compile pass see the same bytes, and the
// manifest records exactly what both saw.
struct SourceSnapshot {
  struct Entry {
    std::optional<std::string> text;  // nullopt: not a regular file there
    bool unreadable = false;          // a file that could not be read
  };
  std::map<std::string, Entry> entries;  // absolute path -> what is there (node addresses are stable)
  std::vector<std::string> probe_order;  // first-probe order, main file first
  std::vector<std::string> order;        // the files read, in first-read order
  bool any_unreadable = false;

  // The contents at `path`; nullptr with `why` set when there is no file or
  // it cannot be read (`*missing` tells which).
  const std::string* get(const std::string& path, std::string& why, bool* missing = nullptr) {
    auto it = entries.find(path);
    if (it == entries.end()) {
      Entry entry;
      std::error_code ec;
      if (fs::is_regular_file(path, ec)) {
        entry.text = readFile(path, why);
        entry.unreadable = !entry.text;
        any_unreadable |= entry.unreadable;
      } else {
        why = fs::exists(path, ec) ? "not a regular file" : "no such file";
      }
      it = entries.emplace(path, std::move(entry)).first;
      probe_order.push_back(path);
      if (it->second.text) order.push_back(path);
    }
    if (missing) *missing = !it->second.text && !it->second.unreadable;
    if (!it->second.text && why.empty()) why = it->second.unreadable ? "unreadable" : "no such file";
    return it->second.text ? &*it->second.text : nullptr;
  }

  Manifest manifest(const Hash128& spirv_key) const {
    Manifest m;
    m.spirv_key = spirv_key;
    for (const std::string& path : probe_order) {
      const Entry& entry = entries.at(path);
      Manifest::Probe probe;
      probe.path = path;
      probe.present = entry.text.has_value();
      if (probe.present) {
        probe.size = entry.text->size();
        probe.hash = Hash128::of(*entry.text);
      }
      m.probes.push_back(std::move(probe));
    }
    return m;
  }
};

// "name": the including file's directory, then include_dirs.
// <name>: include_dirs. glslang asks includeLocal first for "" includes and
// falls back to includeSystem, so includeLocal looks only beside the includer.
class FileIncluder : public glslang::TShader::Includer {
 public:
  FileIncluder(SourceSnapshot& files, std::vector<std::string> include_dirs)
      : files_(files), include_dirs_(std::move(include_dirs)) {}

  IncludeResult* includeLocal(const char* header_name, const char* includer_name, size_t depth) override {
    last_local_.clear();
    if (depth > kMaxIncludeDepth) return tooDeep();
    fs::path header(header_name);
    if (header.is_absolute()) return tryPath(header.lexically_normal().string());
    fs::path includer(includer_name ? includer_name : "");
    // The preamble has no file name: its "" includes only search include_dirs.
    if (!includer.is_absolute()) return nullptr;
    last_local_ = includer.parent_path().string();
    return tryPath((includer.parent_path() / header).lexically_normal().string());
  }

  IncludeResult* includeSystem(const char* header_name, const char* includer_name, size_t depth) override {
    if (depth > kMaxIncludeDepth) return tooDeep();
    fs::path header(header_name);
    std::string searched = last_local_;
    last_local_.clear();
    if (!header.is_absolute()) {
      for (const std::string& dir : include_dirs_) {
        if (IncludeResult* found = tryPath((fs::path(dir) / header).lexically_normal().string())) return found;
        searched += (searched.empty() ? "" : ", ") + dir;
      }
    }
    // glslang appends " for header name: NAME" to this text.
    std::string message = header.is_absolute() ? "file not found"
                          : searched.empty()   ? "file not found (no include directories)"
                                               : "file not found in " + searched;
    return failure(std::move(message));
  }

  void releaseInclude(IncludeResult* result) override {
    if (!result) return;
    delete static_cast<std::string*>(result->userData);
    delete result;
  }

 private:
  IncludeResult* tryPath(const std::string& path) {
    std::string why;
    bool missing = false;
    const std::string* text = files_.get(path, why, &missing);
    if (!text) return missing ? nullptr : failure("cannot read " + path + ": " + why);
    return new IncludeResult(path, text->data(), text->size(), nullptr);
  }

  IncludeResult* failure(std::string message) {
    auto* owned = new std::string(std::move(message));
    return new IncludeResult("", owned->data(), owned->size(), owned);
  }

  IncludeResult* tooDeep() {
    return failure("includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " (recursive include?)");
  }

  SourceSnapshot& files_;
  std::vector<std::string> include_dirs_;
  std::string last_local_;  // directory includeLocal just searched, for includeSystem's message
};

// ---- errors

// One glslang info-log line ("ERROR: /abs/f.frag:12: 'x' : undeclared
// identifier") as "/abs/f.frag:12: 'x' : undeclared identifier". Strings
// without a name appear as their number: 0 is the main file, -1 the preamble.
// Returns nullopt for lines that are not errors (warnings, the summary).
std::optional<std::string> convertLogLine(std::string_view line, const std::vector<std::string>& known_files,
                                          const std::string& main_file) {
  while (!line.empty() && (line.back() == ' ' || line.back() == '\r' || line.back() == '\t')) line.remove_suffix(1);
  std::string_view body;
  if (startsWith(line, "ERROR: "))
    body = line.substr(7);
  else if (startsWith(line, "INTERNAL ERROR: ") || startsWith(line, "UNIMPLEMENTED: "))
    body = line.substr(line.find(": ") + 2);
  else
    return std::nullopt;
  // "N compilation errors.  No code generated." and the cascade terminator
  // carry nothing the real errors did not say.
  if (body.find("compilation errors.") != std::string_view::npos && body.find(':') == std::string_view::npos)
    return std::nullopt;
  if (body.ends_with(": '' : compilation terminated")) return std::nullopt;

  auto lineNumberAt = [&](size_t pos, size_t& end) -> bool {  // ":123:" at pos
    if (pos >= body.size() || body[pos] != ':') return false;
    end = pos + 1;
    while (end < body.size() && body[end] >= '0' && body[end] <= '9') ++end;
    return end > pos + 1 && end < body.size() && body[end] == ':';
  };
  auto rest = [&](size_t colon) {
    std::string_view r = body.substr(colon + 1);
    while (!r.empty() && r.front() == ' ') r.remove_prefix(1);
    return std::string(r);
  };
  // Known names first: a path may itself contain ':'.
  for (const std::string& file : known_files) {
    size_t end;
    if (startsWith(body, file) && lineNumberAt(file.size(), end))
      return file + std::string(body.substr(file.size(), end - file.size())) + ": " + rest(end);
  }
  size_t end;
  for (size_t pos = body.find(':'); pos != std::string_view::npos; pos = body.find(':', pos + 1)) {
    if (!lineNumberAt(pos, end)) continue;
    std::string_view name = body.substr(0, pos);
    std::string file = name == "0" ? main_file : name == "-1" ? "<preamble>" : std::string(name);
    return file + std::string(body.substr(pos, end - pos)) + ": " + rest(end);
  }
  // No location (link errors such as a missing entry point): the whole file.
  return main_file + ":0: " + std::string(body);
}

void appendError(std::string& error, const std::string& line) {
  if (!error.empty()) error += '\n';
  error += line;
}

void appendLog(const char* log, const SourceSnapshot& files, const std::string& main_file, std::string& error) {
  std::string_view text = log ? log : "";
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    if (std::optional<std::string> converted = convertLogLine(line, files.order, main_file))
      appendError(error, *converted);
  }
}

void configure(glslang::TShader& shader, EShLanguage stage, const char* const* text, const int* length,
               const char* const* name, const std::string& preamble) {
  shader.setStringsWithLengthsAndNames(text, length, name, 1);
  shader.setPreamble(preamble.c_str());
  shader.setEnvInput(glslang::EShSourceGlsl, stage, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
  shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
}

}  // namespace

struct ShaderCompiler::Impl {
  std::string cache_dir;
  std::mutex memory_mutex;
  std::unordered_map<Hash128, std::vector<uint32_t>, Hash128Hasher> spirv;  // by SPIR-V key
  std::unordered_map<Hash128, Manifest, Hash128Hasher> manifests;           // by request key

  std::optional<std::vector<uint32_t>> findSpirv(const Hash128& key) {
    {
      std::lock_guard lock(memory_mutex);
      auto it = spirv.find(key);
      if (it != spirv.end()) return it->second;
    }
    if (cache_dir.empty()) return std::nullopt;
    std::optional<std::vector<uint32_t>> words = loadSpirvFile((fs::path(cache_dir) / (key.hex() + ".spv")).string());
    if (words) {
      std::lock_guard lock(memory_mutex);
      spirv.emplace(key, *words);
    }
    return words;
  }

  std::optional<Manifest> findManifest(const Hash128& request) {
    {
      std::lock_guard lock(memory_mutex);
      auto it = manifests.find(request);
      if (it != manifests.end()) return it->second;
    }
    if (cache_dir.empty()) return std::nullopt;
    std::string why;
    std::optional<std::string> text = readFile((fs::path(cache_dir) / (request.hex() + ".dep")).string(), why);
    return text ? Manifest::parse(*text) : std::nullopt;
  }

  void remember(const Hash128& request, const Manifest& manifest, const std::vector<uint32_t>& words,
                bool spirv_on_disk) {
    if (!cache_dir.empty()) {
      if (!spirv_on_disk) storeFile(cache_dir, manifest.spirv_key.hex() + ".spv", asBytes(words));
      // A path with a line break cannot be written in the manifest's format.
      bool writable = true;
      for (const Manifest::Probe& p : manifest.probes) writable &= p.path.find_first_of("\r\n") == std::string::npos;
      if (writable) storeFile(cache_dir, request.hex() + ".dep", manifest.serialize());
    }
    std::lock_guard lock(memory_mutex);
    spirv.emplace(manifest.spirv_key, words);
    manifests.insert_or_assign(request, manifest);
  }
};

ShaderCompiler::ShaderCompiler(std::string cache_dir) : impl_(std::make_unique<Impl>()) {
  impl_->cache_dir = std::move(cache_dir);
}

ShaderCompiler::~ShaderCompiler() = default;

std::string ShaderCompiler::defaultCacheDir() {
  // XDG: a relative $XDG_CACHE_HOME is invalid and must be ignored.
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && xdg[0] == '/') return (fs::path(xdg) / "restyle" / "spirv").string();
  const char* home = std::getenv("HOME");
  if (home && home[0] == '/') return (fs::path(home) / ".cache" / "restyle" / "spirv").string();
  return "";
}

bool ShaderCompiler::compile(const CompileRequest& request, CompileResult& result, std::string& error) {
  result = CompileResult{};
  error.clear();

  const std::string main_file = absolutePath(request.path);
  std::vector<std::string> include_dirs;
  for (const std::string& dir : request.include_dirs) include_dirs.push_back(absolutePath(dir));
  const Hash128 request_key = requestKey(request.stage, main_file, request.preamble, include_dirs);

  // Fast path: the files are as the last compile of this request saw them.
  if (std::optional<Manifest> manifest = impl_->findManifest(request_key)) {
    std::vector<std::string> files;
    if (manifest->stillHolds(files)) {
      if (std::optional<std::vector<uint32_t>> words = impl_->findSpirv(manifest->spirv_key)) {
        result.spirv = std::move(*words);
        result.files = std::move(files);
        result.from_cache = true;
        std::lock_guard lock(impl_->memory_mutex);
        impl_->manifests.try_emplace(request_key, std::move(*manifest));
        return true;
      }
    }
  }

  std::call_once(glslang_once, [] { glslang::InitializeProcess(); });
  SourceSnapshot files;
  std::string why;
  const std::string* main_text = files.get(main_file, why);
  if (!main_text) {
    result.files = {main_file};
    error = main_file + ":0: cannot read shader source: " + why;
    return false;
  }
  FileIncluder includer(files, include_dirs);

  const EShLanguage stage = toGlslang(request.stage);
  const char* text = main_text->data();
  const int length = static_cast<int>(main_text->size());
  const char* name = main_file.c_str();
  const TBuiltInResource* limits = GetDefaultResources();

  // Pass 1: preprocess, for the key (and every file the shader reads).
  std::string preprocessed;
  {
    std::lock_guard lock(glslang_mutex);
    glslang::TShader shader(stage);
    configure(shader, stage, &text, &length, &name, request.preamble);
    bool ok =
        shader.preprocess(limits, kDefaultGlslVersion, ENoProfile, false, false, kMessages, &preprocessed, includer);
    if (!ok) {
      result.files = files.order;
      appendLog(shader.getInfoLog(), files, main_file, error);
      if (error.empty()) error = main_file + ":0: preprocessing failed";
      return false;
    }
  }
  result.files = files.order;
  const Hash128 spirv_key = spirvKey(request.stage, preprocessed);
  // A file that could not be read must be looked at again next time.
  auto remember = [&](bool spirv_on_disk) {
    if (!files.any_unreadable) impl_->remember(request_key, files.manifest(spirv_key), result.spirv, spirv_on_disk);
  };

  if (std::optional<std::vector<uint32_t>> words = impl_->findSpirv(spirv_key)) {
    result.spirv = std::move(*words);
    result.from_cache = true;
    remember(true);
    return true;
  }

  // Pass 2: compile the same snapshot (the includer serves files already read).
  {
    std::lock_guard lock(glslang_mutex);
    glslang::TShader shader(stage);
    configure(shader, stage, &text, &length, &name, request.preamble);
    if (!shader.parse(limits, kDefaultGlslVersion, false, kMessages, includer)) {
      appendLog(shader.getInfoLog(), files, main_file, error);
      if (error.empty()) error = main_file + ":0: compilation failed";
      return false;
    }
    // The program must die before the shader it links (glslang's rule).
    glslang::TProgram program;
    program.addShader(&shader);
    if (!program.link(kMessages)) {
      appendLog(program.getInfoLog(), files, main_file, error);
      if (error.empty()) error = main_file + ":0: link failed";
      return false;
    }
    glslang::SpvOptions options;
    options.generateDebugInfo = false;
    options.disableOptimizer = true;
    options.validate = false;
    spv::SpvBuildLogger logger;
    glslang::GlslangToSpv(*program.getIntermediate(stage), result.spirv, &logger, &options);
    // The logger collects "error: ..." lines and "Missing functionality: ..."
    // for features the translator cannot express; both mean bad SPIR-V.
    std::istringstream messages(logger.getAllMessages());
    for (std::string line; std::getline(messages, line);)
      if (startsWith(line, "error: ") || startsWith(line, "Missing functionality: "))
        appendError(error, main_file + ":0: SPIR-V generation: " + line);
    if (!error.empty() || result.spirv.empty()) {
      if (error.empty()) error = main_file + ":0: SPIR-V generation produced no code";
      result.spirv.clear();
      return false;
    }
  }
  remember(false);
  return true;
}

}  // namespace restyle::vk
