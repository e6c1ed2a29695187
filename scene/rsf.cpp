#include "scene/rsf.h"

#include "scene/rsf_io.h"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <type_traits>

namespace restyle::scene {

namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the .rsf writer assumes a little-endian host");
static_assert(std::is_trivially_copyable_v<Transform> && sizeof(Transform) == 152, "Transform layout is part of the file format");
static_assert(std::is_trivially_copyable_v<RenderState> && sizeof(RenderState) == 1140,
              "RenderState layout is part of the file format: bump kRsfVersion when it changes");
static_assert(kRenderStateSizeV3 <= sizeof(RenderState), "version 4 states extend version 3's at their end");

constexpr char kMagic[8] = {'R', 'E', 'S', 'T', 'Y', 'L', 'E', '\x1a'};
constexpr uint32_t kFrameTag = 0x4D415246;  // "FRAM"
constexpr size_t kHeaderSize = 16;
constexpr size_t kFrameHeaderSizeV1 = 60;  // tag, frame, context, end, five counts
constexpr size_t kFrameHeaderSizeV2 = 80;  // version 2: and the clear colour and flag after end
constexpr size_t kFrameHeaderSize = 108;   // version 3: and the draws not captured (5 counts, vertices) after them
constexpr size_t kBatchSize = 52;          // as serializeStream writes a Batch
static_assert(kFrameHeaderSizeV1 == 4 + 8 + 4 + 4 + 5 * 8);
static_assert(kFrameHeaderSizeV2 == kFrameHeaderSizeV1 + 4 * 4 + 4);
static_assert(kFrameHeaderSize == kFrameHeaderSizeV2 + kNotCapturedCount * 4 + 8);
static_assert(kRsfOldestVersion == 1 && kRsfVersion == 4, "parseFrame and serializeStream know versions 1 to 4");
static_assert(kBatchSize == 1 + 1 + 6 + 3 * 4 + 2 * 8 + 4 * 4);
using rsf::put;
using rsf::putArray;
using rsf::Reader;

size_t frameHeaderSize(uint32_t version) {
  return version >= 3 ? kFrameHeaderSize : version == 2 ? kFrameHeaderSizeV2 : kFrameHeaderSizeV1;
}

bool parseFrame(Reader& r, uint32_t version, Stream& s, rsf::TexelTable& texels, FrameExtras& extras,
                std::string& why) {
  uint32_t tag = 0, context = 0, end = 0, cleared = 0;
  uint64_t frame = 0, nb = 0, nt = 0, ns = 0, nf = 0, ni = 0;
  std::array<float, 4> clear_color{0, 0, 0, 0};
  if (!r.get(tag) || tag != kFrameTag) { why = "missing frame tag"; return false; }
  if (!r.get(frame) || !r.get(context) || !r.get(end) ||
      (version >= 2 && (!r.get(clear_color) || !r.get(cleared))) ||
      (version >= 3 && (!r.get(s.not_captured.draws) || !r.get(s.not_captured.vertices))) || !r.get(nb) ||
      !r.get(nt) || !r.get(ns) ||
      !r.get(nf) || !r.get(ni)) {
    why = "truncated frame header";
    return false;
  }
  if (end >= kFrameEndCount) { why = "unknown frame end reason " + std::to_string(end); return false; }
  if (cleared > 1) { why = "bad cleared flag " + std::to_string(cleared); return false; }
  s.frame = frame;
  s.context = context;
  s.end = FrameEnd(end);
  s.clear_color = clear_color;  // checked by validate()
  s.cleared = cleared != 0;
  if (nb > r.left() / kBatchSize) { why = "batch count " + std::to_string(nb) + " larger than the file"; return false; }
  s.batches.resize(nb);
  for (Batch& b : s.batches) {
    uint8_t prim = 0, kind = 0, pad[6];  // version 3: pad[0] is the eye space
    if (!r.get(prim) || !r.get(kind) || !r.get(pad) || !r.get(b.attribs) || !r.get(b.vertex_count) ||
        !r.get(b.index_count) || !r.get(b.data_offset) || !r.get(b.index_offset) || !r.get(b.transform) ||
        !r.get(b.state) || !r.get(b.source.id) || !r.get(b.source.version)) {
      why = "truncated batch";
      return false;
    }
    if (prim >= kPrimitiveCount) { why = "unknown primitive kind " + std::to_string(prim); return false; }
    if (kind >= kSourceKindCount) { why = "unknown source kind " + std::to_string(kind); return false; }
    if (version >= 3 && pad[0] >= kEyeSpaceCount) { why = "unknown eye space " + std::to_string(pad[0]); return false; }
    b.primitive = Primitive(prim);
    b.source.kind = SourceKind(kind);
    b.eye_space = version >= 3 ? EyeSpace(pad[0]) : EyeSpace::FixedFunction;
    b.layer = version >= 4 ? uint16_t(pad[1] | pad[2] << 8) : 0;  // version 4: pad[1..2] is the depth layer
  }
  if (!r.getArray(s.transforms, nt)) { why = "transform count larger than the file"; return false; }
  if (!(version >= 4 ? r.getArray(s.states, ns) : r.getPrefixes(s.states, ns, kRenderStateSizeV3))) {
    why = "state count larger than the file";
    return false;
  }
  if (!r.getArray(s.data, nf)) { why = "vertex data larger than the file"; return false; }
  if (!r.getArray(s.indices, ni)) { why = "index count larger than the file"; return false; }
  if (version >= 4 && !rsf::getTextures(r, s, texels, why)) return false;
  size_t used = 0;
  if (version >= 4 && !(readFrameChunks(r.here(), r.left(), extras, used, why) && r.skip(used))) return false;
  why = validate(s);
  return why.empty();
}

}  // namespace

