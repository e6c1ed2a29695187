// libFuzzer target for the .rsf reader (scene/rsf.h) and scene::validate.
//
// An input that starts with 'R' is a capture file. It must be either refused
// with a reason, leaving no frames, or accepted as frames that validate, that
// serialize back (in the file's own version) to the very bytes that were read
// (the six pad bytes of each batch aside: the reader ignores them, the writer
// writes zeros), and that parse again to the same frames.
//
// Any other input describes one Stream field by field (see streamFrom), with
// references that may be anything. statsOf() and validate() must not read
// out of range on it; when validate() accepts it every range it names is
// read, and its serialization must load; when validate() refuses it, so must
// the loader.
//
// Anything else aborts, so the fuzzer and the corpus replay report it.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unordered_set>
#include <vector>

#include "scene/rsf.h"

namespace {

using restyle::scene::Stream;

[[noreturn]] void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "rsf_fuzz: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

constexpr size_t kFileHeader = 16, kBatchBytes = 52;
// A batch's padding: 6 bytes from offset 2; from version 3 its first byte is
// the eye space, and 5 bytes from offset 3 are padding.
size_t padAt(uint32_t version) { return version >= 3 ? 3 : 2; }
// The frame header: 60 bytes in version 1, 80 (with the clear colour) in
// version 2, 108 (with the draws not captured) from version 3.
size_t frameHeader(uint32_t version) { return version >= 3 ? 108 : version == 2 ? 80 : 60; }

using restyle::scene::FrameExtras;

std::vector<uint8_t> serializeCapture(const std::vector<Stream>& frames,
                                      uint32_t version = restyle::scene::kRsfVersion,
                                      const std::vector<FrameExtras>* extras = nullptr) {
  uint8_t header[kFileHeader] = {'R', 'E', 'S', 'T', 'Y', 'L', 'E', 0x1a};
  const uint32_t count = uint32_t(frames.size());
  std::memcpy(header + 8, &version, 4);
  std::memcpy(header + 12, &count, 4);
  std::vector<uint8_t> out(header, header + kFileHeader);
  std::unordered_set<uint64_t> texels_written;  // each texture version's texels once per file, as the writer does
  for (size_t i = 0; i < frames.size(); ++i)
    serializeStream(frames[i], out, version, extras ? &(*extras)[i] : nullptr, &texels_written);
  return out;
}

// The bytes of a frame's chunk list (version 4 on): its count, and the image
// chunk's header, size fields and pixels.
size_t chunkBytes(const FrameExtras& e) {
  return 4 + (e.image.empty() ? 0 : 16 + 12 + e.image.rgba.size());
}

// The bytes of a frame's textures (version 4 on), the texels of each
// version only the first time the file holds it (`seen`).
size_t textureBytes(const Stream& s, std::unordered_set<uint64_t>& seen) {
  size_t n = 8;
  for (const auto& t : s.textures)
    n += 4 + 8 + 7 * 4 + 1 + (t.rgba && seen.insert(t.version).second ? t.rgba->size() : 0);
  return n;
}

// Zeroes the pad bytes of every batch of a serialized capture of frames.
void zeroPads(std::vector<uint8_t>& bytes, const std::vector<Stream>& frames, const std::vector<FrameExtras>& extras,
              uint32_t version) {
  size_t at = kFileHeader;
  std::unordered_set<uint64_t> seen;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Stream& s = frames[i];
    at += frameHeader(version);
    for (size_t b = 0; b < s.batches.size(); ++b, at += kBatchBytes) {
      if (at + kBatchBytes > bytes.size()) fail("batch table runs past the input");
      std::memset(bytes.data() + at + padAt(version), 0, 8 - padAt(version));  // the padding ends at byte 8
    }
    at += s.transforms.size() * sizeof(restyle::scene::Transform) +
          s.states.size() * (version >= 4 ? sizeof(restyle::scene::RenderState) : restyle::scene::kRenderStateSizeV3) +
          s.data.size() * sizeof(float) + s.indices.size() * sizeof(uint32_t);
    if (version >= 4) at += textureBytes(s, seen) + chunkBytes(extras[i]);
  }
  if (at != bytes.size()) fail("frames do not account for every byte", std::to_string(at) + " of " + std::to_string(bytes.size()));
}

