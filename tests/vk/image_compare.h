// Comparing rendered images: golden images with a per-channel threshold and
// an allowed count of differing pixels (after filament's
// ImageExpectations), and the error measures of the passthrough fidelity
// check (mean absolute difference, PSNR, share of pixels off by more than
// 8/255 in some channel).
#pragma once

#include <cstdint>
#include <string>

#include "vk/target.h"

namespace restyle::testing {

struct ImageDifference {
  uint64_t differing = 0;     // pixels with some channel off by more than the threshold
  double mean_abs = 0;        // over RGB, in 0..255
  double psnr_db = 0;         // over RGB; infinity when identical
  double share_over_8 = 0;    // pixels with some RGB channel off by more than 8, 0..1
  bool same_size = false;
};

ImageDifference compareImages(const vk::Pixels& a, const vk::Pixels& b, uint32_t channel_threshold);

// A grey image of a with the pixels that differ from b in red.
vk::Pixels diffImage(const vk::Pixels& a, const vk::Pixels& b, uint32_t channel_threshold);

}  // namespace restyle::testing
