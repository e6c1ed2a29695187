// Never blank: a frame that holds nothing of the program's scene for
// restyle to draw (scene::emptyReason: no geometry, only draws that were not
// captured, or most of its vertices in them) is never shown over the
// program. The overlay unmaps its window so the program is seen as it is,
// and maps it again at the next frame with content; inplace leaves the
// program's image as it drew it; headless still writes the image, and its
// stats line says "empty": true with "empty_reason". Draws that were not
// captured are counted in every frame's stats and info JSON
// (draws_not_captured, not_captured by reason).
#pragma once

#include <cstdint>
#include <string>

#include "scene/stream.h"

namespace restyle::intercept {

class EmptyFrames {
 public:
  // The frame's reason to be empty ("" when it has content to draw); logs
  // one "restyle:" line the first time each kind of draw is not captured,
  // and the first time a frame is empty for want of any geometry.
  std::string check(const scene::Stream& s);
  uint64_t count() const { return count_; }  // empty frames so far

 private:
  uint32_t logged_ = 0;  // bit per scene::NotCaptured, and kNoGeometry
  uint64_t count_ = 0;
};

}  // namespace restyle::intercept