// Reads every vertex and index a valid stream's batches name, so that a
// sanitizer sees any range validate() should have refused.
void touchRanges(const Stream& s) {
  volatile float sink = 0;
  for (const restyle::scene::Batch& b : s.batches) {
    const uint32_t stride = restyle::scene::layoutOf(b.attribs).stride;
    const float* v = s.vertices(b);
    for (uint64_t k = 0; k < uint64_t(b.vertex_count) * stride; ++k) sink = sink + v[k];
    const uint32_t* idx = s.batchIndices(b);
    for (uint32_t k = 0; k < b.index_count; ++k) sink = sink + v[uint64_t(idx[k]) * stride + stride - 1];
  }
  (void)sink;
}

void checkStats(const Stream& s) {
  const restyle::scene::StreamStats st = restyle::scene::statsOf(s);
  if (st.batches != s.batches.size() || st.vertices != s.vertexCount()) fail("statsOf disagrees with the stream");
  if (st.distinct_transforms > s.transforms.size() || st.distinct_states > s.states.size() ||
      st.distinct_modelviews > st.distinct_transforms)
    fail("statsOf counts more distinct entries than there are");
}

// Takes fixed-width values from the front of the input; zeros once it runs out.
class Bytes {
 public:
  Bytes(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  template <class T>
  T get() {
    T v{};
    const size_t k = n_ < sizeof v ? n_ : sizeof v;
    if (k) std::memcpy(&v, p_, k);
    p_ += k;
    n_ -= k;
    return v;
  }

 private:
  const uint8_t* p_;
  size_t n_;
};

// A stream from raw bytes: small array sizes, batch fields taken whole (so
// kinds, attribute bits, offsets and counts can be anything).
//
// With bit 7 of the first byte set, a large stream instead: 8 times the
// batches, 16384 indices (the input's pattern repeated, values below 65, with
// one index anywhere set to any value) and batch fields reduced to mostly
// valid ranges, so that batches share long index ranges and validate() takes
// its block-maxima path.
constexpr uint32_t kBigBatches = 8, kBigIndices = 16384, kBigVertices = 65, kBigFloats = 64 * 47;

Stream streamFrom(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  Stream s;
  const uint8_t shape = in.get<uint8_t>();
  const bool big = shape & 0x80;
  s.frame = in.get<uint64_t>();
  s.context = in.get<uint32_t>();
  s.end = restyle::scene::FrameEnd(in.get<uint8_t>());
  s.batches.resize((shape & 7) * (big ? kBigBatches : 1));
  s.transforms.resize((shape >> 3) & 3);
  s.states.resize((shape >> 5) & 3);
  s.data.resize(in.get<uint8_t>());
  s.indices.resize(in.get<uint8_t>() & 63);
  for (restyle::scene::Batch& b : s.batches) {
    b.primitive = restyle::scene::Primitive(in.get<uint8_t>());
    b.source.kind = restyle::scene::SourceKind(in.get<uint8_t>());
    b.attribs = in.get<uint32_t>();
    b.vertex_count = in.get<uint32_t>();
    b.index_count = in.get<uint32_t>();
    b.data_offset = in.get<uint64_t>();
    b.index_offset = in.get<uint64_t>();
    b.transform = in.get<uint32_t>();
    b.state = in.get<uint32_t>();
    b.source.id = in.get<uint32_t>();
    b.source.version = in.get<uint32_t>();
    if (big) {
      b.primitive = restyle::scene::Primitive(uint8_t(b.primitive) % 4);
      b.source.kind = restyle::scene::SourceKind(uint8_t(b.source.kind) % 5);
      b.attribs &= restyle::scene::kAttribAllMask;
      b.vertex_count %= kBigVertices + 1;
      b.data_offset %= 8;
      b.index_offset %= kBigIndices + 2;
      b.index_count %= kBigIndices + 2;
      b.transform %= uint32_t(s.transforms.size()) + 1;
      b.state %= uint32_t(s.states.size()) + 1;
    }
  }
  for (restyle::scene::Transform& t : s.transforms) t.modelview[0] = t.projection[5] = in.get<float>();
  for (restyle::scene::RenderState& st : s.states) st.enables = in.get<uint32_t>();
  for (float& f : s.data) f = in.get<float>();
  for (uint32_t& i : s.indices) i = in.get<uint32_t>();
  if (big) {
    s.data.resize(kBigFloats, 0.0f);
    std::vector<uint32_t> pattern(s.indices.begin(), s.indices.end());
    if (pattern.empty()) pattern.push_back(0);
    s.indices.resize(kBigIndices);
    for (uint32_t k = 0; k < kBigIndices; ++k) s.indices[k] = pattern[k % pattern.size()] % kBigVertices;
    const uint32_t at = in.get<uint32_t>() % kBigIndices;
    s.indices[at] = in.get<uint32_t>();
  }
  // Last, so that older inputs keep their meaning: the clear colour and
  // flag, then the draws not captured and the batches' eye spaces (zero,
  // as before, once the input runs out).
  for (float& c : s.clear_color) c = in.get<float>();
  s.cleared = in.get<uint8_t>() & 1;
  for (uint32_t& d : s.not_captured.draws) d = in.get<uint32_t>();
  s.not_captured.vertices = in.get<uint64_t>();
  for (restyle::scene::Batch& b : s.batches) b.eye_space = restyle::scene::EyeSpace(in.get<uint8_t>() % 5);
  return s;
}

void fuzzStream(const uint8_t* data, size_t size) {
  const Stream s = streamFrom(data, size);
  checkStats(s);
  const std::string why = restyle::scene::validate(s);
  if (why.empty()) touchRanges(s);

  std::vector<uint8_t> bytes = serializeCapture({s});
  std::vector<Stream> frames;
  std::string error;
  const bool loaded = restyle::scene::parseCapture(bytes.data(), bytes.size(), frames, error);
  if (why.empty() && !loaded) fail("the loader refuses a stream that validates", error);
  if (!why.empty() && loaded) fail("the loader accepts a stream that does not validate", why);
  if (loaded && serializeCapture(frames) != bytes) fail("a valid stream does not round-trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0 || data[0] != 'R') {
    fuzzStream(data, size);
    return 0;
  }
  std::vector<Stream> frames;
  std::vector<FrameExtras> extras;
  std::string error;
  if (!restyle::scene::parseCapture(data, size, frames, error, &extras)) {
    if (error.empty()) fail("refused without a reason");
    if (!frames.empty()) fail("refused but left frames behind");
    return 0;
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    const Stream& s = frames[i];
    const std::string why = restyle::scene::validate(s);
    if (!why.empty()) fail("accepted a frame that does not validate", "frame " + std::to_string(i) + ": " + why);
    checkStats(s);
    touchRanges(s);
  }
  uint32_t version = 0;
  std::memcpy(&version, data + 8, 4);  // accepted, so the header is there
  if (version < restyle::scene::kRsfOldestVersion || version > restyle::scene::kRsfVersion)
    fail("accepted an unsupported version", std::to_string(version));
  if (version < 2)
    for (const Stream& s : frames)
      if (s.cleared || s.clear_color != std::array<float, 4>{0, 0, 0, 0}) fail("a version 1 frame has a clear colour");
  if (version < 3)
    for (const Stream& s : frames) {
      if (s.not_captured.total() || s.not_captured.vertices) fail("an old frame has draws not captured");
      for (const restyle::scene::Batch& b : s.batches)
        if (b.eye_space != restyle::scene::EyeSpace::FixedFunction) fail("an old frame's batch has an eye space");
    }

  // The writer gives back the bytes that were read.
  if (extras.size() != frames.size()) fail("not one chunk list per frame");
  for (const FrameExtras& e : extras) {
    if (version < 4 && !e.empty()) fail("an old frame has chunks");
    if (!e.image.empty() && e.image.rgba.size() != size_t(e.image.width) * e.image.height * 4)
      fail("an image's pixels do not match its size");
  }
  std::vector<uint8_t> again = serializeCapture(frames, version, &extras);
  std::vector<uint8_t> input(data, data + size);
  zeroPads(input, frames, extras, version);
  if (again != input) fail("serializing the parsed frames does not give the input back");

  // And those bytes parse to the same frames.
  std::vector<Stream> reparsed;
  std::vector<FrameExtras> reparsed_extras;
  if (!restyle::scene::parseCapture(again.data(), again.size(), reparsed, error, &reparsed_extras))
    fail("the re-serialized capture is refused", error);
  if (reparsed.size() != frames.size()) fail("re-parse gives a different frame count");
  if (serializeCapture(reparsed, version, &reparsed_extras) != again) fail("re-parse does not round-trip");
  return 0;
}
