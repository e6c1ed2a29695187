// The texture chunk of .rsf frames (version 4): scene/rsf_io.h.
#include "scene/rsf_io.h"

namespace restyle::scene::rsf {

void putTextures(const Stream& s, std::vector<uint8_t>& out, std::unordered_set<uint64_t>* written) {
  put(out, uint64_t(s.textures.size()));
  for (const ProgramTexture& t : s.textures) {
    put(out, t.name);
    put(out, t.version);
    const uint32_t words[8] = {t.base_format, t.width, t.height, t.min_filter, t.mag_filter, t.wrap_s, t.wrap_t, 0};
    for (int i = 0; i < 7; ++i) put(out, words[i]);
    const bool texels = !written || written->insert(t.version).second;
    put(out, uint8_t(texels ? 1 : 0));
    if (texels && t.rgba) putArray(out, *t.rgba);
  }
}

bool getTextures(Reader& r, Stream& s, TexelTable& seen, std::string& why) {
  constexpr size_t kRecord = 4 + 8 + 7 * 4 + 1;
  uint64_t n = 0;
  if (!r.get(n) || n > r.left() / kRecord) {
    why = "texture count larger than the file";
    return false;
  }
  s.textures.resize(n);
  for (ProgramTexture& t : s.textures) {
    uint8_t texels = 0;
    if (!r.get(t.name) || !r.get(t.version) || !r.get(t.base_format) || !r.get(t.width) || !r.get(t.height) ||
        !r.get(t.min_filter) || !r.get(t.mag_filter) || !r.get(t.wrap_s) || !r.get(t.wrap_t) || !r.get(texels)) {
      why = "truncated texture";
      return false;
    }
    if (texels > 1) {
      why = "bad texel flag " + std::to_string(texels);
      return false;
    }
    const uint64_t bytes = uint64_t(t.width) * t.height * 4;
    if (texels) {
      if (t.width > 16384 || t.height > 16384 || bytes > r.left()) {
        why = "texture " + std::to_string(t.name) + " larger than the file";
        return false;
      }
      auto data = std::make_shared<std::vector<uint8_t>>(r.here(), r.here() + bytes);
      r.skip(size_t(bytes));
      seen[t.version] = data;
      t.rgba = std::move(data);
      continue;
    }
    auto it = seen.find(t.version);
    if (it == seen.end()) {
      why = "texture " + std::to_string(t.name) + " refers to texels no earlier frame holds";
      return false;
    }
    t.rgba = it->second;  // its size is checked by validate()
  }
  return true;
}

}  // namespace restyle::scene::rsf
