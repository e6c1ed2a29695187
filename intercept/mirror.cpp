// The state mirror's command semantics. See mirror.h; the limits used below
// (stack depths, nesting) are Mesa's, the rules the GL 2.1 specification's.
#include "intercept/mirror.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "intercept/assemble.h"
#include "intercept/convert.h"
#include "intercept/layer.h"
#include "intercept/log.h"
#include "intercept/matrix.h"

namespace restyle::intercept {

using scene::Attrib;

namespace {

// GL enums used here.
enum : uint32_t {
  GL_MODELVIEW = 0x1700, GL_PROJECTION = 0x1701, GL_TEXTURE = 0x1702,
  GL_FRONT = 0x0404, GL_BACK = 0x0405, GL_FRONT_AND_BACK = 0x0408,
  GL_AMBIENT = 0x1200, GL_DIFFUSE = 0x1201, GL_SPECULAR = 0x1202, GL_POSITION = 0x1203,
  GL_SPOT_DIRECTION = 0x1204, GL_SPOT_EXPONENT = 0x1205, GL_SPOT_CUTOFF = 0x1206,
  GL_CONSTANT_ATTENUATION = 0x1207, GL_LINEAR_ATTENUATION = 0x1208, GL_QUADRATIC_ATTENUATION = 0x1209,
  GL_EMISSION = 0x1600, GL_SHININESS = 0x1601, GL_AMBIENT_AND_DIFFUSE = 0x1602, GL_COLOR_INDEXES = 0x1603,
  GL_LIGHT_MODEL_LOCAL_VIEWER = 0x0B51, GL_LIGHT_MODEL_TWO_SIDE = 0x0B52, GL_LIGHT_MODEL_AMBIENT = 0x0B53,
  GL_LIGHT_MODEL_COLOR_CONTROL = 0x81F8,
  GL_LIGHTING = 0x0B50, GL_COLOR_MATERIAL = 0x0B57, GL_CULL_FACE = 0x0B44, GL_DEPTH_TEST = 0x0B71,
  GL_BLEND = 0x0BE2, GL_NORMALIZE = 0x0BA1, GL_RESCALE_NORMAL = 0x803A, GL_ALPHA_TEST = 0x0BC0,
  GL_FOG = 0x0B60, GL_POLYGON_OFFSET_FILL = 0x8037, GL_LINE_STIPPLE = 0x0B24, GL_LINE_SMOOTH = 0x0B20,
  GL_TEXTURE_GEN_S = 0x0C60, GL_TEXTURE_GEN_Q = 0x0C63, GL_VERTEX_PROGRAM_ARB = 0x8620,
  GL_LIGHT0 = 0x4000,
  GL_TEXTURE_1D = 0x0DE0, GL_TEXTURE_2D = 0x0DE1, GL_TEXTURE_3D = 0x806F, GL_TEXTURE_CUBE_MAP = 0x8513,
  GL_TEXTURE0 = 0x84C0,
  GL_FLAT = 0x1D00, GL_SMOOTH = 0x1D01, GL_CW = 0x0900, GL_CCW = 0x0901,
  GL_POINT = 0x1B00, GL_LINE = 0x1B01, GL_FILL = 0x1B02,
  GL_NEVER = 0x0200, GL_ALWAYS = 0x0207,
  GL_VERTEX_ARRAY = 0x8074, GL_NORMAL_ARRAY = 0x8075, GL_COLOR_ARRAY = 0x8076,
  GL_TEXTURE_COORD_ARRAY = 0x8078, GL_EDGE_FLAG_ARRAY = 0x8079, GL_SECONDARY_COLOR_ARRAY = 0x845E,
  GL_ARRAY_BUFFER = 0x8892, GL_ELEMENT_ARRAY_BUFFER = 0x8893,
  GL_COMPILE = 0x1300, GL_COMPILE_AND_EXECUTE = 0x1301,
  GL_CURRENT_BIT = 0x1, GL_POINT_BIT = 0x2, GL_LINE_BIT = 0x4, GL_POLYGON_BIT = 0x8, GL_LIGHTING_BIT = 0x40,
  GL_FOG_BIT = 0x80, GL_DEPTH_BUFFER_BIT = 0x100, GL_VIEWPORT_BIT = 0x800, GL_TRANSFORM_BIT = 0x1000,
  GL_ENABLE_BIT = 0x2000, GL_COLOR_BUFFER_BIT = 0x4000, GL_TEXTURE_BIT = 0x40000,
  GL_ACCUM_BUFFER_BIT = 0x200, GL_STENCIL_BUFFER_BIT = 0x400,
  GL_CLIENT_VERTEX_ARRAY_BIT = 0x2,
};

constexpr size_t kMaxModelviewDepth = 32, kMaxProjectionDepth = 32, kMaxTextureDepth = 10;
constexpr size_t kMaxAttribDepth = 16;
constexpr int kMaxListNesting = 64;

inline uint32_t bits(float f) { uint32_t u; std::memcpy(&u, &f, 4); return u; }
inline float flt(uint32_t u) { float f; std::memcpy(&f, &u, 4); return f; }
inline double dbl(const uint32_t* a) { double d; std::memcpy(&d, a, 8); return d; }
inline void putDouble(double d, uint32_t* out) { std::memcpy(out, &d, 8); }

bool isFace(uint32_t f) { return f == GL_FRONT || f == GL_BACK || f == GL_FRONT_AND_BACK; }

// glClearColor's clamp to [0, 1] (GL 2.1 clamps at specification; later
// versions clamp when clearing a fixed-point framebuffer). NaN, which GL
// leaves to the implementation, becomes 0, and -0 becomes +0.
float clampColor(float c) { return c > 0.0f ? std::min(c, 1.0f) : 0.0f; }

}  // namespace

Context::Context(uint32_t number, std::shared_ptr<ShareGroup> share, Api api)
    : number_(number), share_(std::move(share)), api_(api) {
  modelview_.push_back(identity());
  projection_.push_back(identity());
  for (auto& t : texture_matrix_) t.push_back(identity());
  // GL_LIGHT0 alone has a white diffuse and specular colour.
  state_.lights[0].diffuse = {1, 1, 1, 1};
  state_.lights[0].specular = {1, 1, 1, 1};
  refuse_draws_ = config().present.fault == "refuse-draws";
}

void Context::initDrawable(int32_t x, int32_t y, int32_t w, int32_t h, bool single_buffered) {
  drawable_initialized_ = true;
  single_buffered_ = single_buffered;
  viewport_ = {x, y, std::max(w, 0), std::max(h, 0)};
  transform_dirty_ = true;
}

// ---------------------------------------------------------------------------
// Recording and executing.

void Context::appendOp(Op op, const uint32_t* a, uint32_t n) {
  compile_ops_.push_back(uint32_t(op) | (n << 16));
  compile_ops_.insert(compile_ops_.end(), a, a + n);
}

void Context::call(Op op, const uint32_t* a, uint32_t n) {
  if (compiling_) {
    appendOp(op, a, n);
    if (!compile_execute_) return;
  }
  execute(op, a, n);
}

void Context::vertex(float x, float y, float z, float w) { call(Op::Vertex, {bits(x), bits(y), bits(z), bits(w)}); }

void Context::texCoord(uint32_t unit, float s, float t, float r, float q) {
  call(Op::TexCoord, {unit, bits(s), bits(t), bits(r), bits(q)});
}

void Context::multMatrix(const Mat4& m) {
  uint32_t a[32];
  for (int i = 0; i < 16; ++i) putDouble(m[i], a + 2 * i);
  call(Op::MultMatrix, a, 32);
}

void Context::rect(float x1, float y1, float x2, float y2) {
  // glRect is glBegin(GL_POLYGON) with four vertices at z = 0.
  if (in_begin_ && !compiling_) return;  // GL_INVALID_OPERATION
  call(Op::Begin, {kGlPolygon});
  vertex(x1, y1, 0, 1);
  vertex(x2, y1, 0, 1);
  vertex(x2, y2, 0, 1);
  vertex(x1, y2, 0, 1);
  call(Op::End, {});
}

void Context::execute(Op op, const uint32_t* a, uint32_t n) {
  // Between glBegin and glEnd GL accepts only attribute commands, glEnd,
  // glMaterial and glCallList(s); anything else is an error with no effect.
  if (in_begin_) {
    switch (op) {
      case Op::End: case Op::Vertex: case Op::Normal: case Op::Color: case Op::SecondaryColor:
      case Op::TexCoord: case Op::EdgeFlag: case Op::Material: case Op::CallList: case Op::CallLists:
        break;
      default:
        return;
    }
  }
  switch (op) {
    case Op::Begin: begin(a[0]); break;
    case Op::End: end(); break;
    case Op::Vertex: {
      const float v[4] = {flt(a[0]), flt(a[1]), flt(a[2]), flt(a[3])};
      execVertex(v);
      break;
    }
    case Op::Normal: {
      const float v[3] = {flt(a[0]), flt(a[1]), flt(a[2])};
      setAttrib(scene::kAttribNormal, v, 3, cur_.normal.data());
      break;
    }
    case Op::Color: {
      const float v[4] = {flt(a[0]), flt(a[1]), flt(a[2]), flt(a[3])};
      setAttrib(scene::kAttribColor, v, 4, cur_.color.data());
      if (state_.enables & scene::kEnableColorMaterial) state_dirty_ = true;
      break;
    }
    case Op::SecondaryColor: {
      const float v[3] = {flt(a[0]), flt(a[1]), flt(a[2])};
      setAttrib(scene::kAttribSecondaryColor, v, 3, cur_.secondary_color.data());
      break;
    }
    case Op::TexCoord: {
      const uint32_t unit = a[0];
      if (unit >= scene::kMaxTexUnits) break;
      const float v[4] = {flt(a[1]), flt(a[2]), flt(a[3]), flt(a[4])};
      setAttrib(scene::attribTexCoord(unit), v, 4, cur_.texcoord[unit].data());
      break;
    }
    case Op::EdgeFlag: {
      const float v = a[0] ? 1.0f : 0.0f;
      setAttrib(scene::kAttribEdgeFlag, &v, 1, &cur_.edge_flag);
      break;
    }
    case Op::MatrixMode: {
      const uint32_t m = a[0];
      if (m == GL_MODELVIEW || m == GL_PROJECTION || m == GL_TEXTURE) matrix_mode_ = m;
      break;
    }
    case Op::LoadIdentity: top() = identity(); matrixChanged(); break;
    case Op::LoadMatrix:
    case Op::MultMatrix: {
      Mat4 m;
      for (int i = 0; i < 16; ++i) m[i] = dbl(a + 2 * i);
      if (op == Op::LoadMatrix) top() = m;
      else top() = multiply(top(), m);
      matrixChanged();
      break;
    }
    case Op::PushMatrix: {
      auto* s = currentStack();
      const size_t max = matrix_mode_ == GL_MODELVIEW ? kMaxModelviewDepth
                         : matrix_mode_ == GL_PROJECTION ? kMaxProjectionDepth : kMaxTextureDepth;
      if (s && s->size() < max) s->push_back(s->back());  // else GL_STACK_OVERFLOW
      break;
    }
    case Op::PopMatrix: {
      auto* s = currentStack();
      if (s && s->size() > 1) {  // else GL_STACK_UNDERFLOW
        s->pop_back();
        matrixChanged();
      }
      break;
    }
    case Op::Enable: enable(a[0], true); break;
    case Op::Disable: enable(a[0], false); break;
    case Op::Light: {
      const float v[4] = {flt(a[2]), flt(a[3]), flt(a[4]), flt(a[5])};
      light(a[0], a[1], v);
      break;
    }
    case Op::LightModel: {
      const float v[4] = {flt(a[1]), flt(a[2]), flt(a[3]), flt(a[4])};
      switch (a[0]) {
        case GL_LIGHT_MODEL_AMBIENT: std::copy(v, v + 4, state_.light_model_ambient.begin()); break;
        case GL_LIGHT_MODEL_TWO_SIDE: state_.light_model_two_side = v[0] != 0; break;
        case GL_LIGHT_MODEL_LOCAL_VIEWER: state_.light_model_local_viewer = v[0] != 0; break;
        default: return;
      }
      state_dirty_ = true;
      break;
    }
    case Op::Material: {
      const float v[4] = {flt(a[2]), flt(a[3]), flt(a[4]), flt(a[5])};
      material(a[0], a[1], v);
      break;
    }
    case Op::ColorMaterial: {
      const uint32_t face = a[0], mode = a[1];
      if (!isFace(face)) break;
      if (mode != GL_EMISSION && mode != GL_AMBIENT && mode != GL_DIFFUSE && mode != GL_SPECULAR &&
          mode != GL_AMBIENT_AND_DIFFUSE)
        break;
      state_.color_material_face = face;
      state_.color_material_mode = mode;
      state_dirty_ = true;
      break;
    }
    case Op::ShadeModel:
      if (a[0] == GL_FLAT || a[0] == GL_SMOOTH) { state_.shade_model = a[0]; state_dirty_ = true; }
      break;
    case Op::FrontFace:
      if (a[0] == GL_CW || a[0] == GL_CCW) { state_.front_face = a[0]; state_dirty_ = true; }
      break;
    case Op::CullFace:
      if (isFace(a[0])) { state_.cull_face_mode = a[0]; state_dirty_ = true; }
      break;
    case Op::PolygonMode: {
      const uint32_t face = a[0], mode = a[1];
      if (!isFace(face) || mode < GL_POINT || mode > GL_FILL) break;
      if (face != GL_BACK) state_.polygon_mode_front = mode;
      if (face != GL_FRONT) state_.polygon_mode_back = mode;
      state_dirty_ = true;
      break;
    }
    case Op::DepthFunc:
      if (a[0] >= GL_NEVER && a[0] <= GL_ALWAYS) { state_.depth_func = a[0]; state_dirty_ = true; }
      break;
    case Op::DepthMask: state_.depth_mask = a[0] != 0; state_dirty_ = true; break;
    case Op::BlendFunc: state_.blend_src = a[0]; state_.blend_dst = a[1]; state_dirty_ = true; break;
    case Op::LineWidth:
      if (flt(a[0]) > 0) { state_.line_width = flt(a[0]); state_dirty_ = true; }
      break;
    case Op::PointSize:
      if (flt(a[0]) > 0) { state_.point_size = flt(a[0]); state_dirty_ = true; }
      break;
    case Op::Viewport: {
      const int32_t w = int32_t(a[2]), h = int32_t(a[3]);
      if (w < 0 || h < 0) break;  // GL_INVALID_VALUE
      viewport_ = {int32_t(a[0]), int32_t(a[1]), w, h};
      transform_dirty_ = true;
      break;
    }
    case Op::DepthRange:
      depth_range_ = {float(std::clamp(dbl(a), 0.0, 1.0)), float(std::clamp(dbl(a + 2), 0.0, 1.0))};
      transform_dirty_ = true;
      break;
    case Op::BindTexture:
      if (a[0] == GL_TEXTURE_2D && active_texture_ < scene::kMaxTexUnits) {
        state_.texture_2d[active_texture_] = a[1];
        state_dirty_ = true;
      }
      break;
    case Op::ActiveTexture:
      // Mesa accepts up to GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS; the mirror
      // keeps state for the first kMaxTexUnits and ignores the rest.
      if (a[0] >= GL_TEXTURE0 && a[0] < GL_TEXTURE0 + 192) active_texture_ = a[0] - GL_TEXTURE0;
      break;
    case Op::TexEnvMode:
      if (active_texture_ < scene::kMaxTexUnits) {
        state_.texture_env_mode[active_texture_] = a[0];
        state_dirty_ = true;
      }
      break;
    case Op::TexEnvColor:
      if (active_texture_ < scene::kMaxTexUnits) {
        for (int i = 0; i < 4; ++i) state_.texture_env_color[size_t(i)] = clampColor(flt(a[i]));
        state_dirty_ = true;
      }
      break;
    case Op::AlphaFunc:
      if (a[0] >= GL_NEVER && a[0] <= GL_ALWAYS) {
        state_.alpha_func = a[0];
        state_.alpha_ref = std::clamp(flt(a[1]), 0.0f, 1.0f);
        state_dirty_ = true;
      }
      break;
    case Op::PushAttrib: pushAttrib(a[0]); break;
    case Op::PopAttrib: popAttrib(); break;
    case Op::ClearColor:
      for (int i = 0; i < 4; ++i) clear_color_[i] = clampColor(flt(a[i]));
      break;
    case Op::Clear:
      // Other bits are GL_INVALID_VALUE: nothing is cleared.
      if (a[0] & ~(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT | GL_ACCUM_BUFFER_BIT)) break;
      // A depth clear after the frame's first batches starts a new depth layer.
      if ((a[0] & GL_DEPTH_BUFFER_BIT) && !stream_.batches.empty() && layer_ < 0xffff) ++layer_;
      // The frame's background: the colour of its first colour clear.
      if ((a[0] & GL_COLOR_BUFFER_BIT) && !stream_.cleared && recording()) {
        stream_.clear_color = clear_color_;
        stream_.cleared = true;
      }
      break;
    case Op::ListBase: list_base_ = a[0]; break;
    case Op::CallList: executeList(a[0]); break;
    case Op::CallLists:
      // a[0] = count, then the list names without the base (added now).
      for (uint32_t i = 0; i < a[0] && i + 1 < n; ++i) executeList(list_base_ + a[1 + i]);
      break;
    case Op::kCount: break;
  }
}

// ---------------------------------------------------------------------------
// Display lists.

void Context::newList(uint32_t list, uint32_t mode) {
  if (list == 0 || (mode != GL_COMPILE && mode != GL_COMPILE_AND_EXECUTE)) return;  // GL_INVALID_VALUE/ENUM
  if (compiling_ || in_begin_) return;                                             // GL_INVALID_OPERATION
  compiling_ = list;
  compile_execute_ = mode == GL_COMPILE_AND_EXECUTE;
  compile_ops_.clear();
  {
    std::lock_guard lock(share_->mutex);
    compile_version_ = ++share_->next_version;
  }
  list_source_ = {scene::SourceKind::DisplayList, list, compile_version_};
}

void Context::endList() {
  if (!compiling_ || in_begin_) return;
  {
    std::lock_guard lock(share_->mutex);
    DisplayList& l = share_->lists[compiling_];
    l.version = compile_version_;
    l.ops.assign(compile_ops_.begin(), compile_ops_.end());
  }
  compiling_ = 0;
  compile_execute_ = false;
  compile_ops_.clear();
}

void Context::deleteLists(uint32_t list, int32_t range) {
  if (range < 0 || in_begin_) return;
  std::lock_guard lock(share_->mutex);
  const uint64_t last = uint64_t(list) + uint64_t(range);
  if (uint64_t(range) > share_->lists.size()) {
    for (auto it = share_->lists.begin(); it != share_->lists.end();)
      it = (it->first >= list && it->first < last) ? share_->lists.erase(it) : std::next(it);
  } else {
    for (uint64_t id = list; id < last; ++id) share_->lists.erase(uint32_t(id));
  }
}

void Context::executeList(uint32_t id) {
  if (list_depth_ >= kMaxListNesting) return;
  std::lock_guard lock(share_->mutex);
  auto it = share_->lists.find(id);
  if (it == share_->lists.end()) return;  // calling an undefined list is a no-op
  const scene::Source saved = list_source_;
  list_source_ = {scene::SourceKind::DisplayList, id, it->second.version};
  ++list_depth_;
  // The list cannot change while it runs: glNewList/glDeleteLists are not
  // compiled, and other threads wait on the share group's lock.
  const std::vector<uint32_t>& ops = it->second.ops;
  for (size_t at = 0; at < ops.size();) {
    const uint32_t head = ops[at];
    const uint32_t n = head >> 16;
    if (at + 1 + n > ops.size()) break;
    execute(Op(head & 0xffff), ops.data() + at + 1, n);
    at += 1 + n;
  }
  --list_depth_;
  list_source_ = saved;
}

void Context::callLists(int32_t n, uint32_t type, const void* lists) {
  if (n < 0 || !lists) return;
  const uint32_t size = type == kGl2Bytes ? 2 : type == kGl3Bytes ? 3 : type == kGl4Bytes ? 4 : typeSize(type);
  if (size == 0 || type == kGlDouble || type == kGlHalfFloat) return;  // GL_INVALID_ENUM
  std::vector<uint32_t> a;
  a.reserve(size_t(n) + 1);
  a.push_back(uint32_t(n));
  const auto* p = static_cast<const uint8_t*>(lists);
  for (int32_t i = 0; i < n; ++i) {
    uint32_t id = 0;
    const uint8_t* e = p + size_t(i) * size;
    switch (type) {
      case kGl2Bytes: id = (uint32_t(e[0]) << 8) | e[1]; break;
      case kGl3Bytes: id = (uint32_t(e[0]) << 16) | (uint32_t(e[1]) << 8) | e[2]; break;
      case kGl4Bytes: id = (uint32_t(e[0]) << 24) | (uint32_t(e[1]) << 16) | (uint32_t(e[2]) << 8) | e[3]; break;
      case kGlFloat: { float f; std::memcpy(&f, e, 4); id = uint32_t(int64_t(f)); break; }
      case kGlByte: id = uint32_t(int32_t(int8_t(e[0]))); break;
      case kGlShort: { int16_t v; std::memcpy(&v, e, 2); id = uint32_t(int32_t(v)); break; }
      case kGlUnsignedShort: { uint16_t v; std::memcpy(&v, e, 2); id = v; break; }
      case kGlUnsignedByte: id = e[0]; break;
      default: std::memcpy(&id, e, 4); break;
    }
    a.push_back(id);
  }
  call(Op::CallLists, a.data(), uint32_t(a.size()));
}

// ---------------------------------------------------------------------------
// Immediate mode.

void Context::begin(uint32_t mode) {
  if (!isPrimitiveMode(mode)) return;  // GL_INVALID_ENUM
  in_begin_ = true;
  begin_mode_ = mode;
  begin_attribs_ = cur_.given;
  stage_.clear();
  stage_count_ = 0;
}

void Context::end() {
  if (!in_begin_) return;  // glEnd without glBegin: GL_INVALID_OPERATION
  in_begin_ = false;
  scratch_indices_.clear();
  const uint32_t nidx = decompose(begin_mode_, stage_count_, scratch_indices_);
  if (nidx == 0) return;
  emit(primitiveOf(begin_mode_), begin_attribs_, stage_.data(), stage_count_, scratch_indices_.data(), nidx,
       sourceOr({scene::SourceKind::Immediate, 0, 0}));
}

void Context::relayoutStage(uint32_t attribs) {
  // An attribute given for the first time inside glBegin/glEnd: the earlier
  // vertices get the value that was current for them (the default).
  const scene::VertexLayout from = scene::layoutOf(begin_attribs_), to = scene::layoutOf(attribs);
  std::vector<float> next(size_t(stage_count_) * to.stride);
  const uint32_t added = attribs & ~begin_attribs_;
  for (uint32_t v = 0; v < stage_count_; ++v) {
    const float* src = stage_.data() + size_t(v) * from.stride;
    float* dst = next.data() + size_t(v) * to.stride;
    std::copy(src, src + 4, dst);
    auto move = [&](int32_t f, int32_t t, uint32_t n, uint32_t bit, const float* def) {
      if (t < 0) return;
      if (added & bit) std::copy(def, def + n, dst + t);
      else std::copy(src + f, src + f + n, dst + t);
    };
    move(from.normal, to.normal, 3, scene::kAttribNormal, cur_.normal.data());
    move(from.color, to.color, 4, scene::kAttribColor, cur_.color.data());
    move(from.secondary_color, to.secondary_color, 3, scene::kAttribSecondaryColor, cur_.secondary_color.data());
    move(from.edge_flag, to.edge_flag, 1, scene::kAttribEdgeFlag, &cur_.edge_flag);
    for (uint32_t u = 0; u < scene::kMaxTexUnits; ++u)
      move(from.texcoord[u], to.texcoord[u], 4, scene::attribTexCoord(u), cur_.texcoord[u].data());
  }
  stage_.swap(next);
  begin_attribs_ = attribs;
}

void Context::setAttrib(uint32_t bit, const float* v, uint32_t n, float* dst) {
  if (in_begin_ && !(begin_attribs_ & bit)) relayoutStage(begin_attribs_ | bit);
  std::copy(v, v + n, dst);
  cur_.given |= bit;
}

void Context::execVertex(const float* v) {
  if (!in_begin_) return;  // a vertex outside glBegin/glEnd does nothing
  const scene::VertexLayout l = scene::layoutOf(begin_attribs_);
  const size_t at = stage_.size();
  stage_.resize(at + l.stride);
  float* d = stage_.data() + at;
  std::copy(v, v + 4, d);
  if (l.normal >= 0) std::copy(cur_.normal.begin(), cur_.normal.end(), d + l.normal);
  if (l.color >= 0) std::copy(cur_.color.begin(), cur_.color.end(), d + l.color);
  if (l.secondary_color >= 0) std::copy(cur_.secondary_color.begin(), cur_.secondary_color.end(), d + l.secondary_color);
  if (l.edge_flag >= 0) d[l.edge_flag] = cur_.edge_flag;
  for (uint32_t u = 0; u < scene::kMaxTexUnits; ++u)
    if (l.texcoord[u] >= 0) std::copy(cur_.texcoord[u].begin(), cur_.texcoord[u].end(), d + l.texcoord[u]);
  ++stage_count_;
}

// ---------------------------------------------------------------------------
// Matrices and state.

std::vector<Mat4>* Context::currentStack() {
  switch (matrix_mode_) {
    case GL_MODELVIEW: return &modelview_;
    case GL_PROJECTION: return &projection_;
    default: return active_texture_ < scene::kMaxTexUnits ? &texture_matrix_[active_texture_] : nullptr;
  }
}

Mat4& Context::top() {
  static thread_local Mat4 sink;  // texture units past kMaxTexUnits
  auto* s = currentStack();
  return s ? s->back() : sink;
}

void Context::matrixChanged() {
  if (matrix_mode_ != GL_TEXTURE) transform_dirty_ = true;
}

void Context::enable(uint32_t cap, bool on) {
  auto flag = [&](uint32_t& word, uint32_t bit) {
    const uint32_t before = word;
    word = on ? (word | bit) : (word & ~bit);
    if (word != before) state_dirty_ = true;
  };
  switch (cap) {
    case GL_LIGHTING: flag(state_.enables, scene::kEnableLighting); return;
    case GL_COLOR_MATERIAL: flag(state_.enables, scene::kEnableColorMaterial); return;
    case GL_CULL_FACE: flag(state_.enables, scene::kEnableCullFace); return;
    case GL_DEPTH_TEST: flag(state_.enables, scene::kEnableDepthTest); return;
    case GL_BLEND: flag(state_.enables, scene::kEnableBlend); return;
    case GL_NORMALIZE: flag(state_.enables, scene::kEnableNormalize); return;
    case GL_RESCALE_NORMAL: flag(state_.enables, scene::kEnableRescaleNormal); return;
    case GL_ALPHA_TEST: flag(state_.enables, scene::kEnableAlphaTest); return;
    case GL_FOG: flag(state_.enables, scene::kEnableFog); return;
    case GL_POLYGON_OFFSET_FILL: flag(state_.enables, scene::kEnablePolygonOffsetFill); return;
    case GL_LINE_STIPPLE: flag(state_.enables, scene::kEnableLineStipple); return;
    case GL_LINE_SMOOTH: flag(state_.enables, scene::kEnableLineSmooth); return;
    case GL_VERTEX_PROGRAM_ARB: arb_vertex_program_ = on; return;
    default: break;
  }
  if (cap >= GL_TEXTURE_GEN_S && cap <= GL_TEXTURE_GEN_Q) { flag(state_.enables, scene::kEnableTexGen); return; }
  if (cap >= GL_LIGHT0 && cap < GL_LIGHT0 + 8) { flag(state_.light_enables, 1u << (cap - GL_LIGHT0)); return; }
  if (active_texture_ >= scene::kMaxTexUnits) return;
  uint32_t& tex = state_.texture_enables[active_texture_];
  switch (cap) {
    case GL_TEXTURE_1D: flag(tex, 1); break;
    case GL_TEXTURE_2D: flag(tex, 2); break;
    case GL_TEXTURE_3D: flag(tex, 4); break;
    case GL_TEXTURE_CUBE_MAP: flag(tex, 8); break;
    default: break;  // a cap the mirror does not track (or an invalid one)
  }
}

void Context::light(uint32_t which, uint32_t pname, const float* v) {
  if (which < GL_LIGHT0 || which >= GL_LIGHT0 + 8) return;
  scene::LightState& l = state_.lights[which - GL_LIGHT0];
  switch (pname) {
    case GL_AMBIENT: std::copy(v, v + 4, l.ambient.begin()); break;
    case GL_DIFFUSE: std::copy(v, v + 4, l.diffuse.begin()); break;
    case GL_SPECULAR: std::copy(v, v + 4, l.specular.begin()); break;
    case GL_POSITION: {
      // Stored in eye space: transformed by the modelview current now.
      const std::array<double, 4> p = transformPoint(modelview_.back(), v[0], v[1], v[2], v[3]);
      for (int i = 0; i < 4; ++i) l.position[i] = float(p[i]);
      break;
    }
    case GL_SPOT_DIRECTION: {
      const std::array<double, 4> d = transformPoint(modelview_.back(), v[0], v[1], v[2], 0.0);
      for (int i = 0; i < 3; ++i) l.spot_direction[i] = float(d[i]);
      break;
    }
    case GL_SPOT_EXPONENT:
      if (v[0] < 0 || v[0] > 128) return;
      l.spot_exponent = v[0];
      break;
    case GL_SPOT_CUTOFF:
      if ((v[0] < 0 || v[0] > 90) && v[0] != 180) return;
      l.spot_cutoff = v[0];
      break;
    case GL_CONSTANT_ATTENUATION: if (v[0] < 0) return; l.constant_attenuation = v[0]; break;
    case GL_LINEAR_ATTENUATION: if (v[0] < 0) return; l.linear_attenuation = v[0]; break;
    case GL_QUADRATIC_ATTENUATION: if (v[0] < 0) return; l.quadratic_attenuation = v[0]; break;
    default: return;
  }
  state_dirty_ = true;
}

void Context::material(uint32_t face, uint32_t pname, const float* v) {
  if (!isFace(face)) return;
  if (pname == GL_SHININESS && (v[0] < 0 || v[0] > 128)) return;
  for (int f = 0; f < 2; ++f) {
    if ((f == 0 && face == GL_BACK) || (f == 1 && face == GL_FRONT)) continue;
    scene::MaterialState& m = state_.material[f];
    switch (pname) {
      case GL_AMBIENT: std::copy(v, v + 4, m.ambient.begin()); break;
      case GL_DIFFUSE: std::copy(v, v + 4, m.diffuse.begin()); break;
      case GL_SPECULAR: std::copy(v, v + 4, m.specular.begin()); break;
      case GL_EMISSION: std::copy(v, v + 4, m.emission.begin()); break;
      case GL_SHININESS: m.shininess = v[0]; break;
      case GL_AMBIENT_AND_DIFFUSE:
        std::copy(v, v + 4, m.ambient.begin());
        std::copy(v, v + 4, m.diffuse.begin());
        break;
      default: return;  // GL_COLOR_INDEXES and invalid names
    }
  }
  state_dirty_ = true;
}

void Context::pushAttrib(uint32_t mask) {
  if (attrib_stack_.size() >= kMaxAttribDepth) return;  // GL_STACK_OVERFLOW
  attrib_stack_.push_back(
      {mask, cur_, state_, viewport_, depth_range_, matrix_mode_, active_texture_, clear_color_, arb_vertex_program_});
}

void Context::popAttrib() {
  if (attrib_stack_.empty()) return;  // GL_STACK_UNDERFLOW
  const AttribSnapshot s = attrib_stack_.back();
  attrib_stack_.pop_back();
  const uint32_t m = s.mask;
  scene::RenderState& st = state_;
  const scene::RenderState& o = s.state;
  auto enableBits = [&](uint32_t bits_mask) { st.enables = (st.enables & ~bits_mask) | (o.enables & bits_mask); };
  if (m & GL_CURRENT_BIT) {
    const uint32_t given = cur_.given;
    cur_ = s.cur;
    cur_.given = given | s.cur.given;
  }
  if (m & GL_ENABLE_BIT) {
    st.enables = o.enables;
    st.light_enables = o.light_enables;
    st.texture_enables = o.texture_enables;
    arb_vertex_program_ = s.arb_vertex_program;
  }
  if (m & GL_LIGHTING_BIT) {
    st.lights = o.lights;
    st.material = o.material;
    st.light_model_ambient = o.light_model_ambient;
    st.light_model_two_side = o.light_model_two_side;
    st.light_model_local_viewer = o.light_model_local_viewer;
    st.color_material_face = o.color_material_face;
    st.color_material_mode = o.color_material_mode;
    st.shade_model = o.shade_model;
    st.light_enables = o.light_enables;
    enableBits(scene::kEnableLighting | scene::kEnableColorMaterial);
  }
  if (m & GL_POLYGON_BIT) {
    st.front_face = o.front_face;
    st.cull_face_mode = o.cull_face_mode;
    st.polygon_mode_front = o.polygon_mode_front;
    st.polygon_mode_back = o.polygon_mode_back;
    enableBits(scene::kEnableCullFace | scene::kEnablePolygonOffsetFill);
  }
  if (m & GL_DEPTH_BUFFER_BIT) {
    st.depth_func = o.depth_func;
    st.depth_mask = o.depth_mask;
    enableBits(scene::kEnableDepthTest);
  }
  if (m & GL_COLOR_BUFFER_BIT) {
    st.blend_src = o.blend_src;
    st.blend_dst = o.blend_dst;
    st.alpha_func = o.alpha_func;
    st.alpha_ref = o.alpha_ref;
    clear_color_ = s.clear_color;
    enableBits(scene::kEnableBlend | scene::kEnableAlphaTest);
  }
  if (m & GL_LINE_BIT) {
    st.line_width = o.line_width;
    enableBits(scene::kEnableLineStipple | scene::kEnableLineSmooth);
  }
  if (m & GL_POINT_BIT) st.point_size = o.point_size;
  if (m & GL_FOG_BIT) enableBits(scene::kEnableFog);
  if (m & GL_TRANSFORM_BIT) {
    matrix_mode_ = s.matrix_mode;
    enableBits(scene::kEnableNormalize | scene::kEnableRescaleNormal);
  }
  if (m & GL_TEXTURE_BIT) {
    st.texture_2d = o.texture_2d;
    st.texture_enables = o.texture_enables;
    st.texture_env_mode = o.texture_env_mode;
    st.texture_env_color = o.texture_env_color;
    active_texture_ = s.active_texture;
    enableBits(scene::kEnableTexGen);
  }
  if (m & GL_VIEWPORT_BIT) {
    viewport_ = s.viewport;
    depth_range_ = s.depth_range;
    transform_dirty_ = true;
  }
  state_dirty_ = true;
}

// ---------------------------------------------------------------------------
// Client state.

void Context::setArray(ArrayState& a, int32_t size, uint32_t type, int32_t stride, const void* pointer, bool bgra) {
  a.size = size;
  a.type = type;
  a.stride = stride;
  a.pointer = pointer;
  a.buffer = client_.array_buffer;
  a.bgra = bgra;
}

void Context::enableClientState(uint32_t array, bool on) {
  ArrayState* a = nullptr;
  switch (array) {
    case GL_VERTEX_ARRAY: a = &client_.vertex; break;
    case GL_NORMAL_ARRAY: a = &client_.normal; break;
    case GL_COLOR_ARRAY: a = &client_.color; break;
    case GL_SECONDARY_COLOR_ARRAY: a = &client_.secondary_color; break;
    case GL_EDGE_FLAG_ARRAY: a = &client_.edge_flag; break;
    case GL_TEXTURE_COORD_ARRAY:
      if (client_.client_active_texture < scene::kMaxTexUnits) a = &client_.texcoord[client_.client_active_texture];
      break;
    default: break;
  }
  if (a) a->enabled = on;
}

void Context::clientActiveTexture(uint32_t texture) {
  if (texture >= GL_TEXTURE0 && texture < GL_TEXTURE0 + scene::kMaxTexUnits)
    client_.client_active_texture = texture - GL_TEXTURE0;
}

void Context::pushClientAttrib(uint32_t mask) {
  if (client_attrib_stack_.size() >= kMaxAttribDepth) return;
  client_attrib_stack_.push_back({mask, client_});
}

void Context::popClientAttrib() {
  if (client_attrib_stack_.empty()) return;
  const ClientSnapshot s = client_attrib_stack_.back();
  client_attrib_stack_.pop_back();
  if (s.mask & GL_CLIENT_VERTEX_ARRAY_BIT) client_ = s.client;
}

void Context::interleavedArrays(uint32_t format, int32_t stride, const void* pointer) {
  // The fourteen formats of GL 2.1 table 2.5: which arrays, their sizes and
  // offsets. tc/cc/nc/vc: texcoord/colour/normal/vertex components (0: none).
  struct Format { uint32_t fmt; int tc, cc; uint32_t ctype; int nc, vc; };
  static constexpr Format kFormats[] = {
      {0x2A20, 0, 0, 0, 0, 2},         {0x2A21, 0, 0, 0, 0, 3},         {0x2A22, 0, 4, kGlUnsignedByte, 0, 2},
      {0x2A23, 0, 4, kGlUnsignedByte, 0, 3}, {0x2A24, 0, 3, kGlFloat, 0, 3}, {0x2A25, 0, 0, 0, 3, 3},
      {0x2A26, 0, 4, kGlFloat, 3, 3},  {0x2A27, 2, 0, 0, 0, 3},         {0x2A28, 4, 0, 0, 0, 4},
      {0x2A29, 2, 4, kGlUnsignedByte, 0, 3}, {0x2A2A, 2, 3, kGlFloat, 0, 3}, {0x2A2B, 2, 0, 0, 3, 3},
      {0x2A2C, 2, 4, kGlFloat, 3, 3},  {0x2A2D, 4, 4, kGlFloat, 3, 4},
  };
  const Format* f = nullptr;
  for (const Format& k : kFormats)
    if (k.fmt == format) f = &k;
  if (!f || stride < 0) return;  // GL_INVALID_ENUM / GL_INVALID_VALUE
  const int csize = f->cc == 0 ? 0 : f->ctype == kGlUnsignedByte ? 4 : 4 * f->cc;
  const int pc = f->tc * 4, pn = pc + csize, pv = pn + f->nc * 4;
  const int32_t s = stride != 0 ? stride : pv + f->vc * 4;
  const auto* base = static_cast<const uint8_t*>(pointer);
  const uint32_t unit = client_.client_active_texture;
  ArrayState* tex = unit < scene::kMaxTexUnits ? &client_.texcoord[unit] : nullptr;
  if (tex) tex->enabled = f->tc != 0;
  if (tex && f->tc) setArray(*tex, f->tc, kGlFloat, s, base, false);
  client_.edge_flag.enabled = false;
  client_.secondary_color.enabled = false;
  client_.color.enabled = f->cc != 0;
  if (f->cc) setArray(client_.color, f->cc, f->ctype, s, base + pc, false);
  client_.normal.enabled = f->nc != 0;
  if (f->nc) setArray(client_.normal, 3, kGlFloat, s, base + pn, false);
  client_.vertex.enabled = true;
  setArray(client_.vertex, f->vc, kGlFloat, s, base + pv, false);
}

// ---------------------------------------------------------------------------
// Buffer objects.

BufferShadow* Context::boundShadow(uint32_t target) {
  const uint32_t id = target == GL_ARRAY_BUFFER ? client_.array_buffer
                      : target == GL_ELEMENT_ARRAY_BUFFER ? client_.element_array_buffer : 0;
  if (!id) return nullptr;
  return &share_->buffers[id];
}

void Context::bindBuffer(uint32_t target, uint32_t buffer) {
  if (target == GL_ARRAY_BUFFER) client_.array_buffer = buffer;
  else if (target == GL_ELEMENT_ARRAY_BUFFER) client_.element_array_buffer = buffer;
}

void Context::bufferData(uint32_t target, int64_t size, const void* data) {
  if (size < 0) return;
  std::lock_guard lock(share_->mutex);
  BufferShadow* b = boundShadow(target);
  if (!b || b->map_pointer) return;  // not a target we shadow, or mapped (GL_INVALID_OPERATION)
  b->data.assign(size_t(size), 0);
  if (data && size) std::memcpy(b->data.data(), data, size_t(size));
  b->defined = true;
  b->version++;
}

void Context::bufferSubData(uint32_t target, int64_t offset, int64_t size, const void* data) {
  if (offset < 0 || size < 0 || !data) return;
  std::lock_guard lock(share_->mutex);
  BufferShadow* b = boundShadow(target);
  if (!b || b->map_pointer || uint64_t(offset) + uint64_t(size) > b->data.size()) return;  // GL rejects these
  std::memcpy(b->data.data() + offset, data, size_t(size));
  b->version++;
}

void Context::mapBuffer(uint32_t target, void* pointer, uint64_t offset, uint64_t length, uint32_t access_bits) {
  std::lock_guard lock(share_->mutex);
  BufferShadow* b = boundShadow(target);
  if (!b || !pointer || offset > b->data.size()) return;
  if (length == UINT64_MAX) length = b->data.size() - offset;  // glMapBuffer: the whole buffer
  if (length > b->data.size() - offset) return;
  b->map_pointer = static_cast<uint8_t*>(pointer);
  b->map_offset = offset;
  b->map_length = length;
  b->map_writes = access_bits & 2;           // GL_MAP_WRITE_BIT
  b->map_explicit_flush = access_bits & 0x10;  // GL_MAP_FLUSH_EXPLICIT_BIT
}

void Context::flushMappedRange(uint32_t target, int64_t offset, int64_t length) {
  std::lock_guard lock(share_->mutex);
  BufferShadow* b = boundShadow(target);
  if (!b || !b->map_pointer || !b->map_explicit_flush || offset < 0 || length < 0 ||
      uint64_t(offset) + uint64_t(length) > b->map_length)
    return;
  std::memcpy(b->data.data() + b->map_offset + offset, b->map_pointer + offset, size_t(length));
  b->version++;
}

void Context::unmapBuffer(uint32_t target) {
  std::lock_guard lock(share_->mutex);
  BufferShadow* b = boundShadow(target);
  if (!b || !b->map_pointer) return;
  // The mapping is still valid here: the hook calls this before the real unmap.
  if (b->map_writes && !b->map_explicit_flush) {
    std::memcpy(b->data.data() + b->map_offset, b->map_pointer, size_t(b->map_length));
    b->version++;
  }
  b->map_pointer = nullptr;
}

void Context::deleteBuffers(int32_t n, const uint32_t* buffers) {
  if (n < 0 || !buffers) return;
  std::lock_guard lock(share_->mutex);
  for (int32_t i = 0; i < n; ++i) {
    const uint32_t id = buffers[i];
    if (!id) continue;
    share_->buffers.erase(id);
    if (client_.array_buffer == id) client_.array_buffer = 0;
    if (client_.element_array_buffer == id) client_.element_array_buffer = 0;
  }
}

// ---------------------------------------------------------------------------
// Frames.

scene::Source Context::sourceOr(scene::Source s) const {
  if (list_depth_ > 0 || (compiling_ && compile_execute_)) return list_source_;
  return s;
}

bool Context::reserveFrameVertices(uint64_t n) {
  if (frame_dropped_) return false;
  frame_vertices_ += n;
  if (frame_vertices_ > config().max_frame_vertices) {
    frame_dropped_ = true;
    static bool logged = false;
    if (!logged) {
      logged = true;
      log("a frame has more than %llu vertices (RESTYLE_MAX_VERTICES); such frames are not recorded",
          static_cast<unsigned long long>(config().max_frame_vertices));
    }
    return false;
  }
  return true;
}

// The transform of the batch being emitted: the fixed-function matrices, or
// a captured draw's.
void Context::recordTransform() {
  if (captured_transform_) {
    const scene::Transform& t = *captured_transform_;
    // A batch whose projection comes later has a transform of its own.
    if (captured_later_ || stream_.transforms.empty() || !(stream_.transforms.back() == t))
      stream_.transforms.push_back(t);
    transform_index_ = uint32_t(stream_.transforms.size() - 1);
    transform_dirty_ = true;  // the next fixed-function batch records its own
    return;
  }
  if (!transform_dirty_ && !stream_.transforms.empty()) return;
  scene::Transform t;
  for (int i = 0; i < 16; ++i) {
    t.modelview[i] = float(modelview_.back()[i]);
    t.projection[i] = float(projection_.back()[i]);
  }
  t.viewport = viewport_;
  t.depth_range = depth_range_;
  if (stream_.transforms.empty() || !(stream_.transforms.back() == t)) stream_.transforms.push_back(t);
  transform_index_ = uint32_t(stream_.transforms.size() - 1);
  transform_dirty_ = false;
}

void Context::notCaptured(scene::NotCaptured why, uint32_t draws, uint64_t vertices) {
  if (!recording()) return;
  stream_.not_captured.draws[uint32_t(why)] += draws;
  stream_.not_captured.vertices += vertices;
}

bool Context::stageReason(scene::NotCaptured& why) const {
  if (refuse_draws_) why = scene::NotCaptured::Refused;
  else if (vertex_stage_.program) why = scene::NotCaptured::ShaderProgram;
  else if (vertex_stage_.pipeline) why = scene::NotCaptured::ProgramPipeline;
  else if (arb_vertex_program_) why = scene::NotCaptured::ArbVertexProgram;
  else return false;
  return true;
}

bool Context::uncapturable(uint64_t vertices) {
  scene::NotCaptured why;
  if (!stageReason(why)) return false;
  notCaptured(why, 1, vertices);
  return true;
}

void Context::unrecordedDraws(uint32_t draws, uint64_t vertices) {
  if (in_begin_ || (compiling_ && !compile_execute_)) return;
  scene::NotCaptured why = scene::NotCaptured::DrawCommand;
  stageReason(why);
  notCaptured(why, draws, vertices);
}

void Context::emit(scene::Primitive prim, uint32_t attribs, const float* verts, uint32_t nverts, const uint32_t* idx,
                   uint32_t nidx, scene::Source source) {
  if (float* out = emitSpace(prim, attribs, nverts, idx, nidx, source)) {
    std::memcpy(out, verts, size_t(nverts) * scene::layoutOf(attribs).stride * sizeof(float));
    applyTextureMatrices(out, attribs, nverts);
  }
}

// Texture coordinates as the fixed-function pipeline uses them: through
// each unit's texture matrix (programs that give coordinates in texels,
// SFML's among them, scale them there).
void Context::applyTextureMatrices(float* out, uint32_t attribs, uint32_t nverts) const {
  const scene::VertexLayout lay = scene::layoutOf(attribs);
  for (uint32_t u = 0; u < scene::kMaxTexUnits; ++u) {
    if (lay.texcoord[u] < 0 || texture_matrix_[u].empty() || texture_matrix_[u].back() == identity()) continue;
    const Mat4& m = texture_matrix_[u].back();
    for (uint32_t v = 0; v < nverts; ++v) {
      float* t = out + size_t(v) * lay.stride + lay.texcoord[u];
      const double in[4] = {t[0], t[1], t[2], t[3]};
      for (int r = 0; r < 4; ++r) t[r] = float(m[r] * in[0] + m[4 + r] * in[1] + m[8 + r] * in[2] + m[12 + r] * in[3]);
    }
  }
}

float* Context::emitSpace(scene::Primitive prim, uint32_t attribs, uint32_t nverts, const uint32_t* idx, uint32_t nidx,
                          scene::Source source) {
  if (!recording() || (!captured_transform_ && uncapturable(nverts)) || !reserveFrameVertices(nverts)) return nullptr;
  recordTransform();
  if (state_dirty_ || stream_.states.empty()) {
    if (state_.enables & scene::kEnableColorMaterial) {
      // Colour material: the tracked material components follow the current
      // colour (the last one given before this batch ends).
      const uint32_t face = state_.color_material_face, mode = state_.color_material_mode;
      for (int f = 0; f < 2; ++f) {
        if ((f == 0 && face == GL_BACK) || (f == 1 && face == GL_FRONT)) continue;
        scene::MaterialState& m = state_.material[f];
        if (mode == GL_AMBIENT || mode == GL_AMBIENT_AND_DIFFUSE) m.ambient = cur_.color;
        if (mode == GL_DIFFUSE || mode == GL_AMBIENT_AND_DIFFUSE) m.diffuse = cur_.color;
        if (mode == GL_SPECULAR) m.specular = cur_.color;
        if (mode == GL_EMISSION) m.emission = cur_.color;
      }
    }
    if (stream_.states.empty() || !(stream_.states.back() == state_)) stream_.states.push_back(state_);
    state_index_ = uint32_t(stream_.states.size() - 1);
    state_dirty_ = false;
  }
  const uint32_t stride = scene::layoutOf(attribs).stride;
  scene::Batch* last = stream_.batches.empty() ? nullptr : &stream_.batches.back();
  // A captured draw is a batch (and an object) of its own.
  const bool merge = last && !captured_transform_ && last->primitive == prim && last->attribs == attribs &&
                     last->source == source &&
                     last->eye_space == captured_eye_space_ &&
                     last->transform == transform_index_ && last->state == state_index_ && last->layer == layer_ &&
                     uint64_t(last->vertex_count) + nverts < (1ull << 31);
  const uint32_t base = merge ? last->vertex_count : 0;
  if (!merge) {
    scene::Batch b;
    b.primitive = prim;
    b.attribs = attribs;
    b.data_offset = stream_.data.size();
    b.index_offset = stream_.indices.size() - (idx ? 0 : nidx);
    b.transform = transform_index_;
    b.state = state_index_;
    b.source = source;
    b.eye_space = captured_eye_space_;
    b.layer = layer_;
    stream_.batches.push_back(b);
    last = &stream_.batches.back();
  }
  const size_t at = stream_.data.size();
  stream_.data.resize(at + size_t(nverts) * stride);
  const size_t first = stream_.indices.size() - (idx ? 0 : nidx);
  if (idx) stream_.indices.insert(stream_.indices.end(), idx, idx + nidx);
  if (base != 0) {
    uint32_t* out = stream_.indices.data() + first;
    for (uint32_t i = 0; i < nidx; ++i) out[i] += base;
  }
  last->vertex_count += nverts;
  last->index_count += nidx;
  return stream_.data.data() + at;
}

namespace {
std::atomic<Context::FrameEndHook> g_frame_end_hook{nullptr};
}  // namespace

void Context::setFrameEndHook(FrameEndHook fn) { g_frame_end_hook.store(fn, std::memory_order_release); }

void Context::endFrame(scene::FrameEnd reason, bool always) {
  if (in_begin_) return;  // a swap or read inside glBegin/glEnd is an error
  if (before_frame_end_) before_frame_end_(this);
  if (FrameEndHook hook = g_frame_end_hook.load(std::memory_order_acquire); hook && recording()) hook(this, stream_);
  const bool swap = reason == scene::FrameEnd::SwapBuffers;
  const bool empty = stream_.batches.empty() && stream_.not_captured.total() == 0 && !frame_dropped_;
  if (empty && swap && ended_by_read_) {
    // The program read the finished image (glReadPixels, ...) and then
    // swapped: that frame has already been handed on. A clear since the
    // read is of a buffer the swap leaves undefined: not the next frame's.
    ended_by_read_ = false;
    stream_.clear_color = {0, 0, 0, 0};
    stream_.cleared = false;
    swapEndedNoFrame();
    return;
  }
  if (empty && !always) return;
  ended_by_read_ = !swap;
  stream_.context = number_;
  stream_.end = reason;
  submitFrame(stream_, frame_dropped_);
  ++frames_ended_;
  stream_.clear();
  transform_dirty_ = state_dirty_ = true;
  frame_dropped_ = false;
  frame_vertices_ = 0;
  layer_ = 0;
}

}  // namespace restyle::intercept
