#include "scene/stream.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <optional>
#include <unordered_set>

namespace restyle::scene {

VertexLayout layoutOf(uint32_t attribs) {
  VertexLayout l;
  uint32_t at = 4;
  if (attribs & kAttribNormal) { l.normal = int32_t(at); at += 3; }
  if (attribs & kAttribColor) { l.color = int32_t(at); at += 4; }
  if (attribs & kAttribSecondaryColor) { l.secondary_color = int32_t(at); at += 3; }
  if (attribs & kAttribEdgeFlag) { l.edge_flag = int32_t(at); at += 1; }
  for (uint32_t u = 0; u < kMaxTexUnits; ++u)
    if (attribs & attribTexCoord(u)) { l.texcoord[u] = int32_t(at); at += 4; }
  l.stride = at;
  return l;
}

void Stream::clear() {
  frame = 0;
  context = 0;
  end = FrameEnd::SwapBuffers;
  clear_color = {0, 0, 0, 0};
  cleared = false;
  not_captured = Uncaptured{};
  batches.clear();
  transforms.clear();
  states.clear();
  data.clear();
  indices.clear();
  textures.clear();
}

std::string textureFormatName(uint32_t f) {
  switch (f) {
    case 0x1908: return "rgba";
    case 0x1907: return "rgb";
    case 0x1906: return "alpha";
    case 0x1909: return "luminance";
    case 0x190A: return "luminance_alpha";
    case 0x8049: return "intensity";
    case 0x1903: return "red";
    case 0x8227: return "rg";
    default: {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%04x", f);
      return hex;
    }
  }
}

uint32_t stateTextureUnit(const RenderState& r) {
  for (uint32_t u = 0; u < kMaxTexUnits; ++u)
    if ((r.texture_enables[u] & 2u) && r.texture_2d[u]) return u;
  return 0;
}

uint32_t stateTexture(const RenderState& r) {
  const uint32_t u = stateTextureUnit(r);
  return (r.texture_enables[u] & 2u) ? r.texture_2d[u] : 0u;
}

size_t Stream::vertexCount() const {
  size_t n = 0;
  for (const Batch& b : batches) n += b.vertex_count;
  return n;
}

const char* frameEndName(FrameEnd e) {
  switch (e) {
    case FrameEnd::SwapBuffers: return "swap";
    case FrameEnd::ReadPixels: return "readpixels";
    case FrameEnd::CopyPixels: return "copypixels";
    case FrameEnd::CopyTexImage: return "copyteximage";
    case FrameEnd::Finish: return "finish";
    case FrameEnd::Exit: return "exit";
  }
  return "?";
}

const char* eyeSpaceName(EyeSpace e) {
  switch (e) {
    case EyeSpace::FixedFunction: return "fixed_function";
    case EyeSpace::Uniform: return "uniform";
    case EyeSpace::Fit: return "fit";
    case EyeSpace::Clip: return "clip";
  }
  return "?";
}

const char* notCapturedName(NotCaptured r) {
  switch (r) {
    case NotCaptured::ShaderProgram: return "shader_program";
    case NotCaptured::ProgramPipeline: return "program_pipeline";
    case NotCaptured::ArbVertexProgram: return "arb_vertex_program";
    case NotCaptured::DrawCommand: return "draw_command";
    case NotCaptured::Refused: return "refused";
  }
  return "?";
}

const char* notCapturedDescription(NotCaptured r) {
  switch (r) {
    case NotCaptured::ShaderProgram: return "draws with GLSL programs";
    case NotCaptured::ProgramPipeline: return "draws with program pipelines";
    case NotCaptured::ArbVertexProgram: return "draws with ARB vertex programs";
    case NotCaptured::DrawCommand: return "instanced, base-vertex or indirect draws";
    case NotCaptured::Refused: return "draws refused by RESTYLE_FAULT=refuse-draws";
  }
  return "?";
}

uint32_t Uncaptured::total() const {
  uint32_t n = 0;
  for (uint32_t d : draws) n += d;
  return n;
}

std::string describeNotCaptured(const Uncaptured& u) {
  std::string text;
  for (uint32_t r = 0; r < kNotCapturedCount; ++r) {
    if (!u.draws[r]) continue;
    if (!text.empty()) text += ", ";
    text += std::to_string(u.draws[r]) + " " + notCapturedDescription(NotCaptured(r));
  }
  return text;
}

std::string emptyReason(const Stream& s) {
  const uint64_t recorded = s.vertexCount();
  if (recorded == 0 && s.not_captured.total() == 0) return "no geometry recorded";
  if (s.not_captured.total() == 0) return "";
  const std::string what = describeNotCaptured(s.not_captured) + " were not captured";
  if (recorded == 0) return what;
  if (s.not_captured.vertices > recorded)
    return what + ": " + std::to_string(s.not_captured.vertices) + " vertices against " + std::to_string(recorded) +
           " recorded";
  return "";
}

const char* primitiveName(Primitive p) {
  switch (p) {
    case Primitive::Points: return "points";
    case Primitive::Lines: return "lines";
    case Primitive::Triangles: return "triangles";
  }
  return "?";
}

const char* sourceKindName(SourceKind k) {
  switch (k) {
    case SourceKind::Immediate: return "immediate";
    case SourceKind::ClientArray: return "client_array";
    case SourceKind::BufferObject: return "buffer_object";
    case SourceKind::DisplayList: return "display_list";
  }
  return "?";
}

namespace {
struct BytesHash {
  size_t operator()(const std::string& s) const { return std::hash<std::string>()(s); }
};
template <class T>
std::string bytesOf(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof v);
}

// The largest index in a range of Stream::indices, for validate(). Batches
// may share index ranges, so scanning every batch's range costs up to
// batches x indices, quadratic in the size of a crafted file; past a budget
// validate() asks this instead: the partial blocks at the ends of a range are
// scanned, the whole blocks between come from a sparse table of block maxima.
class RangeMax {
 public:
  static constexpr uint64_t kBlock = 1024;

