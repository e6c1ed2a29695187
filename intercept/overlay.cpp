// The overlay present mode: not in this build yet.
#include "intercept/present.h"

namespace restyle::intercept {

bool showOverlay(const vk::Pixels&, const FrameTarget&, std::string& error) {
  error = "--present overlay is not available in this build";
  return false;
}

}  // namespace restyle::intercept
