// The inplace present mode: not in this build yet.
#include "intercept/present.h"

namespace restyle::intercept {

bool showInplace(const vk::Pixels&, const FrameTarget&, std::string& error) {
  error = "--present inplace is not available in this build";
  return false;
}

}  // namespace restyle::intercept
