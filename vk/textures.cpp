#include <cstring>

#include "vk/pipeline.h"

namespace restyle::vk {

Result<Image> uploadTexture(Context& c, const styles::TextureImage& t) {
  if (t.levels.empty() || t.width == 0 || t.height == 0) return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "empty texture"};
  ImageDesc d;
  d.width = t.width;
  d.height = t.height;
  d.layers = t.layers;
  d.levels = uint32_t(t.levels.size());
  d.array_view = t.array;
  d.format = VK_FORMAT_R8G8B8A8_UNORM;
  d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  auto image = Image::create(c, d);
  if (!image) return image.error();
  VkDeviceSize total = 0;
  for (const auto& level : t.levels) total += level.size();
  auto staging = Buffer::create(c, total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.error();
  std::vector<VkBufferImageCopy> copies;
  VkDeviceSize offset = 0;
  for (uint32_t l = 0; l < t.levels.size(); ++l) {
    const uint32_t w = std::max(1u, t.width >> l), h = std::max(1u, t.height >> l);
    if (t.levels[l].size() != size_t(w) * h * 4 * t.layers)
      return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "texture level " + std::to_string(l) + " has the wrong size"};
    std::memcpy(static_cast<uint8_t*>(staging->mapped()) + offset, t.levels[l].data(), t.levels[l].size());
    VkBufferImageCopy copy{};
    copy.bufferOffset = offset;
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l, 0, t.layers};
    copy.imageExtent = {w, h, 1};
    copies.push_back(copy);
    offset += t.levels[l].size();
  }
  Image& im = *image;
  auto done = c.submitNow([&](VkCommandBuffer cb) {
    transition(cb, im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    vkCmdCopyBufferToImage(cb, staging->handle(), im.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, uint32_t(copies.size()),
                           copies.data());
    transition(cb, im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  if (!done) return done.error();
  return std::move(*image);
}

}  // namespace restyle::vk
