// A program's shadow (shadow.h): built at each link from the program's own
// vertex shader objects (and fragment shader on OpenGL ES), its attribute
// locations, gl_Position and its colour output as transform-feedback
// varyings, its uniforms and blocks matched by name.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <string>
#include <vector>

#include "intercept/glsl/shadow.h"
#include "scene/weld.h"

namespace restyle::intercept::glsl {

bool typeInfo(GLenum type, Kind& kind, uint8_t& components, bool& opaque) {
  opaque = false;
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
  opaque = true;
  return type != GL_DOUBLE && !(type >= GL_DOUBLE_VEC2 && type <= GL_DOUBLE_VEC4) &&
         !(type >= GL_DOUBLE_MAT2 && type <= GL_DOUBLE_MAT4x3);
}

namespace {

constexpr int kMaxArrayElements = 256;  // per uniform array copied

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
    bool opaque = false;
    if (!typeInfo(type, u.kind, u.components, opaque)) {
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
      if (u.from < 0 || u.to < 0) continue;  // in a block (-1), or not in the vertex stage
      sh.uniforms.push_back(u);
      if (opaque) sh.keepable = false;  // it may sample a texture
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

// The primitives the last stage (geometry or tessellation) puts out, as
// transform feedback records them, and how many vertices a geometry
// shader puts out per input primitive at most.
void readOutput(Shadow& sh) {
  sh.keepable = false;  // replayed every frame (kept draws are vertex-stage ones)
  if (sh.last == GL_GEOMETRY_SHADER) {
    GLint type = GL_TRIANGLE_STRIP, out = 1, invocations = 1;
    CALL(glGetProgramiv, (sh.program, GL_GEOMETRY_OUTPUT_TYPE, &type));
    CALL(glGetProgramiv, (sh.program, GL_GEOMETRY_VERTICES_OUT, &out));
    CALL(glGetProgramiv, (sh.program, GL_GEOMETRY_SHADER_INVOCATIONS, &invocations));
    sh.output = type == GL_POINTS ? GL_POINTS : type == GL_LINE_STRIP ? GL_LINES : GL_TRIANGLES;
    sh.expansion = uint32_t(std::max(out, 1) * std::max(invocations, 1));
    return;
  }
  GLint mode = GL_TRIANGLES, points = GL_FALSE;
  CALL(glGetProgramiv, (sh.program, GL_TESS_GEN_MODE, &mode));
  CALL(glGetProgramiv, (sh.program, GL_TESS_GEN_POINT_MODE, &points));
  sh.output = points ? GL_POINTS : mode == GL_ISOLINES ? GL_LINES : GL_TRIANGLES;
  sh.expansion = 64;  // a first guess: the capture grows its buffer to what was generated
}

// The generic attribute locations the shadow's vertex stage reads, and
// whether it reads anything inputs.cpp does not hash (storage blocks,
// atomic counters).
void readAttributes(const ContextState& cs, Shadow& sh) {
  GLint count = 0, longest = 0;
  CALL(glGetProgramiv, (sh.program, GL_ACTIVE_ATTRIBUTES, &count));
  CALL(glGetProgramiv, (sh.program, GL_ACTIVE_ATTRIBUTE_MAX_LENGTH, &longest));
  std::vector<char> name(size_t(std::max(longest, 1)) + 1);
  for (GLint i = 0; i < count; ++i) {
    GLint size = 0;
    GLenum type = 0;
    CALL(glGetActiveAttrib, (sh.program, GLuint(i), GLsizei(name.size()), nullptr, &size, &type, name.data()));
    if (!std::strncmp(name.data(), "gl_", 3)) continue;
    const GLint loc = REAL(glGetAttribLocation)(sh.program, name.data());
    if (loc < 0) continue;
    // Matrices take a location per column.
    const GLint columns = (type == GL_FLOAT_MAT4 || type == GL_FLOAT_MAT4x2 || type == GL_FLOAT_MAT4x3)   ? 4
                          : (type == GL_FLOAT_MAT3 || type == GL_FLOAT_MAT3x2 || type == GL_FLOAT_MAT3x4) ? 3
                          : (type == GL_FLOAT_MAT2 || type == GL_FLOAT_MAT2x3 || type == GL_FLOAT_MAT2x4) ? 2
                                                                                                           : 1;
    for (GLint k = 0; k < std::max(size, 1) * columns; ++k) sh.attributes.push_back(GLuint(loc + k));
  }
  // Asked only where GL has them (else the program would find our errors).
  GLint atomics = 0, storage = 0;
  if (cs.es ? cs.at_least(3, 1) : cs.at_least(4, 2))
    CALL(glGetProgramiv, (sh.program, GL_ACTIVE_ATOMIC_COUNTER_BUFFERS, &atomics));
  if (cs.es ? cs.at_least(3, 1) : cs.at_least(4, 3))
    CALL(glGetProgramInterfaceiv, (sh.program, GL_SHADER_STORAGE_BLOCK, GL_ACTIVE_RESOURCES, &storage));
  if (atomics > 0 || storage > 0) sh.keepable = false;
}

}  // namespace

// Links the shadow of a program that linked: its vertex shader objects, its
// attribute locations, gl_Position captured, and its colour output where it
// has one. GLES needs a fragment shader.
void buildShadow(GLuint program, const ContextState& cs, Shadow& sh) {
  GLint attached = 0;
  CALL(glGetProgramiv, (program, GL_ATTACHED_SHADERS, &attached));
  std::vector<GLuint> shaders(size_t(std::max(attached, 0)));
  GLsizei n = 0;
  if (attached > 0) CALL(glGetAttachedShaders, (program, attached, &n, shaders.data()));
  if (n <= 0) {
    sh.why = "it has no shader objects attached (a program binary or glCreateShaderProgramv)";
    return;
  }
  shaders.resize(size_t(n));
  linkShadowOf(program, cs, shaders, sh);
}

void buildShadowFromRecipe(GLuint program, const ContextState& cs, const Recipe& recipe, Shadow& sh) {
  std::vector<GLuint> shaders;
  for (const auto& [type, source] : recipe) {
    auto create = REAL(glCreateShader);
    const GLuint shader = create ? create(type) : 0;
    if (!shader) break;
    shaders.push_back(shader);
    const char* text = source.c_str();
    CALL(glShaderSource, (shader, 1, &text, nullptr));
    CALL(glCompileShader, (shader));
    GLint ok = 0;
    CALL(glGetShaderiv, (shader, GL_COMPILE_STATUS, &ok));
    if (!ok) sh.why = "its shaders, as linked before, do not compile again";
  }
  if (shaders.size() != recipe.size() && sh.why.empty()) sh.why = "glCreateShader failed";
  if (sh.why.empty()) linkShadowOf(program, cs, shaders, sh);
  for (GLuint shader : shaders) CALL(glDeleteShader, (shader));
}

// The shadow of program from its shader objects (attached to the shadow
// while it links, detached after); the sources of those used go into
// sh.recipe.
void linkShadowOf(GLuint program, const ContextState& cs, const std::vector<GLuint>& shaders, Shadow& sh) {
  static std::atomic<uint64_t> serials{0};
  sh.serial = scene::mix64(++serials);
  const bool es = cs.es;
  const GLsizei n = GLsizei(shaders.size());
  auto create = REAL(glCreateProgram);
  sh.program = create ? create() : 0;
  if (!sh.program) {
    sh.why = "glCreateProgram failed";
    return;
  }
  // Every stage before rasterization (and the fragment shader on GLES,
  // which needs one to link); the colour output is the last stage's.
  bool vertex = false;
  std::vector<GLuint> ours, stage_shaders[3];  // vertex, tessellation evaluation, geometry
  for (GLsizei i = 0; i < n; ++i) {
    GLint type = 0;
    CALL(glGetShaderiv, (shaders[size_t(i)], GL_SHADER_TYPE, &type));
    const bool later =
        type == GL_GEOMETRY_SHADER || type == GL_TESS_CONTROL_SHADER || type == GL_TESS_EVALUATION_SHADER;
    if (later && es) {
      sh.why = "it has a geometry or tessellation stage (not captured on OpenGL ES)";
      continue;
    }
    if (type != GL_VERTEX_SHADER && !later && !(es && type == GL_FRAGMENT_SHADER)) continue;
    vertex = vertex || type == GL_VERTEX_SHADER;
    CALL(glAttachShader, (sh.program, shaders[size_t(i)]));
    ours.push_back(shaders[size_t(i)]);
    if (type == GL_VERTEX_SHADER) stage_shaders[0].push_back(shaders[size_t(i)]);
    if (type == GL_TESS_EVALUATION_SHADER) stage_shaders[1].push_back(shaders[size_t(i)]);
    if (type == GL_GEOMETRY_SHADER) stage_shaders[2].push_back(shaders[size_t(i)]);
  }
  if (!vertex && sh.why.empty()) sh.why = "it has no vertex shader";
  sh.last = !stage_shaders[2].empty() ? GL_GEOMETRY_SHADER
            : !stage_shaders[1].empty() ? GL_TESS_EVALUATION_SHADER
                                        : GL_VERTEX_SHADER;
  if (sh.why.empty()) {
    copyAttributeLocations(program, sh.program);
    uint8_t components = 0;
    const auto& last = stage_shaders[sh.last == GL_GEOMETRY_SHADER ? 2 : sh.last == GL_TESS_EVALUATION_SHADER ? 1 : 0];
    const std::string colour = colourOutput(last, components);
    if (!colour.empty() && linkShadow(sh.program, {"gl_Position", colour.c_str()}).empty()) sh.colour = components;
    else sh.why = linkShadow(sh.program, {"gl_Position"});
  }
  if (sh.why.empty() && sh.last != GL_VERTEX_SHADER) readOutput(sh);
  for (GLuint shader : ours) {
    GLint type = 0, length = 0;
    CALL(glGetShaderiv, (shader, GL_SHADER_TYPE, &type));
    CALL(glGetShaderiv, (shader, GL_SHADER_SOURCE_LENGTH, &length));
    std::string source(size_t(std::max(length, 1)), '\0');
    if (length > 0) CALL(glGetShaderSource, (shader, length, nullptr, source.data()));
    source.resize(std::strlen(source.c_str()));
    sh.recipe.emplace_back(GLenum(type), std::move(source));
    CALL(glDetachShader, (sh.program, shader));
  }
  if (sh.why.empty()) matchUniforms(program, sh);
  if (sh.why.empty()) readAttributes(cs, sh);
  if (!sh.why.empty()) {
    CALL(glDeleteProgram, (sh.program));
    sh.program = 0;
  }
}

}  // namespace restyle::intercept::glsl