void serializeStream(const Stream& s, std::vector<uint8_t>& out, uint32_t version, const FrameExtras* extras,
                     std::unordered_set<uint64_t>* texels_written) {
  put(out, kFrameTag);
  put(out, uint64_t(s.frame));
  put(out, uint32_t(s.context));
  put(out, uint32_t(s.end));
  if (version >= 2) {
    put(out, s.clear_color);
    put(out, uint32_t(s.cleared ? 1 : 0));
  }
  if (version >= 3) {
    put(out, s.not_captured.draws);
    put(out, s.not_captured.vertices);
  }
  put(out, uint64_t(s.batches.size()));
  put(out, uint64_t(s.transforms.size()));
  put(out, uint64_t(s.states.size()));
  put(out, uint64_t(s.data.size()));
  put(out, uint64_t(s.indices.size()));
  for (const Batch& b : s.batches) {
    put(out, uint8_t(b.primitive));
    put(out, uint8_t(b.source.kind));
    const uint8_t layer_lo = version >= 4 ? uint8_t(b.layer & 0xff) : 0, layer_hi = version >= 4 ? uint8_t(b.layer >> 8) : 0;
    const uint8_t pad[6] = {uint8_t(version >= 3 ? uint8_t(b.eye_space) : 0), layer_lo, layer_hi, 0, 0, 0};
    put(out, pad);
    put(out, b.attribs); put(out, b.vertex_count); put(out, b.index_count);
    put(out, b.data_offset); put(out, b.index_offset);
    put(out, b.transform); put(out, b.state);
    put(out, b.source.id); put(out, b.source.version);
  }
  putArray(out, s.transforms);
  if (version >= 4) {
    putArray(out, s.states);
  } else {
    for (const RenderState& st : s.states) {
      const auto* p = reinterpret_cast<const uint8_t*>(&st);
      out.insert(out.end(), p, p + kRenderStateSizeV3);
    }
  }
  putArray(out, s.data);
  putArray(out, s.indices);
  if (version >= 4) rsf::putTextures(s, out, texels_written);
  if (version >= 4) writeFrameChunks(extras ? *extras : FrameExtras{}, out);
}

