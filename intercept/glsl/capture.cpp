#include "intercept/glsl/capture.h"

#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "intercept/glsl/camera.h"
#include "intercept/hooks.h"
#include "intercept/log.h"
#include "intercept/mirror.h"

namespace restyle::intercept::glsl {

namespace {

#define REAL(name) RESTYLE_REAL(name)
#define CALL(name, args) RESTYLE_CALL_REAL(name, args)

constexpr uint32_t kMaxVertices = 1u << 22;  // per captured draw
constexpr int kMaxArrayElements = 256;       // per uniform array copied

enum class Kind : uint8_t { Float, Int, Uint };

// One uniform (one element of an array) of the program, and where the
// shadow has it.
struct Uniform {
  GLint from = -1, to = -1;  // locations in the program and in the shadow
  GLenum type = 0;
  Kind kind = Kind::Float;
  uint8_t components = 1;
};

// A mat4 member of one of the program's uniform blocks (camera candidates).
struct BlockMat4 {
  GLuint block = 0;  // the block's index in the program
  GLint offset = 0, matrix_stride = 16;
  bool row_major = false;
};

struct Shadow {
  GLuint program = 0;   // 0: none (why says)
  std::string why;
  uint8_t colour = 0;   // components of the colour output captured after gl_Position (0, 3 or 4)
  std::atomic<bool> logged{false};  // the line saying why it has no shadow
  std::vector<Uniform> uniforms;
  std::vector<std::pair<GLuint, GLuint>> blocks;  // (index in the program, index in the shadow)
  std::vector<BlockMat4> block_mat4s;
};

struct ContextState {
  bool known = false, ok = false, es = false;
  int major = 0, minor = 0;
  GLuint feedback = 0, buffer = 0;
  size_t capacity = 0;  // bytes
};

struct Global {
  std::mutex mutex;
  // By share group (program objects are shared), then program name.
  // Held by shared_ptr: a capture on one thread keeps the shadow it draws
  // while another thread of the share group links or deletes the program.
  std::unordered_map<const ShareGroup*, std::unordered_map<GLuint, std::shared_ptr<Shadow>>> shadows;
  std::unordered_map<const Context*, ContextState> contexts;
};

Global& global() {
  static Global* g = new Global;  // never destroyed: hooks may run during exit
  return *g;
}

// Scratch arrays of the capturing thread.
struct Scratch {
  std::vector<float> clip, vertices;
  std::vector<uint32_t> elements, instanced;
  std::vector<uint8_t> bytes;
  std::vector<Mat4> mat4s;
};
thread_local Scratch t_scratch;

bool typeInfo(GLenum type, Kind& kind, uint8_t& components) {
  switch (type) {
    case GL_FLOAT: kind = Kind::Float; components = 1; return true;
    case GL_FLOAT_VEC2: kind = Kind::Float; components = 2; return true;
    case GL_FLOAT_VEC3: kind = Kind::Float; components = 3; return true;
    case GL_FLOAT_VEC4: kind = Kind::Float; components = 4; return true;
    case GL_FLOAT_MAT2: kind = Kind::Float; components = 4; return true;
    case GL_FLOAT_MAT3: kind = Kind::Float; components = 9; return true;
    case GL_FLOAT_MAT4: kind = Kind::Float; components = 16; return true;
    case GL_FLOAT_MAT2x3: case GL_FLOAT_MAT3x2: kind = Kind::Float; components = 6; return true;
    case GL_FLOAT_MAT2x4: case GL_FLOAT_MAT4x2: kind = Kind::Float; components = 8; return true;
    case GL_FLOAT_MAT3x4: case GL_FLOAT_MAT4x3: kind = Kind::Float; components = 12; return true;
    case GL_INT: case GL_BOOL: kind = Kind::Int; components = 1; return true;
    case GL_INT_VEC2: case GL_BOOL_VEC2: kind = Kind::Int; components = 2; return true;
    case GL_INT_VEC3: case GL_BOOL_VEC3: kind = Kind::Int; components = 3; return true;
    case GL_INT_VEC4: case GL_BOOL_VEC4: kind = Kind::Int; components = 4; return true;
    case GL_UNSIGNED_INT: kind = Kind::Uint; components = 1; return true;
    case GL_UNSIGNED_INT_VEC2: kind = Kind::Uint; components = 2; return true;
    case GL_UNSIGNED_INT_VEC3: kind = Kind::Uint; components = 3; return true;
    case GL_UNSIGNED_INT_VEC4: kind = Kind::Uint; components = 4; return true;
    default: break;
  }
  // Samplers and images: an int (the unit). Doubles are not copied.
  kind = Kind::Int;
  components = 1;
  return type != GL_DOUBLE && !(type >= GL_DOUBLE_VEC2 && type <= GL_DOUBLE_VEC4) &&
         !(type >= GL_DOUBLE_MAT2 && type <= GL_DOUBLE_MAT4x3);
}

// The version of the current context, once per context.
ContextState& contextState(Context* c) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  ContextState& s = g.contexts[c];  // nodes are stable
  if (!s.known) {
    s.known = true;
    auto get = REAL(glGetString);
    const char* v = get ? reinterpret_cast<const char*>(get(GL_VERSION)) : nullptr;
    if (v && !std::strncmp(v, "OpenGL ES ", 10)) {
      s.es = true;
      v += 10;
    }
    s.major = v ? std::atoi(v) : 0;
    const char* dot = v ? std::strchr(v, '.') : nullptr;
    s.minor = dot ? std::atoi(dot + 1) : 0;
    // Transform feedback objects: GL 4.0 (ARB_transform_feedback2), OpenGL ES 3.0.
    s.ok = s.es ? s.major >= 3 : s.major >= 4;
  }
  return s;
}

// The shadow's uniforms and blocks, matched by name to the program's.
void matchUniforms(GLuint program, Shadow& sh) {
  GLint count = 0, longest = 0;
  CALL(glGetProgramiv, (program, GL_ACTIVE_UNIFORMS, &count));
  CALL(glGetProgramiv, (program, GL_ACTIVE_UNIFORM_MAX_LENGTH, &longest));
  std::vector<char> name(size_t(std::max(longest, 1)) + 16);
  for (GLint i = 0; i < count; ++i) {
    GLint size = 0;
    GLenum type = 0;
    GLsizei len = 0;
    CALL(glGetActiveUniform, (program, GLuint(i), GLsizei(name.size() - 16), &len, &size, &type, name.data()));
    std::string base(name.data(), size_t(len));
    Uniform u;
    u.type = type;
    if (!typeInfo(type, u.kind, u.components)) {
      sh.why = "it has a double uniform (" + base + ")";
      sh.uniforms.clear();
      return;
    }
    GLint block = -1;
    const GLuint index = GLuint(i);
    CALL(glGetActiveUniformsiv, (program, 1, &index, GL_UNIFORM_BLOCK_INDEX, &block));
    if (block >= 0) {
      if (type == GL_FLOAT_MAT4 && size == 1) {
        BlockMat4 m;
        GLint row_major = 0;
        m.block = GLuint(block);
        CALL(glGetActiveUniformsiv, (program, 1, &index, GL_UNIFORM_OFFSET, &m.offset));
        CALL(glGetActiveUniformsiv, (program, 1, &index, GL_UNIFORM_MATRIX_STRIDE, &m.matrix_stride));
        CALL(glGetActiveUniformsiv, (program, 1, &index, GL_UNIFORM_IS_ROW_MAJOR, &row_major));
        m.row_major = row_major != 0;
        if (m.offset >= 0 && m.matrix_stride >= 16) sh.block_mat4s.push_back(m);
      }
      continue;  // block members live in buffers the shadow reads as the program does
    }
    const bool array = base.size() > 3 && base.compare(base.size() - 3, 3, "[0]") == 0;
    if (array) base.resize(base.size() - 3);
    for (GLint k = 0; k < std::min(size, GLint(kMaxArrayElements)); ++k) {
      const std::string n = array ? base + "[" + std::to_string(k) + "]" : base;
      u.from = REAL(glGetUniformLocation)(program, n.c_str());
      u.to = REAL(glGetUniformLocation)(sh.program, n.c_str());
      if (u.from >= 0 && u.to >= 0) sh.uniforms.push_back(u);  // in a block (-1), or not in the vertex stage
    }
  }
  GLint blocks = 0;
  CALL(glGetProgramiv, (program, GL_ACTIVE_UNIFORM_BLOCKS, &blocks));
  for (GLint i = 0; i < blocks; ++i) {
    GLsizei len = 0;
    CALL(glGetActiveUniformBlockName, (program, GLuint(i), GLsizei(name.size() - 16), &len, name.data()));
    const GLuint to = REAL(glGetUniformBlockIndex)(sh.program, name.data());
    if (to != GL_INVALID_INDEX) sh.blocks.emplace_back(GLuint(i), to);
  }
}

// The vertex stage's colour output: a vec3 or vec4 output ("varying" or
// "out") named like a colour ("color", "colour", "v_Color", ...), found in
// the vertex shaders' source (the linked shadow has dropped the outputs
// nothing reads); "" when there is none.
std::string colourOutput(const std::vector<GLuint>& vertex_shaders, uint8_t& components) {
  for (GLuint shader : vertex_shaders) {
    GLint length = 0;
    CALL(glGetShaderiv, (shader, GL_SHADER_SOURCE_LENGTH, &length));
    if (length <= 0 || length > (1 << 20)) continue;
    std::string src(size_t(length), '\0');
    CALL(glGetShaderSource, (shader, length, nullptr, src.data()));
    src.resize(std::strlen(src.c_str()));
    // Declarations, a word at a time: [varying|out] [precision] vec3|vec4 NAME ;
    std::vector<std::string> words;
    std::string word;
    for (char ch : src + " ") {
      if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_') {
        word += ch;
        continue;
      }
      if (!word.empty()) words.push_back(word);
      word.clear();
      if (ch == ';' || ch == '{' || ch == '}' || ch == '(' || ch == ')' || ch == '=' || ch == ',') words.push_back(std::string(1, ch));
    }
    for (size_t i = 0; i + 3 < words.size(); ++i) {
      if (words[i] != "varying" && words[i] != "out") continue;
      size_t t = i + 1;
      if (words[t] == "highp" || words[t] == "mediump" || words[t] == "lowp") ++t;
      if (t + 2 >= words.size() || (words[t] != "vec3" && words[t] != "vec4") || words[t + 2] != ";") continue;
      std::string lower = words[t + 1];
      for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      if (lower.find("color") == std::string::npos && lower.find("colour") == std::string::npos) continue;
      components = words[t] == "vec3" ? 3 : 4;
      return words[t + 1];
    }
  }
  return "";
}

