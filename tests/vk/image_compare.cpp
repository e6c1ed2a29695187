#include "image_compare.h"

#include <algorithm>
#include <cstdlib>

#include "scene/image_error.h"

namespace restyle::testing {

ImageDifference compareImages(const vk::Pixels& a, const vk::Pixels& b, uint32_t threshold) {
  ImageDifference d;
  d.same_size = a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size();
  if (!d.same_size || a.rgba.empty()) return d;
  const size_t n = size_t(a.width) * a.height;
  for (size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(int(a.rgba[4 * i + c]) - int(b.rgba[4 * i + c])));
    if (uint32_t(worst) > threshold) ++d.differing;
  }
  // The measures `restyle render --compare` prints, from the same code.
  const scene::ImageError e = scene::imageError(a.rgba.data(), b.rgba.data(), n);
  d.mean_abs = e.mean_abs;
  d.psnr_db = e.psnr_db;
  d.share_over_8 = e.share_over_8;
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