  RangeMax(const uint32_t* v, uint64_t n) : v_(v) {
    const uint64_t blocks = n / kBlock;  // whole blocks only
    std::vector<uint32_t> level(blocks);
    for (uint64_t k = 0; k < blocks; ++k) level[k] = scan(k * kBlock, (k + 1) * kBlock);
    table_.push_back(std::move(level));
    // table_[j][k]: the largest index in blocks k .. k + 2^j - 1.
    for (uint64_t w = 1; 2 * w <= blocks; w *= 2) {
      const std::vector<uint32_t>& prev = table_.back();
      std::vector<uint32_t> next(blocks - 2 * w + 1);
      for (uint64_t k = 0; k < next.size(); ++k) next[k] = std::max(prev[k], prev[k + w]);
      table_.push_back(std::move(next));
    }
  }

  // The largest of indices [from, to); 0 for an empty range. to <= n.
  uint32_t max(uint64_t from, uint64_t to) const {
    const uint64_t lo = (from + kBlock - 1) / kBlock, hi = to / kBlock;  // whole blocks [lo, hi)
    if (lo >= hi) return scan(from, to);
    const uint32_t j = uint32_t(std::bit_width(hi - lo) - 1);
    return std::max({scan(from, lo * kBlock), scan(hi * kBlock, to), table_[j][lo], table_[j][hi - (uint64_t(1) << j)]});
  }

 private:
  uint32_t scan(uint64_t from, uint64_t to) const {
    uint32_t m = 0;
    for (uint64_t i = from; i < to; ++i) m = std::max(m, v_[i]);
    return m;
  }
  const uint32_t* v_;
  std::vector<std::vector<uint32_t>> table_;
};
}  // namespace

