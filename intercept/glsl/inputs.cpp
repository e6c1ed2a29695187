// What a captured draw's vertex stage reads (shadow.h): the program's
// uniform values, its uniform blocks' contents, the vertex attribute state
// and the vertex data. Read with GL queries (the layer's calls: errors and
// bindings put back), hashed so that a draw whose inputs are those of the
// frame before is taken from there instead of captured again.
#include <algorithm>
#include <cstring>
#include <map>

#include "intercept/glsl/shadow.h"
#include "scene/weld.h"

namespace restyle::intercept::glsl {

namespace {

// Reads one uniform's value into words (components words).
void readUniform(GLuint program, const Uniform& u, uint32_t* words) {
  if (u.kind == Kind::Int) CALL(glGetUniformiv, (program, u.from, reinterpret_cast<GLint*>(words)));
  else if (u.kind == Kind::Uint) CALL(glGetUniformuiv, (program, u.from, reinterpret_cast<GLuint*>(words)));
  else CALL(glGetUniformfv, (program, u.from, reinterpret_cast<GLfloat*>(words)));
}

Mat4 columns(const uint8_t* data, const BlockMat4& b) {
  float cols[4][4];
  for (int c = 0; c < 4; ++c) std::memcpy(cols[c], data + b.offset + c * b.matrix_stride, sizeof cols[c]);
  Mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[size_t(c * 4 + r)] = b.row_major ? cols[r][c] : cols[c][r];
  return m;
}

// Each uniform block's binding and the bytes bound there (its data size),
// hashed; the blocks' mat4 members into mat4s.
uint64_t readBlocks(const ContextState& cs, GLuint program, const Shadow& sh, std::vector<Mat4>& mat4s, uint64_t h) {
  std::vector<uint8_t>& data = scratch().bytes;
  for (const auto& [from, to] : sh.blocks) {
    GLint binding = 0, buffer = 0, size = 0;
    GLint64 start = 0, bound = 0;
    CALL(glGetActiveUniformBlockiv, (program, from, GL_UNIFORM_BLOCK_BINDING, &binding));
    CALL(glGetActiveUniformBlockiv, (program, from, GL_UNIFORM_BLOCK_DATA_SIZE, &size));
    CALL(glGetIntegeri_v, (GL_UNIFORM_BUFFER_BINDING, GLuint(binding), &buffer));
    CALL(glGetInteger64i_v, (GL_UNIFORM_BUFFER_START, GLuint(binding), &start));
    CALL(glGetInteger64i_v, (GL_UNIFORM_BUFFER_SIZE, GLuint(binding), &bound));
    const uint64_t words[3] = {uint64_t(from) << 32 | uint32_t(binding), uint64_t(uint32_t(buffer)), uint64_t(start)};
    h = scene::hashBulk(words, sizeof words, h);
    if (!buffer || size <= 0) continue;
    data.resize(size_t(size));
    if (!readBuffer(cs, GLuint(buffer), start, data.size(), data.data())) {
      h = scene::mix64(h + 1);  // unreadable: as good as changed
      continue;
    }
    h = scene::hashBulk(data.data(), data.size(), h);
    for (const BlockMat4& b : sh.block_mat4s)
      if (b.block == from && uint64_t(b.offset) + 3 * uint64_t(b.matrix_stride) + 16 <= data.size())
        mat4s.push_back(columns(data.data(), b));
  }
  return h;
}

// Where an attribute's data lies: its buffer (0: client memory), the byte
// offset (or pointer) of vertex 0, stride, the bytes of one element, and its
// divisor.
struct AttribSource {
  bool enabled = false;
  GLint buffer = 0, size = 4, type = GL_FLOAT, stride = 0, divisor = 0;
  uintptr_t pointer = 0;
  size_t element = 16;
};

size_t typeBytes(GLint type) {
  switch (type) {
    case GL_BYTE: case GL_UNSIGNED_BYTE: return 1;
    case GL_SHORT: case GL_UNSIGNED_SHORT: case GL_HALF_FLOAT: return 2;
    case GL_DOUBLE: return 8;
    default: return 4;  // float, int, fixed, and the packed 2_10_10_10 formats (one word for all four)
  }
}

// The attribute sources readState read last, for contentHash (the same draw).
thread_local std::vector<AttribSource> t_sources;

AttribSource attribSource(const ContextState& cs, GLuint loc) {
  AttribSource a;
  GLint enabled = 0, bgra = 0;
  CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_ENABLED, &enabled));
  a.enabled = enabled != 0;
  if (!a.enabled) return a;
  CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_BUFFER_BINDING, &a.buffer));
  CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_SIZE, &a.size));
  CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_TYPE, &a.type));
  CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_STRIDE, &a.stride));
  if (cs.es ? cs.major >= 3 : cs.at_least(3, 3))
    CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_ARRAY_DIVISOR, &a.divisor));
  void* p = nullptr;
  CALL(glGetVertexAttribPointerv, (loc, GL_VERTEX_ATTRIB_ARRAY_POINTER, &p));
  a.pointer = reinterpret_cast<uintptr_t>(p);
  if (a.size == GL_BGRA) bgra = 4;
  const bool packed = a.type == GL_INT_2_10_10_10_REV || a.type == GL_UNSIGNED_INT_2_10_10_10_REV ||
                      a.type == GL_UNSIGNED_INT_10F_11F_11F_REV;
  a.element = packed ? 4 : typeBytes(a.type) * size_t(bgra ? bgra : std::clamp(a.size, 1, 4));
  if (a.stride <= 0) a.stride = GLint(a.element);
  if (cs.es ? cs.at_least(3, 1) : cs.at_least(4, 3)) {
    // Vertex attribute binding (GL 4.3): the binding's offset and stride (the
    // attribute's buffer and divisor queries already answer for its binding).
    GLint binding = 0, relative = 0, stride = 0;
    GLint64 offset = 0;
    CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_BINDING, &binding));
    CALL(glGetVertexAttribiv, (loc, GL_VERTEX_ATTRIB_RELATIVE_OFFSET, &relative));
    CALL(glGetIntegeri_v, (GL_VERTEX_BINDING_STRIDE, GLuint(binding), &stride));
    CALL(glGetInteger64i_v, (GL_VERTEX_BINDING_OFFSET, GLuint(binding), &offset));
    if (a.buffer) {
      a.pointer = uintptr_t(offset) + uintptr_t(relative);
      a.stride = stride > 0 ? stride : GLint(a.element);
    }
  }
  return a;
}

}  // namespace

