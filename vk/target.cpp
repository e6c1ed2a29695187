#include "vk/target.h"

#include <cstring>

namespace restyle::vk {

Result<Target> Target::create(const Context& c, uint32_t width, uint32_t height, uint32_t msaa) {
  if (width == 0 || height == 0 || width > 16384 || height > 16384)
    return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "target size " + std::to_string(width) + "x" + std::to_string(height) + " out of range"};
  if (msaa != 1 && msaa != 4) return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "MSAA must be 1 or 4"};
  Target t;
  t.msaa_ = msaa;
  ImageDesc d;
  d.width = width;
  d.height = height;
  d.format = kColorFormat;
  d.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
  auto color = Image::create(c, d);
  if (!color) return color.error();
  t.color_ = std::move(*color);
  if (msaa == 4) {
    ImageDesc m = d;
    m.samples = VK_SAMPLE_COUNT_4_BIT;
    m.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    auto mc = Image::create(c, m);
    if (!mc) return mc.error();
    t.msaa_color_ = std::move(*mc);
  }
  ImageDesc z = d;
  z.format = kDepthFormat;
  z.samples = t.samples();
  z.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
  auto depth = Image::create(c, z);
  if (!depth) return depth.error();
  t.depth_ = std::move(*depth);
  auto rb = Buffer::create(c, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (!rb) return rb.error();
  t.readback_ = std::move(*rb);
  return t;
}

void Target::recordReadback(VkCommandBuffer cb) const {
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {width(), height(), 1};
  vkCmdCopyImageToBuffer(cb, color_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &copy);
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &b, 0, nullptr, 0, nullptr);
}

void Target::readPixels(Pixels& out) const {
  out.width = width();
  out.height = height();
  out.rgba.resize(size_t(width()) * height() * 4);
  std::memcpy(out.rgba.data(), readback_.mapped(), out.rgba.size());
}

}  // namespace restyle::vk
