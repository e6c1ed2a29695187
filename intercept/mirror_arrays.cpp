// Vertex arrays in the mirror: glArrayElement, glDrawArrays, glDrawElements.
// Client memory is read exactly where GL reads it (GL has already read it by
// the time the hook gets here); buffer-object data comes from the mirror's
// shadow copies, bounds-checked.
#include <algorithm>
#include <cstring>

#include "intercept/assemble.h"
#include "intercept/convert.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/mirror.h"

namespace restyle::intercept {

namespace {

uint32_t components(const ArrayState& a) { return a.bgra ? 4 : uint32_t(a.size); }

// Reads up to 4 components of element e of array a (base: element 0) into
// out, which holds the defaults for missing components.
void fetch(const ArrayState& a, const uint8_t* base, uint32_t e, bool normalize, float* out, uint32_t max_comps) {
  const uint32_t n = std::min(components(a), max_comps);
  const uint32_t elem = components(a) * typeSize(a.type);
  const size_t stride = a.stride ? size_t(a.stride) : elem;
  const uint8_t* p = base + size_t(e) * stride;
  for (uint32_t i = 0; i < n; ++i) out[i] = readComponent(p, a.type, i, normalize);
  if (a.bgra && n >= 3) std::swap(out[0], out[2]);
}

}  // namespace

const uint8_t* Context::arrayBase(const ArrayState& a, uint32_t max_element, uint32_t comps) {
  const uint64_t elem = uint64_t(comps) * typeSize(a.type);
  const uint64_t stride = a.stride ? uint64_t(a.stride) : elem;
  if (a.buffer == 0) return static_cast<const uint8_t*>(a.pointer);  // null: refused by the caller
  auto it = share_->buffers.find(a.buffer);
  const uint64_t offset = reinterpret_cast<uintptr_t>(a.pointer);
  if (it == share_->buffers.end() || !it->second.defined) {
    static bool logged = false;
    if (!logged) {
      logged = true;
      log("buffer object %u has no contents the layer saw (filled by a call it does not follow); its draws are "
          "not recorded", a.buffer);
    }
    return nullptr;
  }
  const uint64_t need = offset + uint64_t(max_element) * stride + elem;
  if (need > it->second.data.size()) return nullptr;  // past the buffer's end: nothing recorded
  return it->second.data.data() + offset;
}

bool Context::gatherElements(const uint32_t* elements, uint32_t count, uint32_t& attribs, std::vector<float>& out,
                             scene::Source& source) {
  std::lock_guard lock(share_->mutex);
  const ClientState& c = client_;
  if (!c.vertex.enabled) return false;
  uint32_t max_element = 0;
  for (uint32_t i = 0; i < count; ++i) max_element = std::max(max_element, elements[i]);

  struct Use { const ArrayState* a; const uint8_t* base; uint32_t bit; bool normalize; uint32_t max; };
  Use uses[5 + scene::kMaxTexUnits];
  uint32_t nuses = 0;
  uint32_t from_arrays = 0;
  auto use = [&](const ArrayState& a, uint32_t bit, bool normalize, uint32_t max) {
    if (!a.enabled) return true;
    const uint8_t* base = arrayBase(a, max_element, components(a));
    if (!base) return false;
    uses[nuses++] = {&a, base, bit, normalize, max};
    from_arrays |= bit;
    return true;
  };
  if (!use(c.vertex, 0, false, 4) || !use(c.normal, scene::kAttribNormal, true, 3) ||
      !use(c.color, scene::kAttribColor, true, 4) || !use(c.secondary_color, scene::kAttribSecondaryColor, true, 3))
    return false;
  if (c.edge_flag.enabled) {
    const uint8_t* base = arrayBase(c.edge_flag, max_element, 1);
    if (!base) return false;
    uses[nuses++] = {&c.edge_flag, base, scene::kAttribEdgeFlag, false, 1};
    from_arrays |= scene::kAttribEdgeFlag;
  }
  for (uint32_t u = 0; u < scene::kMaxTexUnits; ++u)
    if (!use(c.texcoord[u], scene::attribTexCoord(u), false, 4)) return false;

  attribs = from_arrays | (attribs & ~from_arrays);
  const scene::VertexLayout l = scene::layoutOf(attribs);
  out.resize(size_t(count) * l.stride);
  for (uint32_t v = 0; v < count; ++v) {
    float* d = out.data() + size_t(v) * l.stride;
    // Current values first (used where no array is enabled), then arrays.
    d[0] = 0; d[1] = 0; d[2] = 0; d[3] = 1;
    if (l.normal >= 0) std::copy(cur_.normal.begin(), cur_.normal.end(), d + l.normal);
    if (l.color >= 0) std::copy(cur_.color.begin(), cur_.color.end(), d + l.color);
    if (l.secondary_color >= 0) std::copy(cur_.secondary_color.begin(), cur_.secondary_color.end(), d + l.secondary_color);
    if (l.edge_flag >= 0) d[l.edge_flag] = cur_.edge_flag;
    for (uint32_t u = 0; u < scene::kMaxTexUnits; ++u)
      if (l.texcoord[u] >= 0) std::copy(cur_.texcoord[u].begin(), cur_.texcoord[u].end(), d + l.texcoord[u]);
    for (uint32_t k = 0; k < nuses; ++k) {
      const Use& s = uses[k];
      float* dst = d;
      if (s.bit == scene::kAttribNormal) dst = d + l.normal;
      else if (s.bit == scene::kAttribColor) {
        dst = d + l.color;
        dst[3] = 1;  // a 3-component colour array has alpha 1
      } else if (s.bit == scene::kAttribSecondaryColor) dst = d + l.secondary_color;
      else if (s.bit == scene::kAttribEdgeFlag) {
        d[l.edge_flag] = s.base[size_t(elements[v]) * (s.a->stride ? size_t(s.a->stride) : 1)] ? 1.0f : 0.0f;
        continue;
      } else if (s.bit & scene::kAttribTexCoordMask) {
        dst = d + l.texcoord[__builtin_ctz(s.bit) - 4];
        dst[0] = 0; dst[1] = 0; dst[2] = 0; dst[3] = 1;
      }
      fetch(*s.a, s.base, elements[v], s.normalize, dst, s.max);
    }
  }
  if (c.vertex.buffer) {
    auto it = share_->buffers.find(c.vertex.buffer);
    source = {scene::SourceKind::BufferObject, c.vertex.buffer, it != share_->buffers.end() ? it->second.version : 0};
  } else {
    source = {scene::SourceKind::ClientArray, 0, 0};
  }
  return true;
}

bool Context::readIndices(int32_t count, uint32_t type, const void* indices, std::vector<uint32_t>& out) {
  const uint32_t size = typeSize(type);
  if (type != kGlUnsignedByte && type != kGlUnsignedShort && type != kGlUnsignedInt) return false;
  const uint8_t* p = static_cast<const uint8_t*>(indices);
  std::lock_guard lock(share_->mutex);
  if (client_.element_array_buffer) {
    auto it = share_->buffers.find(client_.element_array_buffer);
    const uint64_t offset = reinterpret_cast<uintptr_t>(indices);
    if (it == share_->buffers.end() || !it->second.defined ||
        offset + uint64_t(count) * size > it->second.data.size())
      return false;
    p = it->second.data.data() + offset;
  } else if (!p) {
    return false;
  }
  out.resize(size_t(count));
  for (int32_t i = 0; i < count; ++i) {
    switch (type) {
      case kGlUnsignedByte: out[i] = p[i]; break;
      case kGlUnsignedShort: { uint16_t v; std::memcpy(&v, p + 2 * i, 2); out[i] = v; break; }
      default: std::memcpy(&out[i], p + 4 * size_t(i), 4); break;
    }
  }
  return true;
}

void Context::recordElementsAsOps(uint32_t mode, const uint32_t* elements, uint32_t count) {
  // GL compiles a draw into a list with the array values dereferenced now;
  // attributes with no enabled array take the current value at execution.
  uint32_t attribs = 0;
  scene::Source unused;
  if (!gatherElements(elements, count, attribs, scratch_vertices_, unused)) return;
  const scene::VertexLayout l = scene::layoutOf(attribs);
  const uint32_t m = mode;
  appendOp(Op::Begin, &m, 1);
  auto u = [](float f) { uint32_t r; std::memcpy(&r, &f, 4); return r; };
  for (uint32_t v = 0; v < count; ++v) {
    const float* d = scratch_vertices_.data() + size_t(v) * l.stride;
    if (l.normal >= 0) { const uint32_t a[3] = {u(d[l.normal]), u(d[l.normal + 1]), u(d[l.normal + 2])}; appendOp(Op::Normal, a, 3); }
    if (l.color >= 0) { const uint32_t a[4] = {u(d[l.color]), u(d[l.color + 1]), u(d[l.color + 2]), u(d[l.color + 3])}; appendOp(Op::Color, a, 4); }
    if (l.secondary_color >= 0) {
      const uint32_t a[3] = {u(d[l.secondary_color]), u(d[l.secondary_color + 1]), u(d[l.secondary_color + 2])};
      appendOp(Op::SecondaryColor, a, 3);
    }
    if (l.edge_flag >= 0) { const uint32_t a = d[l.edge_flag] != 0; appendOp(Op::EdgeFlag, &a, 1); }
    for (uint32_t t = 0; t < scene::kMaxTexUnits; ++t)
      if (l.texcoord[t] >= 0) {
        const float* tc = d + l.texcoord[t];
        const uint32_t a[5] = {t, u(tc[0]), u(tc[1]), u(tc[2]), u(tc[3])};
        appendOp(Op::TexCoord, a, 5);
      }
    const uint32_t a[4] = {u(d[0]), u(d[1]), u(d[2]), u(d[3])};
    appendOp(Op::Vertex, a, 4);
  }
  appendOp(Op::End, nullptr, 0);
}

void Context::drawIndexed(uint32_t mode, const std::vector<uint32_t>& elements) {
  const uint32_t count = uint32_t(elements.size());
  if (compiling_) {
    recordElementsAsOps(mode, elements.data(), count);
    if (!compile_execute_) return;
  }
  if (!recording()) return;
  // The distinct elements, in order of first use, and each position's local index.
  uint32_t lo = UINT32_MAX, hi = 0;
  for (uint32_t e : elements) { lo = std::min(lo, e); hi = std::max(hi, e); }
  std::vector<uint32_t>& unique = scratch_elements_;
  std::vector<uint32_t>& local = scratch_remap_;
  unique.clear();
  local.resize(count);
  if (uint64_t(hi) - lo < uint64_t(count) * 4 + 1024) {
    std::vector<uint32_t>& slot = scratch_slots_;
    slot.assign(size_t(hi - lo) + 1, UINT32_MAX);
    for (uint32_t i = 0; i < count; ++i) {
      uint32_t& s = slot[elements[i] - lo];
      if (s == UINT32_MAX) { s = uint32_t(unique.size()); unique.push_back(elements[i]); }
      local[i] = s;
    }
  } else {
    unique.assign(elements.begin(), elements.end());
    std::sort(unique.begin(), unique.end());
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    for (uint32_t i = 0; i < count; ++i)
      local[i] = uint32_t(std::lower_bound(unique.begin(), unique.end(), elements[i]) - unique.begin());
  }
  uint32_t attribs = cur_.given;
  scene::Source source;
  if (!gatherElements(unique.data(), uint32_t(unique.size()), attribs, scratch_vertices_, source)) return;
  scratch_indices_.clear();
  const uint32_t nidx = decompose(mode, count, scratch_indices_);
  for (uint32_t i = 0; i < nidx; ++i) scratch_indices_[i] = local[scratch_indices_[i]];
  if (nidx == 0) return;
  emit(primitiveOf(mode), attribs, scratch_vertices_.data(), uint32_t(unique.size()), scratch_indices_.data(), nidx,
       sourceOr(source));
}

void Context::drawArrays(uint32_t mode, int32_t first, int32_t count) {
  if (in_begin_ || !isPrimitiveMode(mode) || first < 0 || count <= 0) return;
  if (!compiling_ && uncapturable(uint64_t(count))) return;
  if (!client_.vertex.enabled) return;
  std::vector<uint32_t>& elements = scratch_draw_;
  elements.resize(size_t(count));
  for (int32_t i = 0; i < count; ++i) elements[i] = uint32_t(first) + uint32_t(i);
  drawIndexed(mode, elements);
}

void Context::drawElements(uint32_t mode, int32_t count, uint32_t type, const void* indices) {
  if (in_begin_ || !isPrimitiveMode(mode) || count <= 0) return;
  if (!compiling_ && uncapturable(uint64_t(count))) return;
  if (!client_.vertex.enabled) return;
  if (!readIndices(count, type, indices, scratch_draw_)) return;
  drawIndexed(mode, scratch_draw_);
}

void Context::drawRangeElements(uint32_t mode, uint32_t start, uint32_t end, int32_t count, uint32_t type,
                                const void* indices) {
  if (end < start) return;  // GL_INVALID_VALUE
  drawElements(mode, count, type, indices);
}

void Context::arrayElement(int32_t i) {
  if (i < 0 || !client_.vertex.enabled) return;
  uint32_t attribs = 0;
  scene::Source unused;
  const uint32_t e = uint32_t(i);
  if (!gatherElements(&e, 1, attribs, scratch_vertices_, unused)) return;
  const scene::VertexLayout l = scene::layoutOf(attribs);
  const std::vector<float> d(scratch_vertices_.begin(), scratch_vertices_.begin() + l.stride);
  auto u = [](float f) { uint32_t r; std::memcpy(&r, &f, 4); return r; };
  if (l.normal >= 0) call(Op::Normal, {u(d[l.normal]), u(d[l.normal + 1]), u(d[l.normal + 2])});
  if (l.color >= 0) call(Op::Color, {u(d[l.color]), u(d[l.color + 1]), u(d[l.color + 2]), u(d[l.color + 3])});
  if (l.secondary_color >= 0)
    call(Op::SecondaryColor, {u(d[l.secondary_color]), u(d[l.secondary_color + 1]), u(d[l.secondary_color + 2])});
  if (l.edge_flag >= 0) call(Op::EdgeFlag, {uint32_t(d[l.edge_flag] != 0)});
  for (uint32_t t = 0; t < scene::kMaxTexUnits; ++t)
    if (l.texcoord[t] >= 0) texCoord(t, d[l.texcoord[t]], d[l.texcoord[t] + 1], d[l.texcoord[t] + 2], d[l.texcoord[t] + 3]);
  vertex(d[0], d[1], d[2], d[3]);
}

}  // namespace restyle::intercept
