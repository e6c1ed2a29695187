// How far one RGBA8 image is from another, as `restyle render --compare`
// reports it and the golden-image tests bound it: PSNR, mean absolute error
// and the share of pixels off by more than 8/255. Plain data, no GL/Vulkan.
#pragma once

#include <cstddef>
#include <cstdint>

namespace restyle::scene {

struct ImageError {
  double psnr_db = 0;       // 10 log10(255^2 / MSE) over R, G and B; +infinity when they are equal
  double mean_abs = 0;      // mean |a - b| over R, G and B, in 0..255
  double share_over_8 = 0;  // pixels with some RGB channel off by more than 8, in 0..1
};

// Compares `pixels` RGBA8 pixels of a with those of b (4 * pixels bytes
// each, same layout); alpha is not compared. pixels may be 0 (then every
// measure is 0 and the PSNR infinite); a and b may then be null.
ImageError imageError(const uint8_t* a, const uint8_t* b, size_t pixels);

}  // namespace restyle::scene