// The program's attribute locations, bound by name in the shadow before it links.
void copyAttributeLocations(GLuint program, GLuint shadow) {
  GLint count = 0, longest = 0;
  CALL(glGetProgramiv, (program, GL_ACTIVE_ATTRIBUTES, &count));
  CALL(glGetProgramiv, (program, GL_ACTIVE_ATTRIBUTE_MAX_LENGTH, &longest));
  std::vector<char> name(size_t(std::max(longest, 1)) + 1);
  for (GLint i = 0; i < count; ++i) {
    GLint size = 0;
    GLenum type = 0;
    CALL(glGetActiveAttrib, (program, GLuint(i), GLsizei(name.size()), nullptr, &size, &type, name.data()));
    if (!std::strncmp(name.data(), "gl_", 3)) continue;
    const GLint loc = REAL(glGetAttribLocation)(program, name.data());
    if (loc >= 0) CALL(glBindAttribLocation, (shadow, GLuint(loc), name.data()));
  }
}

// Links the shadow with the transform-feedback varyings given; "" or why not.
std::string linkShadow(GLuint shadow, const std::vector<const char*>& varyings) {
  CALL(glTransformFeedbackVaryings, (shadow, GLsizei(varyings.size()), varyings.data(), GL_INTERLEAVED_ATTRIBS));
  CALL(glLinkProgram, (shadow));
  GLint ok = 0;
  CALL(glGetProgramiv, (shadow, GL_LINK_STATUS, &ok));
  if (ok) return "";
  char info[512] = {0};
  CALL(glGetProgramInfoLog, (shadow, GLsizei(sizeof info), nullptr, info));
  for (char& ch : info)
    if (ch == '\n') ch = ' ';
  return std::string("its copy does not link: ") + info;
}

