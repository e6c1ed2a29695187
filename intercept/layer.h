// The layer's process-wide side: configuration from RESTYLE_* variables, the
// thread's current context, and the sink that receives finished frames.
#pragma once

#include <cstdint>
#include <string>

#include "intercept/mirror.h"
#include "intercept/present.h"
#include "scene/stream.h"

namespace restyle::intercept {

enum class FinishMode : uint8_t { Auto, Always, Never };

struct Config {
  bool inert = false;          // a wrapper process (timeout, env, a shell): forward only
  bool record = false;         // build Streams (capture, or RESTYLE_RECORD=1)
  std::string capture;         // RESTYLE_CAPTURE: .rsf path
  bool capture_image = false;  // RESTYLE_CAPTURE_IMAGE=1: each captured frame also stores the program's image
  uint64_t frames = 0;         // RESTYLE_FRAMES: frames to capture (0: until exit)
  uint64_t skip = 0;           // RESTYLE_SKIP: frames to skip first
  FinishMode finish = FinishMode::Auto;  // RESTYLE_FINISH: does glFinish end a frame
  uint64_t max_frame_vertices = 32'000'000;  // RESTYLE_MAX_VERTICES
  int notify_fd = -1;          // RESTYLE_NOTIFY_FD: told "done" when the capture is written
  bool follow_children = false;  // RESTYLE_FOLLOW_CHILDREN=1: programs it execs get the layer too
  bool child = false;          // an exec'd child followed from another process: output names get .PID
  PresentConfig present;       // RESTYLE_PRESENT and the presenter's settings (RESTYLE_STYLE, RESTYLE_OUT, ...)
};

// The configuration, read once at load.
const Config& config();

// True while the layer builds Streams; false in passthrough, in wrapper
// processes, and once a capture with a frame limit is written.
bool recording();

// The calling thread's current context, or null when not recording. A
// thread that makes a context current through an API we do not hook gets an
// anonymous context on first use.
Context* recordingContext();

// Context creation and binding, from the GLX/EGL/OSMesa hooks. `share` may
// be null. Handles are the API's own context handles.
void contextCreated(const void* handle, const void* share);
void contextDestroyed(const void* handle);
// ok: the real MakeCurrent succeeded. handle null: no context is current.
void contextMadeCurrent(const void* handle, Context::Api api, bool ok);

// Called by Context::endFrame with the finished frame. dropped: over the
// size cap (counted, not written).
void submitFrame(scene::Stream& stream, bool dropped);
// Called by Context::endFrame at a swap that ends no frame because the
// frame before it already ended at a read-back (glReadPixels before the
// swap): the presenter learns the window those frames are shown on.
void swapEndedNoFrame();

// The X display and drawable a swap in progress on this thread swaps (set
// by the glXSwapBuffers and eglSwapBuffers hooks before the frame ends,
// cleared after). display_name: the display's name when there is no
// Display* to ask (EGL_DEFAULT_DISPLAY); may be null.
void setSwapTarget(void* display, unsigned long drawable, const char* display_name = nullptr);

// GLXWindows (glXCreateWindow) and the X windows they draw into, so that
// the overlay follows the X window. xWindowOf returns drawable itself when
// it is no GLXWindow we know of.
void glxWindowCreated(unsigned long glx_window, unsigned long x_window);
void glxWindowDestroyed(unsigned long glx_window);
unsigned long xWindowOf(unsigned long drawable);

// Whether glFinish ends a frame for this context.
bool finishEndsFrame(const Context& c);

// Something inside the layer failed (an exception caught at an entry point):
// logs once and stops recording, so the program goes on unchanged.
void internalError(const char* where) noexcept;

}  // namespace restyle::intercept
