// Showing styled frames from inside the program's process.
//
// Every finished frame goes to presentFrame(): it is rebuilt with the active
// style's needs, drawn with Vulkan, and shown the way the present mode says:
// headless (DIR/frame-NNNNN.png, with a JSON line of statistics per image
// when asked), inplace (into the program's own back buffer before the real
// swap: inplace.cpp) or overlay (a window kept over the program's:
// overlay.cpp). Requests from other threads (the control socket, the style
// watcher, the overlay's keys) are queued and applied at the next frame
// boundary, on the frame's thread.
//
// Any failure (no Vulkan device, a style that does not load at start, a
// render error, an exception) logs one "restyle:" line and turns the
// presenter off: the program keeps drawing its own image. A style that
// fails to load later (a switch, a hot reload) logs its "file:line:
// message" and the last good style keeps running.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "scene/stream.h"

namespace restyle::vk {
struct Pixels;
}

namespace restyle::intercept {

enum class PresentMode : uint8_t { Passthrough, Headless, Inplace, Overlay };

struct PresentConfig {
  PresentMode mode = PresentMode::Passthrough;  // RESTYLE_PRESENT
  std::string style;        // RESTYLE_STYLE: a built-in name or a style file
  std::string out_dir;      // RESTYLE_OUT (headless)
  std::string stats;        // RESTYLE_STATS: JSON lines, one per frame drawn
  std::string size;         // RESTYLE_SIZE: WxH (default: the program's window)
  std::string device;       // RESTYLE_DEVICE
  uint32_t msaa = 1;        // RESTYLE_MSAA
  uint64_t every = 1;       // RESTYLE_EVERY: draw every K-th frame
  bool validate = false;    // RESTYLE_VALIDATE=1
  bool watch = false;       // RESTYLE_WATCH=1: reload the style when its files change
  std::string fault;        // RESTYLE_FAULT (tests): device, pipeline, render fail; slow: 100 ms more per frame drawn
  bool skip_app_draws = false;  // RESTYLE_SKIP_APP_DRAWS=1 (overlay, inplace): skip.h
  std::string f12_format = "rsf";  // RESTYLE_F12_FORMAT: what F12 writes (rsf, glb, gltf, ply, obj)
};

// Reads the RESTYLE_* variables of the presenter.
PresentConfig presentConfigFromEnv();

// Where the frame was drawn, for the modes that show the styled image there.
struct FrameTarget {
  uint8_t api = 0;             // Context::Api
  void* display = nullptr;     // GLX: the Display*
  unsigned long drawable = 0;  // GLX: the X window swapped (a GLXWindow's X window)
  // The frame ends at a buffer swap (scene::FrameEnd::SwapBuffers), not at a
  // read-back, copy or glFinish: inplace draws into a back buffer only then.
  bool at_swap = false;
  // GLX: XDisplayString(display), read on the program's thread when the
  // frame ended; the overlay uses it where the Display may be closed by then.
  std::string display_name;
};

// Hands one finished frame on; returns the number of images shown so far.
// Called with the layer's lock held, on the thread that ended the frame,
// before the real swap (or glFinish). Inplace draws and shows it there and
// then. Headless and overlay copy the Stream and return: restyle's worker
// thread builds, renders and shows it while the program draws the next
// frame (one frame of latency). Headless waits while the worker is still
// busy with the frame before, so no frame is dropped; overlay never waits
// (a mailbox: a newer frame of the same window replaces one not drawn yet).
// Overlay: a frame ended by a read-back is shown on the window swapped last.
uint64_t presentFrame(const PresentConfig& config, const scene::Stream& stream, const FrameTarget& target) noexcept;

// A swap that ended no frame (the frame before it ended at a read-back);
// the overlay shows frames ended by read-backs on the window swapped last.
// Called with the layer's lock held, on the thread that swapped.
void presentSwap(const PresentConfig& config, const FrameTarget& target) noexcept;

// Requests, from any thread; applied at the next frame boundary.
void requestStyle(const std::string& name_or_path);
void requestParam(const std::string& name, const std::array<float, 4>& value);
void requestCapture(const std::string& path);  // the next frame's Stream as an .rsf
void requestEnabled(bool on);                  // restyle on, or the program's own image
void requestNextStyle(int step);               // through the built-in styles
// The presenter's state as JSON: style, enabled, frames, fps, the last
// frame's info fields and times, the last error.
nlohmann::json presentStatus();

// Output of the inplace and overlay modes (inplace.cpp, overlay.cpp): false
// with a reason when the image could not be shown.
bool showInplace(const vk::Pixels& pixels, const FrameTarget& target, std::string& error);
bool showOverlay(const vk::Pixels& pixels, const FrameTarget& target, std::string& error);
// The overlay between drawn frames: its keys are read; hide (restyle is
// off): its windows are unmapped until showOverlay shows them again.
void idleOverlay(const FrameTarget& target, bool hide) noexcept;
// A frame with nothing to draw over the program (empty.h): the overlay's
// window over target is unmapped (if now; else it keeps its last image) and
// its keys are read, until showOverlay shows it again.
void hideOverlay(const FrameTarget& target, bool now) noexcept;
// The presenter gave up: the overlay's windows go, the program's own show.
void closeOverlay() noexcept;

}  // namespace restyle::intercept