uint64_t readState(const ContextState& cs, GLuint program, const Shadow& sh, std::vector<uint32_t>& words,
                   std::vector<Mat4>& mat4s) {
  words.clear();
  mat4s.clear();
  for (const Uniform& u : sh.uniforms) {
    const size_t at = words.size();
    words.resize(at + u.components);
    readUniform(program, u, &words[at]);
    if (u.type == GL_FLOAT_MAT4) {
      Mat4 m;
      std::memcpy(m.data(), &words[at], sizeof m);
      mat4s.push_back(m);
    }
  }
  uint64_t h = scene::hashBulk(words.data(), words.size() * 4, 0x556e69666f726dull);
  h = readBlocks(cs, program, sh, mat4s, h);
  t_sources.clear();
  for (GLuint loc : sh.attributes) {
    const AttribSource a = attribSource(cs, loc);
    t_sources.push_back(a);
    if (!a.enabled) {
      float current[4] = {0, 0, 0, 1};
      CALL(glGetVertexAttribfv, (loc, GL_CURRENT_VERTEX_ATTRIB, current));
      h = scene::hashBulk(current, sizeof current, h ^ loc);
      continue;
    }
    const uint64_t w[4] = {uint64_t(loc) << 32 | uint32_t(a.buffer), uint64_t(a.pointer),
                           uint64_t(uint32_t(a.size)) << 32 | uint32_t(a.type),
                           uint64_t(uint32_t(a.stride)) << 32 | uint32_t(a.divisor)};
    h = scene::hashBulk(w, sizeof w, h);
  }
  return h;
}

