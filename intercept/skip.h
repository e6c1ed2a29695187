// --skip-app-draws (RESTYLE_SKIP_APP_DRAWS=1, overlay and inplace modes): the
// program's own draws of the geometry restyle redraws are not rasterized by
// the real GL while nothing reads the window's pixels back.
//
// A skipped draw is still forwarded, between a real
// glEnable(GL_RASTERIZER_DISCARD) and glDisable: GL runs it as usual (every
// state change inside a display list, current colours and normals, errors,
// buffer and query side effects stay exactly the program's own) and only
// drops its primitives before rasterization, which is where llvmpipe spends
// its time. So nothing the program can query changes; only the default
// framebuffer's pixels miss the skipped geometry.
//
// Candidates are the draws the mirror records (glDrawArrays, glDrawElements,
// glDrawRangeElements, glMultiDraw*, glBegin/glEnd, glRect*, glCallList(s))
// with the fixed-function vertex stage, and the first four with a GLSL
// program restyle captures (one with a shadow, no primitives query active:
// glsl/capture.h); not those with a program pipeline, an ARB vertex
// program or a GLSL program restyle does not capture (Stream::not_captured),
// drawn into the default framebuffer (draw framebuffer 0), with no query
// active (occlusion queries count samples), no transform feedback, render
// mode GL_RENDER, not while a display list is compiled, and not when the
// context lacks GL_RASTERIZER_DISCARD (GL < 3.0 without
// EXT_transform_feedback) or the program has it enabled itself. Lists that
// contain a glClear are always forwarded. Clears and every other command are
// forwarded as they are.
//
// Skipping is speculative: a read of the default framebuffer is known only
// when it happens. It engages after kWarmupFrames presented frames without
// any read-like command (glReadPixels/glReadnPixels, glCopyPixels,
// glCopyTex(Sub)Image*, glCopyTexture(Sub)Image*, glBlitFramebuffer and
// glBlitNamedFramebuffer, glCopyColorTable/SubTable,
// glCopyConvolutionFilter*, with the read framebuffer 0; glAccum;
// glRenderMode(GL_SELECT or GL_FEEDBACK), which hand geometry back; any of
// these compiled into a display list), and stops for good, with one log
// line, at the first one. What is guaranteed: every read the program makes
// before skipping engages or after the first read sees exactly the pixels it
// would see without the layer; the one read that stops skipping, if it comes
// after skipping engaged, misses the geometry skipped earlier in its frame
// (GL cannot draw it again: the commands are gone). glGetTexImage and
// glCopyImageSubData do not read the default framebuffer.
//
// Skipping also stops whenever the presenter does not show its image (off
// through F11 or ctl, a failure, inplace with --every above 1), so the
// program's own image is drawn whenever it is the one seen.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

namespace restyle::intercept::skip {

constexpr uint64_t kWarmupFrames = 30;

// Whether the draw about to be forwarded is skipped; if so the caller
// forwards it between enter() and leave(). arrays: a glDraw* or glMultiDraw*
// of vertex arrays, which restyle captures after a GLSL vertex shader too
// (glsl/capture.h), so it may be skipped with a program current.
bool draw(bool arrays = false);
void enter();
void leave();

// glBegin/glEnd: the whole primitive is skipped or not; the discard is on
// from before the real glBegin to after the real glEnd.
void begin(uint32_t mode);
void end();

// What makes a draw no candidate, followed from the program's calls.
void bindFramebuffer(uint32_t target, uint32_t framebuffer);
void beginQuery(uint32_t target, uint32_t index);
void endQuery(uint32_t target, uint32_t index);
void transformFeedback(bool active);
void clearCompiled();  // a glClear compiled into a display list
bool listsHaveClear();  // then glCallList(s) are always forwarded

// A read-like command; read_fb_matters: it reads the read framebuffer (a read
// only when that is 0). Stops skipping for good if it reads the default one.
void read(const char* command, bool read_fb_matters);

// From the presenter at every frame boundary: showing is whether the
// program's window shows our image in place of its own for the next frame.
void frameEnded(bool showing);
// Whether the program's draws are being skipped now.
bool engaged();
// The presenter gave up: skipping stops for good.
void stop(const char* why);

// For restyle ctl status: state and counters.
nlohmann::json status();

}  // namespace restyle::intercept::skip

// A draw hook: forwarded with the rasterizer discard when skipped, then told
// to the mirror as before.
#define RESTYLE_DRAW_HOOK(name, params, args, stmt) RESTYLE_DRAW_HOOK_OF(false, name, params, args, stmt)
// A draw of vertex arrays (skip::draw(true)).
#define RESTYLE_ARRAY_DRAW_HOOK(name, params, args, stmt) RESTYLE_DRAW_HOOK_OF(true, name, params, args, stmt)
#define RESTYLE_DRAW_HOOK_OF(arrays, name, params, args, stmt)        \
  RESTYLE_HOOK(void, name, params) {                       \
    const bool restyle_skip_ = ::restyle::intercept::skip::draw(arrays); \
    if (restyle_skip_) ::restyle::intercept::skip::enter();   \
    RESTYLE_CALL_REAL(name, args);                         \
    if (restyle_skip_) ::restyle::intercept::skip::leave();   \
    RESTYLE_MIRROR(ctx, stmt);                             \
  }
