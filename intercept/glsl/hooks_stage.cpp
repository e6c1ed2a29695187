// The vertex stage of each context: which GLSL program is current and which
// program pipeline is bound, so that the mirror knows which draws run
// through a shader stage it cannot record from the fixed-function state
// (Context::VertexStage), and builds each linked program's shadow for the
// capture after the vertex stage (capture.h). The draw commands the mirror
// does not follow are hooked here too: captured with a GLSL program
// current, counted as not captured (Stream::not_captured) otherwise.
//
// The current program is asked of GL after each glUseProgram, as
// apitrace's state dump does: GL refuses a name that is no program or not
// linked and keeps the binding, and only its own answer says which case
// happened. The query raises no error in a context of GL 2.0 or OpenGL ES
// 2.0 and later, outside glBegin/glEnd; elsewhere nothing is asked and the
// program counts as current only when the name is not 0.
#include <cstdlib>
#include <cstring>

#include "intercept/glsl/capture.h"
#include "intercept/hooks.h"

// OpenGL ES's EXT_separate_shader_objects (not in GL/glext.h).
extern "C" void glBindProgramPipelineEXT(GLuint pipeline);

using restyle::intercept::Context;

namespace {

// Whether GL_CURRENT_PROGRAM may be asked of the current context (its
// version, read once per context).
bool programQueryable(Context* c) {
  int8_t& known = c->vertexStage().queryable;
  if (known >= 0) return known != 0;
  auto get = RESTYLE_REAL(glGetString);
  const char* v = get ? reinterpret_cast<const char*>(get(GL_VERSION)) : nullptr;
  if (v && !std::strncmp(v, "OpenGL ES ", 10)) v += 10;
  known = v && std::atoi(v) >= 2 ? 1 : 0;
  return known != 0;
}

void programUsed(Context* c, GLuint program) {
  if (c->inBegin()) return;  // an error: the binding is unchanged
  GLint current = GLint(program);
  if (programQueryable(c))
    if (auto get = RESTYLE_REAL(glGetIntegerv)) get(GL_CURRENT_PROGRAM, &current);
  c->vertexStage().program = GLuint(current);
}

uint64_t positive(GLsizei n) { return n > 0 ? uint64_t(n) : 0; }

namespace glsl = restyle::intercept::glsl;

// Instanced and base-vertex draws: captured with a GLSL program current,
// else counted as not captured.
void arrays(Context* c, GLenum mode, GLint first, GLsizei count, GLsizei instances, GLuint base_instance) {
  if (c->vertexStage().program && instances > 0 &&
      glsl::captureArrays(c, mode, first, count, uint32_t(instances), base_instance))
    return;
  c->unrecordedDraws(1, positive(count));
}
void elements(Context* c, GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances, GLint base,
              GLuint base_instance) {
  if (c->vertexStage().program && instances > 0 &&
      glsl::captureElements(c, mode, count, type, indices, base, uint32_t(instances), base_instance))
    return;
  c->unrecordedDraws(1, positive(count));
}

// Indirect draws: captured with a GLSL program current (all their
// commands), else counted as not captured.
void indirectDraws(Context* c, GLenum mode, GLenum type, bool elements, const void* indirect, GLsizei n,
                   GLsizei stride) {
  const uint32_t missed = c->vertexStage().program ? glsl::captureIndirect(c, mode, type, elements, indirect, n, stride)
                                                   : uint32_t(positive(n));
  if (missed) c->unrecordedDraws(missed, 0);
}

}  // namespace

// Programs: each link builds the program's shadow for capture (capture.h).
RESTYLE_VOID_HOOK(glLinkProgram, (GLuint program), (program), glsl::programLinked(ctx, program))
RESTYLE_VOID_HOOK(glDeleteProgram, (GLuint program), (program), if (program) glsl::programDeleted(ctx, program))
RESTYLE_VOID_HOOK(glProgramBinary, (GLuint program, GLenum format, const void* binary, GLsizei length),
                  (program, format, binary, length), glsl::programFromBinary(ctx, program, format, binary, length))
// The binary a program takes is remembered with its sources: loaded again
// (glProgramBinary), the program still gets its shadow.
RESTYLE_VOID_HOOK(glGetProgramBinary, (GLuint program, GLsizei size, GLsizei* length, GLenum* format, void* binary),
                  (program, size, length, format, binary),
                  if (format) glsl::binaryTaken(ctx, program, *format, binary, length ? *length : -1))
// glUseProgramObjectARB is an alias of glUseProgram: its export calls this hook.
RESTYLE_VOID_HOOK(glUseProgram, (GLuint program), (program), programUsed(ctx, program))

// A bound pipeline is used only while no program is current (GL 4.6, 7.4).
// A name glGenProgramPipelines never gave is an error GL reports; it is
// taken as bound here, which only counts more draws as not captured.
RESTYLE_VOID_HOOK(glBindProgramPipeline, (GLuint pipeline), (pipeline),
                  if (!ctx->inBegin()) ctx->vertexStage().pipeline = pipeline)
RESTYLE_VOID_HOOK(glBindProgramPipelineEXT, (GLuint pipeline), (pipeline),
                  if (!ctx->inBegin()) ctx->vertexStage().pipeline = pipeline)

