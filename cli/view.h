// restyle view: a captured frame redrawn in a style that is being edited,
// with hot reload (vk/watch.h). This build has the headless form: --out DIR
// gets view-0000.png at start and view-NNNN.png after every successful
// reload, one line per image on stdout ("restyle: reloaded STYLE ->
// DIR/view-0001.png") and one "file:line: message" report per distinct
// error on stderr; it runs until SIGINT/SIGTERM (exit 0) or --exit-after N
// images.
#pragma once

#include <cstdint>
#include <string>

namespace restyle::cli {

struct ViewOptions {
  std::string input, style = "passthrough", out, size, device;
  uint64_t frame = 0;
  uint64_t exit_after = 0;  // 0: until interrupted
  double orbit_degrees = 0;  // the camera turns this much around the scene's centre per image
  uint32_t msaa = 1;
  int debounce_ms = 100;
};

int runView(const ViewOptions& options);

}  // namespace restyle::cli