bool parseCapture(const uint8_t* data, size_t size, std::vector<Stream>& frames, std::string& error,
                  std::vector<FrameExtras>* extras) {
  frames.clear();
  if (extras) extras->clear();
  Reader r(data, size);
  char magic[8];
  uint32_t version = 0, count = 0;
  if (!r.get(magic) || std::memcmp(magic, kMagic, sizeof magic) != 0) {
    error = "not a restyle capture (bad magic)";
    return false;
  }
  if (!r.get(version) || !r.get(count)) { error = "truncated header"; return false; }
  if (version < kRsfOldestVersion || version > kRsfVersion) {
    error = "unsupported capture version " + std::to_string(version) + " (this restyle reads " +
            std::to_string(kRsfOldestVersion) + " to " + std::to_string(kRsfVersion) + ")";
    return false;
  }
  // A frame takes at least its header; refuse counts the file cannot hold
  // before allocating anything.
  static_assert(kHeaderSize == sizeof kMagic + 8);
  if (count > r.left() / frameHeaderSize(version)) {
    error = "frame count " + std::to_string(count) + " larger than the file";
    return false;
  }
  frames.resize(count);
  rsf::TexelTable texels;
  std::vector<FrameExtras> chunks(extras ? count : 0);
  for (uint32_t i = 0; i < count; ++i) {
    std::string why;
    const size_t at = r.at();
    FrameExtras dropped;
    if (!parseFrame(r, version, frames[i], texels, extras ? chunks[i] : dropped, why)) {
      error = "frame " + std::to_string(i) + " (byte " + std::to_string(at) + "): " + why;
      frames.clear();
      return false;
    }
  }
  if (r.left() != 0) {
    error = std::to_string(r.left()) + " unexpected bytes after the last frame";
    frames.clear();
    return false;
  }
  if (extras) *extras = std::move(chunks);
  return true;
}

bool loadCapture(const std::string& path, std::vector<Stream>& frames, std::string& error,
                 std::vector<FrameExtras>* extras) {
  frames.clear();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) { error = path + ": " + std::strerror(errno); return false; }
  std::vector<uint8_t> bytes;
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
  const bool bad = std::ferror(f);
  std::fclose(f);
  if (bad) { error = path + ": read error"; return false; }
  std::string why;
  if (!parseCapture(bytes.data(), bytes.size(), frames, why, extras)) { error = path + ": " + why; return false; }
  return true;
}

CaptureWriter::~CaptureWriter() { abandon(); }

bool CaptureWriter::open(const std::string& path, std::string& error) {
  abandon();
  path_ = path;
  tmp_ = path + ".tmp." + std::to_string(::getpid());
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) { error = tmp_ + ": " + std::strerror(errno); return false; }
  frames_ = 0;
  texels_written_.clear();
  buffer_.assign(kMagic, kMagic + sizeof kMagic);
  put(buffer_, kRsfVersion);
  put(buffer_, uint32_t(0));  // frame count, filled in by finish()
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    error = tmp_ + ": write error";
    abandon();
    return false;
  }
  return true;
}

bool CaptureWriter::append(const Stream& s, std::string& error, const FrameExtras* extras) {
  if (!file_) { error = "capture not open"; return false; }
  buffer_.clear();
  serializeStream(s, buffer_, kRsfVersion, extras, &texels_written_);
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    error = tmp_ + ": write error (disk full?)";
    abandon();
    return false;
  }
  frames_++;
  return true;
}

bool CaptureWriter::finish(std::string& error) {
  if (!file_) { error = "capture not open"; return false; }
  bool ok = std::fseek(file_, 12, SEEK_SET) == 0 && std::fwrite(&frames_, 4, 1, file_) == 1 &&
            std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    error = path_ + ": " + std::strerror(errno);
    std::remove(tmp_.c_str());
    return false;
  }
  static_assert(kHeaderSize == 16);
  return true;
}

void CaptureWriter::abandon() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
    std::remove(tmp_.c_str());
  }
}

bool saveCapture(const std::string& path, const std::vector<Stream>& frames, std::string& error) {
  CaptureWriter w;
  if (!w.open(path, error)) return false;
  for (const Stream& s : frames)
    if (!w.append(s, error)) return false;
  return w.finish(error);
}

}  // namespace restyle::scene