// Links the shadow of a program that linked: its vertex shader objects, its
// attribute locations, gl_Position captured, and its colour output where it
// has one. GLES needs a fragment shader.
void buildShadow(GLuint program, bool es, Shadow& sh) {
  GLint attached = 0;
  CALL(glGetProgramiv, (program, GL_ATTACHED_SHADERS, &attached));
  std::vector<GLuint> shaders(size_t(std::max(attached, 0)));
  GLsizei n = 0;
  if (attached > 0) CALL(glGetAttachedShaders, (program, attached, &n, shaders.data()));
  if (n <= 0) {
    sh.why = "it has no shader objects attached (a program binary or glCreateShaderProgramv)";
    return;
  }
  auto create = REAL(glCreateProgram);
  sh.program = create ? create() : 0;
  if (!sh.program) {
    sh.why = "glCreateProgram failed";
    return;
  }
  bool vertex = false;
  std::vector<GLuint> ours, vertex_shaders;
  for (GLsizei i = 0; i < n; ++i) {
    GLint type = 0;
    CALL(glGetShaderiv, (shaders[size_t(i)], GL_SHADER_TYPE, &type));
    if (type == GL_GEOMETRY_SHADER || type == GL_TESS_CONTROL_SHADER || type == GL_TESS_EVALUATION_SHADER) {
      sh.why = "it has a geometry or tessellation stage";
    } else if (type == GL_VERTEX_SHADER || (es && type == GL_FRAGMENT_SHADER)) {
      vertex = vertex || type == GL_VERTEX_SHADER;
      CALL(glAttachShader, (sh.program, shaders[size_t(i)]));
      ours.push_back(shaders[size_t(i)]);
      if (type == GL_VERTEX_SHADER) vertex_shaders.push_back(shaders[size_t(i)]);
    }
  }
  if (!vertex && sh.why.empty()) sh.why = "it has no vertex shader";
  if (sh.why.empty()) {
    copyAttributeLocations(program, sh.program);
    uint8_t components = 0;
    const std::string colour = colourOutput(vertex_shaders, components);
    if (!colour.empty() && linkShadow(sh.program, {"gl_Position", colour.c_str()}).empty()) sh.colour = components;
    else sh.why = linkShadow(sh.program, {"gl_Position"});
  }
  for (GLuint shader : ours) CALL(glDetachShader, (sh.program, shader));
  if (sh.why.empty()) matchUniforms(program, sh);
  if (!sh.why.empty()) {
    CALL(glDeleteProgram, (sh.program));
    sh.program = 0;
  }
}

