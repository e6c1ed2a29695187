// The error measures of `restyle render --compare` and of the golden-image
// bounds (scene/image_error.h), on hand-made 2x2 images whose answers are
// worked out by hand.
#include "scene/image_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace restyle::scene {
namespace {

std::vector<uint8_t> grey(uint8_t v, uint8_t alpha = 255) {
  std::vector<uint8_t> px;
  for (int i = 0; i < 4; ++i) px.insert(px.end(), {v, v, v, alpha});
  return px;
}

TEST(ImageError, IdenticalImages) {
  const auto a = grey(100);
  const ImageError e = imageError(a.data(), a.data(), 4);
  EXPECT_EQ(e.psnr_db, std::numeric_limits<double>::infinity());
  EXPECT_EQ(e.mean_abs, 0.0);
  EXPECT_EQ(e.share_over_8, 0.0);
  const ImageError none = imageError(nullptr, nullptr, 0);
  EXPECT_EQ(none.psnr_db, std::numeric_limits<double>::infinity());
}

TEST(ImageError, AlphaIsNotCompared) {
  const auto a = grey(100, 255), b = grey(100, 0);
  const ImageError e = imageError(a.data(), b.data(), 4);
  EXPECT_EQ(e.mean_abs, 0.0);
  EXPECT_EQ(e.share_over_8, 0.0);
}

TEST(ImageError, UniformOffset) {
  const auto a = grey(100), b = grey(110);
  const ImageError e = imageError(a.data(), b.data(), 4);
  EXPECT_DOUBLE_EQ(e.mean_abs, 10.0);
  EXPECT_NEAR(e.psnr_db, 20.0 * std::log10(255.0 / 10.0), 1e-9);  // 28.13 dB
  EXPECT_EQ(e.share_over_8, 1.0);
}

TEST(ImageError, OneChannelOfOnePixel) {
  const auto a = grey(100);
  auto b = a;
  b[4 * 2 + 1] = 109;  // pixel 2's green: off by 9
  ImageError e = imageError(a.data(), b.data(), 4);
  EXPECT_DOUBLE_EQ(e.mean_abs, 9.0 / 12.0);
  EXPECT_NEAR(e.psnr_db, 10.0 * std::log10(255.0 * 255.0 / (81.0 / 12.0)), 1e-9);
  EXPECT_EQ(e.share_over_8, 0.25);
  b[4 * 2 + 1] = 92;  // off by exactly 8 (the other way): not over 8
  e = imageError(a.data(), b.data(), 4);
  EXPECT_EQ(e.share_over_8, 0.0);
  EXPECT_DOUBLE_EQ(e.mean_abs, 8.0 / 12.0);
}

}  // namespace
}  // namespace restyle::scene
