#include "scene/rsf_chunks.h"

#include <cstring>
#include <iterator>

namespace restyle::scene {

namespace {

constexpr size_t kChunkHeader = 16;  // tag, reserved, payload size
// The chunk kinds in the order they are written and must be read.
constexpr uint32_t kChunkOrder[] = {kImageChunkTag};

template <class T>
void put(std::vector<uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof v);
}

int orderOf(uint32_t tag) {
  for (size_t i = 0; i < std::size(kChunkOrder); ++i)
    if (kChunkOrder[i] == tag) return int(i);
  return -1;
}

std::string tagName(uint32_t tag) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    const char c = char((tag >> (8 * i)) & 0xff);
    if (c >= 0x20 && c < 0x7f) s[size_t(i)] = c;
  }
  return s;
}

// Parses one known chunk; on failure why says what is wrong with it.
bool readChunk(uint32_t tag, const uint8_t* data, size_t size, FrameExtras& extras, std::string& why) {
  switch (tag) {
    case kImageChunkTag: return readImageChunk(data, size, extras.image, why);
  }
  why = "unknown chunk";
  return false;
}

}  // namespace

void writeFrameChunks(const FrameExtras& extras, std::vector<uint8_t>& out) {
  const uint32_t count = extras.image.empty() ? 0 : 1;
  put(out, count);
  if (!extras.image.empty()) {
    put(out, kImageChunkTag);
    put(out, uint32_t(0));
    const size_t size_at = out.size();
    put(out, uint64_t(0));
    writeImageChunk(extras.image, out);
    const uint64_t size = out.size() - size_at - 8;
    std::memcpy(out.data() + size_at, &size, 8);
  }
}

bool readFrameChunks(const uint8_t* data, size_t size, FrameExtras& extras, size_t& used, std::string& why) {
  extras = {};
  uint32_t count = 0;
  if (size < 4) {
    why = "truncated chunk count";
    return false;
  }
  std::memcpy(&count, data, 4);
  size_t at = 4;
  int last = -1;
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t tag = 0, reserved = 0;
    uint64_t n = 0;
    if (size - at < kChunkHeader) {
      why = "truncated chunk header";
      return false;
    }
    std::memcpy(&tag, data + at, 4);
    std::memcpy(&reserved, data + at + 4, 4);
    std::memcpy(&n, data + at + 8, 8);
    at += kChunkHeader;
    const int order = orderOf(tag);
    std::string detail;
    if (order < 0) detail = "unknown chunk";
    else if (order <= last) detail = "repeated or misordered chunk";
    else if (reserved != 0) detail = "reserved word not 0";
    else if (n > size - at) detail = "payload of " + std::to_string(n) + " bytes larger than the file";
    if (detail.empty()) readChunk(tag, data + at, size_t(n), extras, detail);  // detail says why it failed
    if (!detail.empty()) {
      why = "chunk " + std::to_string(i) + " \"" + tagName(tag) + "\": " + detail;
      return false;
    }
    last = order;
    at += size_t(n);
  }
  used = at;
  return true;
}

}  // namespace restyle::scene
