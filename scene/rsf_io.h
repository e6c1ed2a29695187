// The byte-level pieces of the .rsf reader and writer (scene/rsf.cpp and
// the chunks in files of their own), internal to scene/.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "scene/stream.h"

namespace restyle::scene::rsf {

template <class T>
void put(std::vector<uint8_t>& out, const T& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof v);
}
template <class T, class A>
void putArray(std::vector<uint8_t>& out, const std::vector<T, A>& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(v.data());
  out.insert(out.end(), p, p + v.size() * sizeof(T));
}

// Reads from a byte range, never past its end.
class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  size_t left() const { return n_ - at_; }
  size_t at() const { return at_; }
  template <class T>
  bool get(T& v) {
    if (left() < sizeof v) return false;
    std::memcpy(&v, p_ + at_, sizeof v);
    at_ += sizeof v;
    return true;
  }
  // Reads count elements of T into v, refusing counts the remaining bytes cannot hold.
  template <class T, class A>
  bool getArray(std::vector<T, A>& v, uint64_t count) {
    if (count > left() / sizeof(T)) return false;
    v.resize(count);
    if (count) std::memcpy(v.data(), p_ + at_, count * sizeof(T));
    at_ += count * sizeof(T);
    return true;
  }
  // Reads count records of `size` bytes each into the first bytes of v's
  // elements (a struct that grew at its end since), the rest as constructed.
  template <class T>
  bool getPrefixes(std::vector<T>& v, uint64_t count, size_t size) {
    if (size > sizeof(T) || (size && count > left() / size)) return false;
    v.assign(count, T{});
    for (T& e : v) {
      std::memcpy(static_cast<void*>(&e), p_ + at_, size);
      at_ += size;
    }
    return true;
  }
  const uint8_t* here() const { return p_ + at_; }
  bool skip(size_t n) {
    if (n > left()) return false;
    at_ += n;
    return true;
  }

 private:
  const uint8_t* p_;
  size_t n_, at_ = 0;
};

// The frame's textures (version 4, after the indices): a u64 count, then
// per texture its name (u32), version (u64), base format, width, height,
// min and mag filter, wrap s and t (u32 each) and a u8: 1 when its
// width * height * 4 texel bytes follow, 0 when an earlier frame of the
// file held that version's texels. `written` (the writer's, per file; may
// be null: texels always written) and `seen` (the reader's) carry the
// versions from frame to frame.
using TexelTable = std::unordered_map<uint64_t, std::shared_ptr<const std::vector<uint8_t>>>;
void putTextures(const Stream& s, std::vector<uint8_t>& out, std::unordered_set<uint64_t>* written);
bool getTextures(Reader& r, Stream& s, TexelTable& seen, std::string& why);

}  // namespace restyle::scene::rsf
