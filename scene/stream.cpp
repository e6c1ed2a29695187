#include "scene/stream.h"

#include <algorithm>
#include <cstring>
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
  batches.clear();
  transforms.clear();
  states.clear();
  data.clear();
  indices.clear();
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

std::string validate(const Stream& s) {
  static constexpr uint32_t kPerPrim[kPrimitiveCount] = {1, 2, 3};
  for (size_t i = 0; i < s.batches.size(); ++i) {
    const Batch& b = s.batches[i];
    const std::string at = "batch " + std::to_string(i) + ": ";
    if (uint32_t(b.primitive) >= kPrimitiveCount) return at + "bad primitive kind";
    if (uint32_t(b.source.kind) >= kSourceKindCount) return at + "bad source kind";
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
    const uint32_t* idx = s.indices.data() + b.index_offset;
    for (uint32_t k = 0; k < b.index_count; ++k)
      if (idx[k] >= b.vertex_count) return at + "index " + std::to_string(idx[k]) + " past the batch's vertices";
  }
  return {};
}

}  // namespace restyle::scene