std::shared_ptr<Shadow> shadowOf(Context* c, GLuint program) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  auto sg = g.shadows.find(c->share().get());
  if (sg == g.shadows.end()) return nullptr;
  auto it = sg->second.find(program);
  return it == sg->second.end() ? nullptr : it->second;
}

// Copies the program's current uniform values to the bound shadow; the
// mat4 values are kept (camera candidates).
void copyUniforms(GLuint program, const Shadow& sh, std::vector<Mat4>& mat4s) {
  float f[16];
  GLint iv[4];
  GLuint uv[4];
  for (const Uniform& u : sh.uniforms) {
    if (u.kind == Kind::Int) {
      CALL(glGetUniformiv, (program, u.from, iv));
      if (u.components == 1) CALL(glUniform1iv, (u.to, 1, iv));
      else if (u.components == 2) CALL(glUniform2iv, (u.to, 1, iv));
      else if (u.components == 3) CALL(glUniform3iv, (u.to, 1, iv));
      else CALL(glUniform4iv, (u.to, 1, iv));
      continue;
    }
    if (u.kind == Kind::Uint) {
      CALL(glGetUniformuiv, (program, u.from, uv));
      if (u.components == 1) CALL(glUniform1uiv, (u.to, 1, uv));
      else if (u.components == 2) CALL(glUniform2uiv, (u.to, 1, uv));
      else if (u.components == 3) CALL(glUniform3uiv, (u.to, 1, uv));
      else CALL(glUniform4uiv, (u.to, 1, uv));
      continue;
    }
    CALL(glGetUniformfv, (program, u.from, f));
    switch (u.type) {
      case GL_FLOAT: CALL(glUniform1fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC2: CALL(glUniform2fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC3: CALL(glUniform3fv, (u.to, 1, f)); break;
      case GL_FLOAT_VEC4: CALL(glUniform4fv, (u.to, 1, f)); break;
      case GL_FLOAT_MAT2: CALL(glUniformMatrix2fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT3: CALL(glUniformMatrix3fv, (u.to, 1, GL_FALSE, f)); break;
      case GL_FLOAT_MAT4: {
        CALL(glUniformMatrix4fv, (u.to, 1, GL_FALSE, f));
        Mat4 m;
        std::memcpy(m.data(), f, sizeof m);
        mat4s.push_back(m);
        break;
      }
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

// Reads size bytes at offset of a buffer object through the copy-read
// binding (put back after); false when the buffer is mapped or too small.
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

// The mat4 members of the program's uniform blocks, as the buffers bound
// to their binding points hold them now.
void blockMatrices(const ContextState& cs, GLuint program, const Shadow& sh, std::vector<Mat4>& mat4s) {
  for (const BlockMat4& b : sh.block_mat4s) {
    GLint binding = 0, buffer = 0;
    GLint64 start = 0;
    CALL(glGetActiveUniformBlockiv, (program, b.block, GL_UNIFORM_BLOCK_BINDING, &binding));
    CALL(glGetIntegeri_v, (GL_UNIFORM_BUFFER_BINDING, GLuint(binding), &buffer));
    CALL(glGetInteger64i_v, (GL_UNIFORM_BUFFER_START, GLuint(binding), &start));
    if (!buffer) continue;
    float cols[4][4];
    bool ok = true;
    for (int c = 0; c < 4 && ok; ++c)
      ok = readBuffer(cs, GLuint(buffer), start + b.offset + GLint64(c) * b.matrix_stride, sizeof cols[c], cols[c]);
    if (!ok) continue;
    Mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[size_t(c * 4 + r)] = b.row_major ? cols[r][c] : cols[c][r];
    mat4s.push_back(m);
  }
}

// The field of view assumed where the projection is not found (RESTYLE_FOV, degrees).
float assumedFov() {
  static const float fov = [] {
    const char* v = std::getenv("RESTYLE_FOV");
    const float f = v ? std::strtof(v, nullptr) : 0.0f;
    return f > 1.0f && f < 179.0f ? f : 60.0f;
  }();
  return fov;
}

// The shadow to draw now, if the draw may be captured; logs once per
// program why not.
std::shared_ptr<Shadow> usableShadow(Context* c, ContextState& cs) {
  scene::NotCaptured why;
  if (!cs.ok || c->inBegin() || c->compiling() || !c->stageReason(why) || why != scene::NotCaptured::ShaderProgram)
    return nullptr;
  const GLuint program = c->vertexStage().program;
  std::shared_ptr<Shadow> sh = shadowOf(c, program);
  if (!sh) return nullptr;  // linked before the layer recorded
  if (!sh->program) {
    if (!sh->logged.exchange(true)) log("program %u is drawn but not captured: %s", program, sh->why.c_str());
    return nullptr;
  }
  GLint deleted = 0;
  CALL(glGetProgramiv, (program, GL_DELETE_STATUS, &deleted));
  if (deleted) return nullptr;  // binding the shadow would delete it
  GLint query = 0;
  if (!cs.es) {
    CALL(glGetQueryiv, (GL_PRIMITIVES_GENERATED, GL_CURRENT_QUERY, &query));
    if (query) return nullptr;
  }
  CALL(glGetQueryiv, (GL_TRANSFORM_FEEDBACK_PRIMITIVES_WRITTEN, GL_CURRENT_QUERY, &query));
  return query ? nullptr : sh;
}

// Draws vertices lo .. lo + n - 1 (instances times) through the shadow into
// the layer's buffer and reads their clip positions into clip; every piece
// of state touched is put back.
bool drawShadow(Context* c, ContextState& cs, const Shadow& sh, uint32_t lo, uint32_t n, uint32_t instances,
                std::vector<float>& clip, std::vector<Mat4>& mat4s) {
  const GLuint program = c->vertexStage().program;
  const size_t bytes = size_t(n) * instances * (4 + sh.colour) * sizeof(float);
  if (!cs.feedback) CALL(glGenTransformFeedbacks, (1, &cs.feedback));
  if (!cs.buffer) CALL(glGenBuffers, (1, &cs.buffer));
  GLint bound = 0, generic = 0;
  GLboolean active = GL_FALSE, paused = GL_FALSE;
  CALL(glGetIntegerv, (GL_TRANSFORM_FEEDBACK_BINDING, &bound));
  CALL(glGetIntegerv, (GL_TRANSFORM_FEEDBACK_BUFFER_BINDING, &generic));
  CALL(glGetBooleanv, (GL_TRANSFORM_FEEDBACK_ACTIVE, &active));
  CALL(glGetBooleanv, (GL_TRANSFORM_FEEDBACK_PAUSED, &paused));
  auto is_enabled = REAL(glIsEnabled);
  const bool discard = is_enabled && is_enabled(GL_RASTERIZER_DISCARD);
  const bool pause = active && !paused;
  if (pause) CALL(glPauseTransformFeedback, ());
  CALL(glBindTransformFeedback, (GL_TRANSFORM_FEEDBACK, cs.feedback));
  CALL(glBindBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER, cs.buffer));
  if (cs.capacity < bytes) {
    cs.capacity = std::max(bytes, cs.capacity * 2);
    CALL(glBufferData, (GL_TRANSFORM_FEEDBACK_BUFFER, GLsizeiptr(cs.capacity), nullptr, GL_STREAM_READ));
  }
  CALL(glBindBufferBase, (GL_TRANSFORM_FEEDBACK_BUFFER, 0, cs.buffer));
  CALL(glUseProgram, (sh.program));
  mat4s.clear();
  copyUniforms(program, sh, mat4s);
  blockMatrices(cs, program, sh, mat4s);
  for (const auto& [from, to] : sh.blocks) {
    GLint binding = 0;
    CALL(glGetActiveUniformBlockiv, (program, from, GL_UNIFORM_BLOCK_BINDING, &binding));
    CALL(glUniformBlockBinding, (sh.program, to, GLuint(binding)));
  }
  if (!discard) CALL(glEnable, (GL_RASTERIZER_DISCARD));
  CALL(glBeginTransformFeedback, (GL_POINTS));
  if (instances > 1) CALL(glDrawArraysInstanced, (GL_POINTS, GLint(lo), GLsizei(n), GLsizei(instances)));
  else CALL(glDrawArrays, (GL_POINTS, GLint(lo), GLsizei(n)));
  CALL(glEndTransformFeedback, ());
  clip.resize(bytes / 4);
  bool ok = true;
  if (!cs.es) {
    CALL(glGetBufferSubData, (GL_TRANSFORM_FEEDBACK_BUFFER, 0, GLsizeiptr(bytes), clip.data()));
  } else if (auto map = REAL(glMapBufferRange)) {
    const void* p = map(GL_TRANSFORM_FEEDBACK_BUFFER, 0, GLsizeiptr(bytes), GL_MAP_READ_BIT);
    if (p) std::memcpy(clip.data(), p, bytes);
    ok = p != nullptr;
    CALL(glUnmapBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER));
  }
  if (!discard) CALL(glDisable, (GL_RASTERIZER_DISCARD));
  CALL(glUseProgram, (program));
  CALL(glBindTransformFeedback, (GL_TRANSFORM_FEEDBACK, GLuint(bound)));
  if (pause) CALL(glResumeTransformFeedback, ());
  CALL(glBindBuffer, (GL_TRANSFORM_FEEDBACK_BUFFER, GLuint(generic)));
  return ok;
}

// Captures the draw of elements (vertex numbers lo .. hi; UINT32_MAX
// splits runs) through sh and records it.
bool capture(Context* c, ContextState& cs, const Shadow& sh, uint32_t mode, const std::vector<uint32_t>& elements,
             uint32_t lo, uint32_t hi, uint32_t instances) {
  if (elements.empty() || hi < lo || instances == 0) return false;
  const uint64_t n = uint64_t(hi) - lo + 1;
  if (n * instances > kMaxVertices) return false;
  Scratch& s = t_scratch;
  if (!drawShadow(c, cs, sh, lo, uint32_t(n), instances, s.clip, s.mat4s)) return false;
  GLint vp[4] = {0, 0, 1, 1};
  CALL(glGetIntegerv, (GL_VIEWPORT, vp));
  const uint32_t total = uint32_t(n * instances);
  const uint32_t stride = 4 + sh.colour;
  const float aspect = vp[3] > 0 ? float(vp[2]) / float(vp[3]) : 1.0f;
  const Camera cam = findCamera(s.mat4s, s.clip.data(), total, stride, aspect, assumedFov());
  if (!toEye(cam.projection, s.clip.data(), total, stride)) return false;
  // The batch's vertices: the position, and the colour (RGBA) where captured.
  uint32_t attribs = 0;
  const float* vertices = s.clip.data();
  if (sh.colour) {
    attribs = scene::kAttribColor;
    s.vertices.resize(size_t(total) * 8);
    for (uint32_t i = 0; i < total; ++i) {
      const float* in = &s.clip[size_t(i) * stride];
      float* out = &s.vertices[size_t(i) * 8];
      std::memcpy(out, in, 4 * sizeof(float) + sh.colour * sizeof(float));
      if (sh.colour == 3) out[7] = 1;
    }
    vertices = s.vertices.data();
  }
  constexpr uint32_t kRestart = UINT32_MAX;
  const std::vector<uint32_t>* all = &elements;
  if (instances > 1) {
    // Instance k's vertices follow instance k - 1's in the buffer.
    s.instanced.clear();
    for (uint32_t k = 0; k < instances; ++k)
      for (uint32_t e : elements) s.instanced.push_back(e == kRestart ? e : e + uint32_t(k * n));
    all = &s.instanced;
  }
  c->drawCaptured(mode, all->data(), uint32_t(all->size()), lo, vertices, total, attribs, cam.projection, cam.way, true,
                  kRestart);
  return true;
}

size_t indexSize(GLenum type) {
  return type == GL_UNSIGNED_BYTE ? 1 : type == GL_UNSIGNED_SHORT ? 2 : type == GL_UNSIGNED_INT ? 4 : 0;
}

// The draw's indices, from the element buffer bound (the vertex array
// object's) or client memory; restart indices become UINT32_MAX, the others
// get base added. lo and hi: their range.
bool readElements(ContextState& cs, GLsizei count, GLenum type, const void* indices, GLint base,
                  std::vector<uint32_t>& out, uint32_t& lo, uint32_t& hi) {
  const size_t size = indexSize(type);
  if (!size || count <= 0) return false;
  const size_t len = size * size_t(count);
  std::vector<uint8_t>& bytes = t_scratch.bytes;
  bytes.resize(len);
  GLint ebo = 0;
  CALL(glGetIntegerv, (GL_ELEMENT_ARRAY_BUFFER_BINDING, &ebo));
  if (ebo) {
    GLint64 buffer_size = 0;
    GLint mapped = 0;
    CALL(glGetBufferParameteri64v, (GL_ELEMENT_ARRAY_BUFFER, GL_BUFFER_SIZE, &buffer_size));
    CALL(glGetBufferParameteriv, (GL_ELEMENT_ARRAY_BUFFER, GL_BUFFER_MAPPED, &mapped));
    const uintptr_t offset = reinterpret_cast<uintptr_t>(indices);
    if (mapped || offset % size || offset + len > uint64_t(buffer_size)) return false;
    if (!cs.es) {
      CALL(glGetBufferSubData, (GL_ELEMENT_ARRAY_BUFFER, GLintptr(offset), GLsizeiptr(len), bytes.data()));
    } else {
      auto map = REAL(glMapBufferRange);
      const void* p = map ? map(GL_ELEMENT_ARRAY_BUFFER, GLintptr(offset), GLsizeiptr(len), GL_MAP_READ_BIT) : nullptr;
      if (!p) return false;
      std::memcpy(bytes.data(), p, len);
      CALL(glUnmapBuffer, (GL_ELEMENT_ARRAY_BUFFER));
    }
  } else {
    if (!indices) return false;
    std::memcpy(bytes.data(), indices, len);
  }
  auto is_enabled = REAL(glIsEnabled);
  bool restart = false;
  uint32_t restart_index = 0;
  const bool fixed_index = cs.es ? cs.major >= 3 : (cs.major > 4 || (cs.major == 4 && cs.minor >= 3));
  if (fixed_index && is_enabled && is_enabled(GL_PRIMITIVE_RESTART_FIXED_INDEX)) {
    restart = true;
    restart_index = size == 1 ? 0xffu : size == 2 ? 0xffffu : 0xffffffffu;
  } else if (!cs.es && is_enabled && is_enabled(GL_PRIMITIVE_RESTART)) {
    GLint v = 0;
    CALL(glGetIntegerv, (GL_PRIMITIVE_RESTART_INDEX, &v));
    restart = true;
    restart_index = uint32_t(v);
  }
  out.resize(size_t(count));
  lo = UINT32_MAX;
  hi = 0;
  for (GLsizei i = 0; i < count; ++i) {
    uint32_t v = 0;
    if (size == 1) v = bytes[size_t(i)];
    else if (size == 2) { uint16_t h; std::memcpy(&h, &bytes[size_t(i) * 2], 2); v = h; }
    else std::memcpy(&v, &bytes[size_t(i) * 4], 4);
    if (restart && v == restart_index) {
      out[size_t(i)] = UINT32_MAX;
      continue;
    }
    const int64_t e = int64_t(v) + base;
    if (e < 0 || e >= int64_t(UINT32_MAX)) return false;
    out[size_t(i)] = uint32_t(e);
    lo = std::min(lo, uint32_t(e));
    hi = std::max(hi, uint32_t(e));
  }
  return lo <= hi;
}

// The program's shadow from now on; the one before goes (its GL program
// is deleted: GL keeps it while a capture on another thread has it bound).
void replaceShadow(Context* c, GLuint program, std::shared_ptr<Shadow> fresh) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  std::shared_ptr<Shadow>& sh = g.shadows[c->share().get()][program];
  if (sh && sh->program) CALL(glDeleteProgram, (sh->program));
  sh = std::move(fresh);
}

}  // namespace

bool capturable(Context* c) {
  ContextState& cs = contextState(c);
  return usableShadow(c, cs) != nullptr;
}

bool captureArrays(Context* c, uint32_t mode, int32_t first, int32_t count, uint32_t instances) {
  ContextState& cs = contextState(c);
  const std::shared_ptr<Shadow> sh = first >= 0 && count > 0 ? usableShadow(c, cs) : nullptr;
  if (!sh) return false;
  std::vector<uint32_t>& e = t_scratch.elements;
  e.resize(size_t(count));
  for (int32_t i = 0; i < count; ++i) e[size_t(i)] = uint32_t(first) + uint32_t(i);
  return capture(c, cs, *sh, mode, e, uint32_t(first), uint32_t(first) + uint32_t(count) - 1, instances);
}

bool captureElements(Context* c, uint32_t mode, int32_t count, uint32_t type, const void* indices, int32_t base,
                     uint32_t instances) {
  ContextState& cs = contextState(c);
  const std::shared_ptr<Shadow> sh = usableShadow(c, cs);
  uint32_t lo = 0, hi = 0;
  if (!sh || !readElements(cs, count, type, indices, base, t_scratch.elements, lo, hi)) return false;
  return capture(c, cs, *sh, mode, t_scratch.elements, lo, hi, instances);
}

void programLinked(Context* c, uint32_t program) {
  if (c->inBegin() || !contextState(c).ok) return;
  GLint linked = 0;
  CALL(glGetProgramiv, (program, GL_LINK_STATUS, &linked));
  auto fresh = std::make_shared<Shadow>();
  if (linked) buildShadow(program, contextState(c).es, *fresh);
  else fresh->why = "it did not link";
  replaceShadow(c, program, std::move(fresh));
}

void programDeleted(Context* c, uint32_t program) {
  Global& g = global();
  std::lock_guard lock(g.mutex);
  auto sg = g.shadows.find(c->share().get());
  if (sg == g.shadows.end()) return;
  auto it = sg->second.find(program);
  if (it == sg->second.end()) return;
  if (it->second->program) CALL(glDeleteProgram, (it->second->program));
  sg->second.erase(it);
}

void programFromBinary(Context* c, uint32_t program) {
  auto none = std::make_shared<Shadow>();
  none->why = "it came from glProgramBinary (its shader sources are not known)";
  replaceShadow(c, program, std::move(none));
}

}  // namespace restyle::intercept::glsl
