#include "image_compare.h"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace restyle::testing {

ImageDifference compareImages(const vk::Pixels& a, const vk::Pixels& b, uint32_t threshold) {
  ImageDifference d;
  d.same_size = a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size();
  if (!d.same_size || a.rgba.empty()) return d;
  const size_t n = size_t(a.width) * a.height;
  double sum = 0, sq = 0;
  uint64_t over8 = 0;
  for (size_t i = 0; i < n; ++i) {
    int worst = 0, worst_alpha = 0;
    for (int c = 0; c < 4; ++c) {
      const int e = std::abs(int(a.rgba[4 * i + c]) - int(b.rgba[4 * i + c]));
      if (c < 3) {
        sum += e;
        sq += double(e) * e;
        worst = std::max(worst, e);
      } else {
        worst_alpha = e;
      }
    }
    if (uint32_t(std::max(worst, worst_alpha)) > threshold) ++d.differing;
    if (worst > 8) ++over8;
  }
  d.mean_abs = sum / double(3 * n);
  const double mse = sq / double(3 * n);
  d.psnr_db = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  d.share_over_8 = double(over8) / double(n);
  return d;
}

vk::Pixels diffImage(const vk::Pixels& a, const vk::Pixels& b, uint32_t threshold) {
  vk::Pixels out;
  out.width = a.width;
  out.height = a.height;
  out.rgba.assign(a.rgba.size(), 255);
  if (a.rgba.size() != b.rgba.size()) return out;
  for (size_t i = 0; i < size_t(a.width) * a.height; ++i) {
    bool bad = false;
    for (int c = 0; c < 4; ++c) bad |= uint32_t(std::abs(int(a.rgba[4 * i + c]) - int(b.rgba[4 * i + c]))) > threshold;
    const uint8_t grey = uint8_t((a.rgba[4 * i] + a.rgba[4 * i + 1] + a.rgba[4 * i + 2]) / 6 + 100);
    out.rgba[4 * i + 0] = bad ? 255 : grey;
    out.rgba[4 * i + 1] = bad ? 0 : grey;
    out.rgba[4 * i + 2] = bad ? 0 : grey;
  }
  return out;
}

}  // namespace restyle::testing
