// Capture after the vertex stage, as RenderDoc's post-VS data
// (renderdoc/driver/gl/gl_postvs.cpp): each GLSL program the program links
// gets a shadow copy (shadow.h), linked from the program's own shader
// objects for the stages before rasterization, with its attribute
// locations, and gl_Position (then the last stage's colour output, where
// its source declares one) as transform-feedback varyings. A draw made
// with the program current is drawn again with the shadow, the program's
// uniform values copied to it, the rasterizer discarding, into a buffer of
// the layer's own:
//   - vertex stage only: as GL_POINTS over the range of vertices the draw
//     uses; the program's own elements (its indices, read from its element
//     buffer or client memory) keep the draw's connectivity, so its
//     topology is exact;
//   - a geometry or tessellation stage: the draw made again as the program
//     made it, its output primitives captured (a soup the scene welds).
// The vertex-stage draws of a frame are read back once, at its end (the
// mirror calls flushPending first thing in endFrame): each is recorded at
// its draw, in its place in the frame, and its vertices and eye space
// filled in then. camera.h turns clip space into an eye space; the mirror
// records the batch (Context::drawCaptured), one batch and one object per
// draw. A draw
// whose uniforms, uniform blocks, attribute state, elements and vertex
// data are what they were at the frame before is recorded from what was
// kept then (within 256 MiB per context), not drawn again.
//
// Every piece of GL state the capture touches is put back: the program and
// its uniforms are left alone (the shadow is another program object), the
// transform feedback object bound and its pause state, the generic
// transform-feedback buffer binding, GL_RASTERIZER_DISCARD, the copy-read
// buffer binding. A draw is not captured (and counted as such, the frame
// drawn without it) when: the program has no shadow (it did not link
// again: one line per program; a geometry or tessellation stage on OpenGL
// ES; it came from glCreateShaderProgramv, or from glProgramBinary with a
// binary this process did not take from a program it linked: GL does not
// give back the shaders of those), a query that counts primitives is
// active, the current program is flagged for deletion (binding the shadow
// would delete it), the context lacks transform feedback objects (GL 4.0,
// OpenGL ES 3.0), the index data or indirect commands cannot be read, or a
// base instance is asked of OpenGL ES. A frame whose read-back fails (its
// context not current at its end) is dropped, not handed on half empty.
#pragma once

#include <cstdint>

namespace restyle::intercept {
class Context;
}

namespace restyle::intercept::glsl {

// After the real glLinkProgram: builds (or builds again) the program's shadow.
void programLinked(Context* c, uint32_t program);
// After the real glDeleteProgram.
void programDeleted(Context* c, uint32_t program);
// After the real glGetProgramBinary: the binary is remembered with the
// sources of the program it came from.
void binaryTaken(Context* c, uint32_t program, uint32_t format, const void* binary, int32_t length);
// After the real glProgramBinary: the program's shadow is built from the
// sources of the program the binary came from, when this process took it
// (binaryTaken); else the program has none, and its draws are not captured.
void programFromBinary(Context* c, uint32_t program, uint32_t format, const void* binary, int32_t length);

// Whether a draw of vertex arrays made now would be captured (a GLSL
// program with a shadow is current, no query counts primitives, ...): then
// --skip-app-draws may skip it (skip.h).
bool capturable(Context* c);

// After the real draw, with a program current: captures it and records it
// into the mirror; false when it could not (the caller counts it).
// instances: of an instanced draw (1 otherwise), from base_instance.
bool captureArrays(Context* c, uint32_t mode, int32_t first, int32_t count, uint32_t instances = 1,
                   uint32_t base_instance = 0);
bool captureElements(Context* c, uint32_t mode, int32_t count, uint32_t type, const void* indices, int32_t base_vertex,
                     uint32_t instances = 1, uint32_t base_instance = 0);
// Indirect draws: their commands read from the bound GL_DRAW_INDIRECT_BUFFER
// (or client memory), each captured as the direct draw it stands for;
// returns how many were not (the caller counts them). n commands, stride
// bytes apart (0: tightly packed); elements: of glDrawElementsIndirect.
uint32_t captureIndirect(Context* c, uint32_t mode, uint32_t type, bool elements, const void* indirect, int32_t n,
                         int32_t stride);

}  // namespace restyle::intercept::glsl
