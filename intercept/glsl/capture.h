// Capture after the vertex stage, as RenderDoc's post-VS data
// (renderdoc/driver/gl/gl_postvs.cpp): each GLSL program the program links
// gets a shadow copy, linked from the program's own vertex shader objects
// with its attribute locations and gl_Position (then its colour output,
// where the vertex shader declares one) as transform-feedback varyings; a draw made with the program current is drawn again with the
// shadow, the program's uniform values copied to it, the rasterizer
// discarding, as GL_POINTS over the range of vertices it uses, into a
// buffer of the layer's own; the clip positions read back and the
// program's own elements (its indices, read from its element buffer or
// client memory) keep the draw's connectivity, so its topology is exact.
// camera.h turns clip space into an eye space; the mirror records the
// batch (Context::drawCaptured).
//
// Every piece of GL state the capture touches is put back: the program and
// its uniforms are left alone (the shadow is another program object), the
// transform feedback object bound and its pause state, the generic
// transform-feedback buffer binding, GL_RASTERIZER_DISCARD. A draw is not
// captured (and counted as such, the frame drawn without it) when: the
// program has no shadow (it did not link again: one line per program; it
// has a geometry or tessellation stage; it came from glProgramBinary or
// glCreateShaderProgramv, whose shader sources GL does not give back), a
// query that counts primitives is active, the current program is flagged
// for deletion (binding the shadow would delete it), the context lacks
// transform feedback objects (GL 4.0, OpenGL ES 3.0), or the index data
// cannot be read.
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
// glProgramBinary: the program gets no shadow (its shaders are not known).
void programFromBinary(Context* c, uint32_t program);

// Whether a draw of vertex arrays made now would be captured (a GLSL
// program with a shadow is current, no query counts primitives, ...): then
// --skip-app-draws may skip it (skip.h).
bool capturable(Context* c);

// After the real draw, with a program current: captures it and records it
// into the mirror; false when it could not (the caller counts it).
// instances: of an instanced draw (1 otherwise; base instance 0).
bool captureArrays(Context* c, uint32_t mode, int32_t first, int32_t count, uint32_t instances = 1);
bool captureElements(Context* c, uint32_t mode, int32_t count, uint32_t type, const void* indices, int32_t base_vertex,
                     uint32_t instances = 1);

}  // namespace restyle::intercept::glsl
