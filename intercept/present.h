// Showing styled frames from inside the program's process. This build has
// the headless presenter: each finished frame is rebuilt with the active
// style's needs, drawn with Vulkan and written as DIR/frame-NNNNN.png, with
// one line of statistics per frame in a JSON-lines file when asked.
//
// Any failure (no Vulkan device, a style that does not load, a render
// error) logs one "restyle:" line and turns the presenter off; the program
// keeps drawing its own image.
#pragma once

#include <cstdint>
#include <string>

#include "scene/stream.h"

namespace restyle::intercept {

struct PresentConfig {
  std::string style;        // RESTYLE_STYLE: a built-in name or a style file
  std::string out_dir;      // RESTYLE_OUT
  std::string stats;        // RESTYLE_STATS: JSON lines, one per frame drawn
  std::string size;         // RESTYLE_SIZE: WxH (default: the program's window)
  std::string device;       // RESTYLE_DEVICE
  uint32_t msaa = 1;        // RESTYLE_MSAA
  uint64_t every = 1;       // RESTYLE_EVERY: draw every K-th frame
  bool validate = false;    // RESTYLE_VALIDATE=1
};

// Reads the RESTYLE_* variables of the headless presenter.
PresentConfig presentConfigFromEnv();

// Draws one finished frame; returns the number of images written so far.
// Called with the layer's lock held, on the thread that ended the frame.
uint64_t presentHeadless(const PresentConfig& config, const scene::Stream& stream) noexcept;

}  // namespace restyle::intercept