StreamStats statsOf(const Stream& s) {
  StreamStats st;
  st.batches = s.batches.size();
  static constexpr uint32_t kPerPrim[kPrimitiveCount] = {1, 2, 3};
  std::unordered_set<std::string, BytesHash> transforms, modelviews, states;
  for (const Batch& b : s.batches) {
    st.vertices += b.vertex_count;
    // The stream may not have been validated: skip kinds out of range
    // rather than index past the arrays.
    if (uint32_t(b.primitive) < kPrimitiveCount)
      st.primitives[uint32_t(b.primitive)] += b.index_count / kPerPrim[uint32_t(b.primitive)];
    if (uint32_t(b.source.kind) < kSourceKindCount) st.batches_by_source[uint32_t(b.source.kind)]++;
    if (b.transform < s.transforms.size()) {
      const Transform& t = s.transforms[b.transform];
      transforms.insert(bytesOf(t));
      modelviews.insert(bytesOf(t.modelview));
    }
    if (b.state < s.states.size()) states.insert(bytesOf(s.states[b.state]));
  }
  st.distinct_transforms = transforms.size();
  st.distinct_modelviews = modelviews.size();
  st.distinct_states = states.size();
  return st;
}

namespace {

// Each texture once, with texels for its size (at most 16384 texels a side).
std::string validateTextures(const Stream& s) {
  for (size_t i = 0; i < s.textures.size(); ++i) {
    const ProgramTexture& t = s.textures[i];
    const std::string at = "texture " + std::to_string(i) + ": ";
    if (t.name == 0) return at + "texture name 0";
    for (size_t j = 0; j < i; ++j)
      if (s.textures[j].name == t.name) return at + "texture " + std::to_string(t.name) + " listed twice";
    if (t.width == 0 || t.height == 0 || t.width > 16384 || t.height > 16384) return at + "bad size";
    if (!t.rgba || t.rgba->size() != size_t(t.width) * t.height * 4) return at + "texel data does not match its size";
  }
  return {};
}

}  // namespace

std::string validate(const Stream& s) {
  static constexpr uint32_t kPerPrim[kPrimitiveCount] = {1, 2, 3};
  if (uint32_t(s.end) >= kFrameEndCount) return "bad frame end reason " + std::to_string(uint32_t(s.end));
  for (float c : s.clear_color)
    if (!(c >= 0.0f && c <= 1.0f)) return "clear colour component " + std::to_string(c) + " outside [0, 1]";
  if (!s.cleared && s.clear_color != std::array<float, 4>{0, 0, 0, 0}) return "clear colour set but the frame was not cleared";
  // Indices scanned one by one so far, and how many may be before shared
  // ranges are checked through a RangeMax.
  uint64_t scanned = 0;
  const uint64_t scan_budget = 2 * uint64_t(s.indices.size()) + 65536;
  std::optional<RangeMax> range_max;
  for (size_t i = 0; i < s.batches.size(); ++i) {
    const Batch& b = s.batches[i];
    const std::string at = "batch " + std::to_string(i) + ": ";
    if (uint32_t(b.primitive) >= kPrimitiveCount) return at + "bad primitive kind";
    if (uint32_t(b.source.kind) >= kSourceKindCount) return at + "bad source kind";
    if (uint32_t(b.eye_space) >= kEyeSpaceCount) return at + "bad eye space";
    if (b.attribs & ~kAttribAllMask) return at + "unknown attribute bits";
    if (b.index_count % kPerPrim[uint32_t(b.primitive)] != 0)
      return at + "index count is not a multiple of the primitive size";
    if (b.transform >= s.transforms.size()) return at + "transform index out of range";
    if (b.state >= s.states.size()) return at + "state index out of range";
    const uint64_t floats = uint64_t(b.vertex_count) * layoutOf(b.attribs).stride;
    if (b.data_offset > s.data.size() || floats > s.data.size() - b.data_offset)
      return at + "vertex data out of range";
    if (b.index_offset > s.indices.size() || b.index_count > s.indices.size() - b.index_offset)
      return at + "indices out of range";
    if (b.index_count > 2 * RangeMax::kBlock && scanned + b.index_count > scan_budget) {
      if (!range_max) range_max.emplace(s.indices.data(), s.indices.size());
      if (range_max->max(b.index_offset, b.index_offset + b.index_count) < b.vertex_count) continue;
      // Else scan, to name the first index past the vertices.
    }
    scanned += b.index_count;
    const uint32_t* idx = s.indices.data() + b.index_offset;
    for (uint32_t k = 0; k < b.index_count; ++k)
      if (idx[k] >= b.vertex_count) return at + "index " + std::to_string(idx[k]) + " past the batch's vertices";
  }
  return validateTextures(s);
}

}  // namespace restyle::scene
