// restyle view: a captured frame redrawn in a style that is being edited,
// with hot reload (vk/watch.h). With --out DIR: view-0000.png at start and
// view-NNNN.png after every successful reload, one line per image on stdout
// ("restyle: reloaded STYLE -> DIR/view-0001.png"). Without --out: a window
// of its own (xcb, a Vulkan swapchain: vk/swapchain.h) redrawn after every
// reload, resize or drag of the mouse (the camera turns around the scene),
// with a red banner holding the error while the style is broken; Esc, q or
// closing it ends. Either way each distinct error is printed once on stderr
// as "file:line: message" and the last good style stays; it runs until
// SIGINT/SIGTERM (exit 0) or --exit-after N images.
#pragma once

#include <cstdint>
#include <string>

namespace restyle::cli {

struct ViewOptions {
  std::string input, style = "passthrough", out, size, device;
  uint64_t frame = 0;
  uint64_t exit_after = 0;  // 0: until interrupted
  double orbit_degrees = 0;  // the camera turns this much around the scene's centre per image
                             // (--out) or per second (the window)
  uint32_t msaa = 1;
  int debounce_ms = 100;
};

int runView(const ViewOptions& options);

}  // namespace restyle::cli
