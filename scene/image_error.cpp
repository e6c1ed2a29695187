#include "scene/image_error.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace restyle::scene {

ImageError imageError(const uint8_t* a, const uint8_t* b, size_t pixels) {
  ImageError e;
  uint64_t sum = 0, squares = 0, over8 = 0;
  for (size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (size_t c = 0; c < 3; ++c) {
      const int d = std::abs(int(a[4 * i + c]) - int(b[4 * i + c]));
      sum += uint64_t(d);
      squares += uint64_t(d * d);
      worst = std::max(worst, d);
    }
    if (worst > 8) ++over8;
  }
  if (pixels == 0 || squares == 0) {
    e.psnr_db = std::numeric_limits<double>::infinity();
    return e;
  }
  const double n = 3.0 * double(pixels);
  e.mean_abs = double(sum) / n;
  e.psnr_db = 10.0 * std::log10(255.0 * 255.0 / (double(squares) / n));
  e.share_over_8 = double(over8) / double(pixels);
  return e;
}

}  // namespace restyle::scene
