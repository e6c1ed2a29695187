// The capture's own types (capture.h is the interface): a program's shadow
// (shadow.cpp builds it at link time), the per-context state of the
// capture, and what a draw's vertex stage reads (inputs.cpp reads and
// hashes it, so that a draw whose inputs did not change since the frame
// before is not captured again). Internal to intercept/glsl/.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "intercept/glsl/camera.h"
#include "intercept/hooks.h"
#include "scene/stream.h"

namespace restyle::intercept::glsl {

#define REAL(name) RESTYLE_REAL(name)
#define CALL(name, args) RESTYLE_CALL_REAL(name, args)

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

// The shader stages a shadow is linked from: (type, source) each.
using Recipe = std::vector<std::pair<GLenum, std::string>>;

struct Shadow {
  GLuint program = 0;   // 0: none (why says)
  uint64_t serial = 0;  // distinct for every shadow built
  std::string why;
  uint8_t colour = 0;   // components of the colour output captured after gl_Position (0, 3 or 4)
  std::atomic<bool> logged{false};  // the line saying why it has no shadow
  std::vector<Uniform> uniforms;
  std::vector<std::pair<GLuint, GLuint>> blocks;  // (index in the program, index in the shadow)
  std::vector<BlockMat4> block_mat4s;
  std::vector<GLuint> attributes;  // the generic attribute locations the vertex stage reads
  // Whether the vertex stage reads only what inputs.cpp hashes: no
  // samplers, images, storage blocks or atomic counters.
  bool keepable = true;
  // The last stage before rasterization. After a geometry or tessellation
  // stage the draw is replayed as the program made it, and the primitives
  // it puts out (output: GL_POINTS, GL_LINES or GL_TRIANGLES) captured, up
  // to `expansion` vertices per vertex drawn at first.
  GLenum last = GL_VERTEX_SHADER;
  GLenum output = GL_POINTS;
  uint32_t expansion = 1;
  Recipe recipe;  // its stages' sources, for programs loaded again from their binary
};

// A captured draw kept for the frames after (while it stays unchanged).
struct Kept {
  uint64_t state = 0;            // the hash of the draw's uniforms, blocks, attribute state, range and viewport
  uint64_t content = 0;          // the hash of its elements and vertex data, valid with content_valid
  bool content_valid = false;    // content was hashed when `vertices` were captured
  uint32_t id_version = 0;       // the content hash when the draw was first seen (its object's id)
  std::vector<float> vertices;   // as recorded (eye space), when kept
  uint32_t attribs = 0;
  bool client = false;           // some of its vertex data is in client memory
  Camera camera;
  uint64_t frame = 0;            // the last frame it was drawn in
};

// A draw captured during the frame, read back at its end (capture.cpp).
struct Pending {
  uint32_t batch = 0, vertices = 0;  // its batch in the frame's Stream, and its vertex count
  size_t offset = 0;                 // bytes into the layer's buffer
  uint8_t colour = 0;                // colour components after each position
  float aspect = 1;                  // of the viewport, for a fitted projection
  std::vector<Mat4> mat4s;           // the program's mat4 values (camera candidates)
  uint64_t identity = 0;             // the draw's (its Kept entry)
  bool keep = false;                 // its vertices are kept for the frames after
};

// The instances of a draw: how many, from which.
struct Instances {
  uint32_t count = 1, base = 0;
};

struct ContextState {
  bool known = false, ok = false, es = false;
  bool indirect = false, base_instance = false;  // indirect draws, base instances (GL 4.0 and 4.2)
  int major = 0, minor = 0;
  GLuint feedback = 0, buffer = 0;
  GLuint queries[2] = {0, 0};  // primitives generated and written, for replayed draws
  size_t capacity = 0;  // bytes
  std::vector<Pending> pending;  // the frame's captured draws not read back yet
  size_t used = 0;               // bytes of the buffer they take
  bool hooked = false;           // the mirror calls flushPending at the frame's end
  // Captured draws by identity (the draw call and its occurrence in the frame).
  std::unordered_map<uint64_t, Kept> kept;
  size_t kept_bytes = 0;
  uint64_t frame = UINT64_MAX;  // the frame the occurrence counts are of
  std::unordered_map<uint64_t, uint32_t> occurrences;
  bool at_least(int a, int b) const { return major > a || (major == a && minor >= b); }
};

// Scratch arrays of the capturing thread.
struct Scratch {
  std::vector<uint32_t> elements, instanced;
  std::vector<uint8_t> bytes;
  std::vector<uint32_t> words;  // the program's uniform values, as read
  std::vector<Mat4> mat4s;
};
Scratch& scratch();

// shadow.cpp
// Builds the shadow of a program that linked (sh.why says why not).
void buildShadow(GLuint program, const ContextState& cs, Shadow& sh);
// The same for a program loaded with glProgramBinary, from the sources of
// the program its binary was taken from.
void buildShadowFromRecipe(GLuint program, const ContextState& cs, const Recipe& recipe, Shadow& sh);
void linkShadowOf(GLuint program, const ContextState& cs, const std::vector<GLuint>& shaders, Shadow& sh);
// The kind and component count of a uniform type; opaque: a sampler or
// image (an int, the unit). False for doubles (not copied).
bool typeInfo(GLenum type, Kind& kind, uint8_t& components, bool& opaque);

// capture.cpp
// Reads back the frame's captured draws and fills in their batches.
void flushPending(Context* c, ContextState& cs);

// inputs.cpp
// Reads the program's uniform values into words (as the shadow's uniforms
// list them) and its mat4 values (uniforms, then uniform-block members)
// into mat4s; returns the hash of the values, the blocks' bindings and
// contents, and the vertex attribute state (not the vertex data).
uint64_t readState(const ContextState& cs, GLuint program, const Shadow& sh, std::vector<uint32_t>& words,
                   std::vector<Mat4>& mat4s);
// Sets the shadow's uniforms (bound) to the values read.
void applyUniforms(const Shadow& sh, const std::vector<uint32_t>& words);
// The hash of the vertex data the draw reads (vertices lo .. lo + n - 1,
// its instances): buffer ranges read back, client memory read in place.
// Called after readState for the same draw (it takes the attribute state
// readState read).
// client: some attribute reads client memory.
uint64_t contentHash(const ContextState& cs, const Shadow& sh, uint32_t lo, uint32_t n, Instances in, bool& client);
// Reads size bytes at offset of a buffer object; false when it is mapped or too small.
bool readBuffer(const ContextState& cs, GLuint buffer, GLint64 offset, size_t size, void* out);

}  // namespace restyle::intercept::glsl
