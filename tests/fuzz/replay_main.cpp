// Runs LLVMFuzzerTestOneInput over every file given on the command line, and
// every file under every directory given, so that a fuzz corpus replays as a
// plain test without libFuzzer (any compiler). Exits non-zero when no input
// was found; a failing input aborts inside the target.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace fs = std::filesystem;

namespace {

bool runOne(const fs::path& p) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(p, ec);
  std::ifstream f(p, std::ios::binary);
  if (ec || !f) {
    std::fprintf(stderr, "%s: cannot open\n", p.c_str());
    return false;
  }
  // Exactly the input's size, so that a sanitizer sees any read past its
  // end; null for an empty input, as libFuzzer may pass.
  std::unique_ptr<uint8_t[]> bytes(size ? new uint8_t[size] : nullptr);
  if (size && !f.read(reinterpret_cast<char*>(bytes.get()), std::streamsize(size))) {
    std::fprintf(stderr, "%s: read error\n", p.c_str());
    return false;
  }
  std::fprintf(stderr, "%s (%ju bytes)\n", p.c_str(), size);
  LLVMFuzzerTestOneInput(bytes.get(), size_t(size));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
    return 2;
  }
  size_t ran = 0;
  bool ok = true;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> files;
      for (auto it = fs::recursive_directory_iterator(arg, ec); !ec && it != fs::recursive_directory_iterator();
           it.increment(ec))
        if (it->is_regular_file(ec)) files.push_back(it->path());
      if (ec) {
        std::fprintf(stderr, "%s: %s\n", arg.c_str(), ec.message().c_str());
        ok = false;
      }
      std::sort(files.begin(), files.end());
      for (const fs::path& p : files) {
        ok = runOne(p) && ok;
        ran++;
      }
    } else if (fs::is_regular_file(arg, ec)) {
      ok = runOne(arg) && ok;
      ran++;
    } else {
      std::fprintf(stderr, "%s: no such file or directory\n", arg.c_str());
      ok = false;
    }
  }
  std::fprintf(stderr, "ran %zu inputs\n", ran);
  if (ran == 0) {
    std::fprintf(stderr, "no inputs found\n");
    return 1;
  }
  return ok ? 0 : 1;
}
