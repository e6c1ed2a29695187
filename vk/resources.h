// Buffers and images with their memory, owned (moved, never copied), and the
// layout transitions restyle uses.
#pragma once

#include <cstdint>

#include "vk/context.h"

namespace restyle::vk {

class Buffer {
 public:
  Buffer() = default;
  // A buffer of size bytes; host_visible ones stay mapped (host-coherent).
  static Result<Buffer> create(const Context& c, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  ~Buffer() { reset(); }
  void reset();

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  void* mapped() const { return mapped_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

struct ImageDesc {
  uint32_t width = 1, height = 1, layers = 1, levels = 1;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  VkImageUsageFlags usage = 0;
  bool array_view = false;  // view as 2D array (else 2D)
};

class Image {
 public:
  Image() = default;
  static Result<Image> create(const Context& c, const ImageDesc& desc);
  Image(Image&& o) noexcept { *this = std::move(o); }
  Image& operator=(Image&& o) noexcept;
  ~Image() { reset(); }
  void reset();

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  const ImageDesc& desc() const { return desc_; }
  VkImageAspectFlags aspect() const;

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  ImageDesc desc_;
};

// Records a full-image layout transition with a conservative barrier.
void transition(VkCommandBuffer cb, const Image& image, VkImageLayout from, VkImageLayout to);

}  // namespace restyle::vk