// Draw commands the mirror does not record: forwarded as they are (never
// skipped by --skip-app-draws: restyle does not draw them), then counted.
RESTYLE_VOID_HOOK(glDrawArraysInstanced, (GLenum mode, GLint first, GLsizei count, GLsizei instances),
                  (mode, first, count, instances), arrays(ctx, mode, first, count, instances, 0))
RESTYLE_VOID_HOOK(glDrawArraysInstancedBaseInstance,
                  (GLenum mode, GLint first, GLsizei count, GLsizei instances, GLuint base_instance),
                  (mode, first, count, instances, base_instance),
                  arrays(ctx, mode, first, count, instances, base_instance))
RESTYLE_VOID_HOOK(glDrawElementsInstanced,
                  (GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances),
                  (mode, count, type, indices, instances), elements(ctx, mode, count, type, indices, instances, 0, 0))
RESTYLE_VOID_HOOK(glDrawElementsInstancedBaseVertex,
                  (GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances, GLint base),
                  (mode, count, type, indices, instances, base),
                  elements(ctx, mode, count, type, indices, instances, base, 0))
RESTYLE_VOID_HOOK(glDrawElementsInstancedBaseInstance,
                  (GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances, GLuint base),
                  (mode, count, type, indices, instances, base),
                  elements(ctx, mode, count, type, indices, instances, 0, base))
RESTYLE_VOID_HOOK(glDrawElementsInstancedBaseVertexBaseInstance,
                  (GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances, GLint base,
                   GLuint base_instance),
                  (mode, count, type, indices, instances, base, base_instance),
                  elements(ctx, mode, count, type, indices, instances, base, base_instance))
RESTYLE_VOID_HOOK(glDrawElementsBaseVertex,
                  (GLenum mode, GLsizei count, GLenum type, const void* indices, GLint base),
                  (mode, count, type, indices, base), elements(ctx, mode, count, type, indices, 1, base, 0))
RESTYLE_VOID_HOOK(glDrawRangeElementsBaseVertex,
                  (GLenum mode, GLuint start, GLuint end, GLsizei count, GLenum type, const void* indices, GLint base),
                  (mode, start, end, count, type, indices, base),
                  if (end >= start) elements(ctx, mode, count, type, indices, 1, base, 0))
RESTYLE_VOID_HOOK(glMultiDrawElementsBaseVertex,
                  (GLenum mode, const GLsizei* count, GLenum type, const void* const* indices, GLsizei n,
                   const GLint* base),
                  (mode, count, type, indices, n, base),
                  if (count && indices && base) for (GLsizei i = 0; i < n; ++i)
                      elements(ctx, mode, count[i], type, indices[i], 1, base[i], 0))
// Indirect draws: their commands read back, each captured as the draw it
// stands for.
RESTYLE_VOID_HOOK(glDrawArraysIndirect, (GLenum mode, const void* indirect), (mode, indirect),
                  indirectDraws(ctx, mode, 0, false, indirect, 1, 0))
RESTYLE_VOID_HOOK(glDrawElementsIndirect, (GLenum mode, GLenum type, const void* indirect), (mode, type, indirect),
                  indirectDraws(ctx, mode, type, true, indirect, 1, 0))
RESTYLE_VOID_HOOK(glMultiDrawArraysIndirect, (GLenum mode, const void* indirect, GLsizei n, GLsizei stride),
                  (mode, indirect, n, stride), indirectDraws(ctx, mode, 0, false, indirect, n, stride))
RESTYLE_VOID_HOOK(glMultiDrawElementsIndirect,
                  (GLenum mode, GLenum type, const void* indirect, GLsizei n, GLsizei stride),
                  (mode, type, indirect, n, stride), indirectDraws(ctx, mode, type, true, indirect, n, stride))
RESTYLE_VOID_HOOK(glMultiDrawArraysIndirectCount,
                  (GLenum mode, const void* indirect, GLintptr n, GLsizei max, GLsizei stride),
                  (mode, indirect, n, max, stride), ctx->unrecordedDraws(1, 0))
RESTYLE_VOID_HOOK(glMultiDrawElementsIndirectCount,
                  (GLenum mode, GLenum type, const void* indirect, GLintptr n, GLsizei max, GLsizei stride),
                  (mode, type, indirect, n, max, stride), ctx->unrecordedDraws(1, 0))
RESTYLE_VOID_HOOK(glDrawTransformFeedback, (GLenum mode, GLuint id), (mode, id), ctx->unrecordedDraws(1, 0))
RESTYLE_VOID_HOOK(glDrawTransformFeedbackInstanced, (GLenum mode, GLuint id, GLsizei instances),
                  (mode, id, instances), ctx->unrecordedDraws(1, 0))
RESTYLE_VOID_HOOK(glDrawTransformFeedbackStream, (GLenum mode, GLuint id, GLuint stream), (mode, id, stream),
                  ctx->unrecordedDraws(1, 0))
RESTYLE_VOID_HOOK(glDrawTransformFeedbackStreamInstanced,
                  (GLenum mode, GLuint id, GLuint stream, GLsizei instances), (mode, id, stream, instances),
                  ctx->unrecordedDraws(1, 0))
