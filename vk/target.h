// An offscreen colour + depth target of any size, with 1 or 4 samples (the
// multisampled images resolve into the single-sampled colour image), and
// readback of the colour image to RGBA8 rows, top row first (the GL/Vulkan
// vertical flip is done by the renderer's viewport, never here).
#pragma once

#include <cstdint>
#include <vector>

#include "vk/resources.h"

namespace restyle::vk {

struct Pixels {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, top row first
};

class Target {
 public:
  static constexpr VkFormat kColorFormat = VK_FORMAT_R8G8B8A8_UNORM;
  static constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

  // msaa: 1 or 4.
  static Result<Target> create(const Context& c, uint32_t width, uint32_t height, uint32_t msaa);

  uint32_t width() const { return color_.desc().width; }
  uint32_t height() const { return color_.desc().height; }
  uint32_t msaa() const { return msaa_; }
  VkSampleCountFlagBits samples() const { return msaa_ == 4 ? VK_SAMPLE_COUNT_4_BIT : VK_SAMPLE_COUNT_1_BIT; }
  const Image& color() const { return color_; }
  const Image& msaaColor() const { return msaa_color_; }  // empty with msaa 1
  const Image& depth() const { return depth_; }

  // Records the copy of the (resolved) colour image, in TRANSFER_SRC layout,
  // into the readback buffer.
  void recordReadback(VkCommandBuffer cb) const;
  // After the copy has completed: the pixels.
  void readPixels(Pixels& out) const;

 private:
  uint32_t msaa_ = 1;
  Image color_, msaa_color_, depth_;
  Buffer readback_;
};

}  // namespace restyle::vk