void applyUniforms(const Shadow& sh, const std::vector<uint32_t>& words) {
  size_t at = 0;
  for (const Uniform& u : sh.uniforms) {
    const uint32_t* w = &words[at];
    at += u.components;
    const auto* iv = reinterpret_cast<const GLint*>(w);
    const auto* uv = reinterpret_cast<const GLuint*>(w);
    const auto* f = reinterpret_cast<const GLfloat*>(w);
    if (u.kind == Kind::Int) {
      if (u.components == 1) CALL(glUniform1iv, (u.to, 1, iv));
      else if (u.components == 2) CALL(glUniform2iv, (u.to, 1, iv));
      else if (u.components == 3) CALL(glUniform3iv, (u.to, 1, iv));
      else CALL(glUniform4iv, (u.to, 1, iv));
      continue;
    }
    if (u.kind == Kind::Uint) {
      if (u.components == 1) CALL(glUniform1uiv, (u.to, 1, uv));
      else if (u.components == 2) CALL(glUniform2uiv, (u.to, 1, uv));
      else if (u.components == 3) CALL(glUniform3uiv, (u.to, 1, uv));
      else CALL(glUniform4uiv, (u.to, 1, uv));
      continue;
    }
    switch (u.type) {
      case GL_FLOAT: CALL(glUniform1fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC2: CALL(glUniform2fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC3: CALL(glUniform3fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC4: CALL(glUniform4fv, (u.to, 1, f)); break;
      case GL_FLOAT_MAT2: CALL(glUniformMatrix2fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT3: CALL(glUniformMatrix3fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT4: CALL(glUniformMatrix4fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT2x3: CALL(glUniformMatrix2x3fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT3x2: CALL(glUniformMatrix3x2fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT2x4: CALL(glUniformMatrix2x4fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT4x2: CALL(glUniformMatrix4x2fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT3x4: CALL(glUniformMatrix3x4fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT4x3: CALL(glUniformMatrix4x3fv, (u.to, 1, GL_FALSE, f)); break;
      default: break;
    }
  }
}

uint64_t contentHash(const ContextState& cs, const Shadow& sh, uint32_t lo, uint32_t n, Instances in, bool& client) {
  if (t_sources.size() != sh.attributes.size()) return 0;  // readState first
  const uint32_t instances = in.count;
  client = false;
  // The byte range each buffer is read over (the union of its attributes').
  std::map<GLint, std::pair<uint64_t, uint64_t>> ranges;
  uint64_t h = 0x436f6e74656e74ull;
  for (size_t i = 0; i < sh.attributes.size(); ++i) {
    const GLuint loc = sh.attributes[i];
    const AttribSource& a = t_sources[i];
    if (!a.enabled) continue;
    const uint64_t first = a.divisor ? in.base : lo;
    const uint64_t count = a.divisor ? (uint64_t(std::max(instances, 1u)) - 1) / uint64_t(a.divisor) + 1 : n;
    const uint64_t begin = a.pointer + first * uint64_t(a.stride);
    const uint64_t end = begin + (count - 1) * uint64_t(a.stride) + a.element;
    if (!a.buffer) {
      // Client memory: the program's own, valid for the draw just made.
      client = true;
      h = scene::hashBulk(reinterpret_cast<const void*>(uintptr_t(begin)), size_t(end - begin), h ^ loc);
      continue;
    }
    auto [it, fresh] = ranges.try_emplace(a.buffer, begin, end);
    if (!fresh) it->second = {std::min(it->second.first, begin), std::max(it->second.second, end)};
  }
  std::vector<uint8_t>& data = scratch().bytes;
  for (const auto& [buffer, range] : ranges) {
    data.resize(size_t(range.second - range.first));
    if (!readBuffer(cs, GLuint(buffer), GLint64(range.first), data.size(), data.data())) return scene::mix64(h + 1);
    h = scene::hashBulk(data.data(), data.size(), h ^ uint64_t(buffer));
  }
  return h;
}

bool readBuffer(const ContextState& cs, GLuint buffer, GLint64 offset, size_t size, void* out) {
  GLint before = 0, mapped = 0;
  GLint64 buffer_size = 0;
  CALL(glGetIntegerv, (GL_COPY_READ_BUFFER_BINDING, &before));
  CALL(glBindBuffer, (GL_COPY_READ_BUFFER, buffer));
  CALL(glGetBufferParameteri64v, (GL_COPY_READ_BUFFER, GL_BUFFER_SIZE, &buffer_size));
  CALL(glGetBufferParameteriv, (GL_COPY_READ_BUFFER, GL_BUFFER_MAPPED, &mapped));
  bool ok = !mapped && offset >= 0 && uint64_t(offset) + size <= uint64_t(buffer_size);
  if (ok && !cs.es) {
    CALL(glGetBufferSubData, (GL_COPY_READ_BUFFER, GLintptr(offset), GLsizeiptr(size), out));
  } else if (ok) {
    auto map = REAL(glMapBufferRange);
    const void* p = map ? map(GL_COPY_READ_BUFFER, GLintptr(offset), GLsizeiptr(size), GL_MAP_READ_BIT) : nullptr;
    if (p) std::memcpy(out, p, size);
    if (p) CALL(glUnmapBuffer, (GL_COPY_READ_BUFFER));
    ok = p != nullptr;
  }
  CALL(glBindBuffer, (GL_COPY_READ_BUFFER, GLuint(before)));
  return ok;
}

}  // namespace restyle::intercept::glsl
