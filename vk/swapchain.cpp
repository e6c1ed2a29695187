#include "vk/swapchain.h"

#include <algorithm>
#include <cstring>

namespace restyle::vk {

namespace {

constexpr uint64_t kAcquireTimeoutNs = 250'000'000;  // a frame not shown rather than a program blocked
constexpr uint64_t kFenceTimeoutNs = 5'000'000'000;

// 8-bit formats the pixels can be copied into as they are (sRGB ones too:
// the bytes are already what the screen should show). Byte order: BGRA?
bool copyable(VkFormat f, bool& bgra) {
  switch (f) {
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_SRGB: bgra = true; return true;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB: bgra = false; return true;
    default: return false;
  }
}

void barrier(VkCommandBuffer cb, VkImage image, VkImageLayout from, VkImageLayout to, VkAccessFlags src,
             VkAccessFlags dst, VkPipelineStageFlags src_stage, VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = src;
  b.dstAccessMask = dst;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cb, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

Result<std::unique_ptr<Swapchain>> Swapchain::create(Context& c, VkSurfaceKHR surface) {
  std::unique_ptr<Swapchain> s(new Swapchain(c));
  s->surface_ = surface;
  VkBool32 supported = VK_FALSE;
  RS_VK_TRY(vkGetPhysicalDeviceSurfaceSupportKHR(c.physical(), c.queueFamily(), surface, &supported));
  if (!supported) return Error{VK_ERROR_FEATURE_NOT_PRESENT, "the device's graphics queue cannot present to the window"};

  uint32_t n = 0;
  RS_VK_TRY(vkGetPhysicalDeviceSurfaceFormatsKHR(c.physical(), surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  RS_VK_TRY(vkGetPhysicalDeviceSurfaceFormatsKHR(c.physical(), surface, &n, formats.data()));
  bool bgra = false;
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
    for (const auto& f : formats)
      if (s->format_.format == VK_FORMAT_UNDEFINED && f.format == want) s->format_ = f;
  if (!copyable(s->format_.format, bgra))
    return Error{VK_ERROR_FORMAT_NOT_SUPPORTED, "the window offers no 8-bit RGBA or BGRA swapchain format"};

  RS_VK_TRY(vkGetPhysicalDeviceSurfacePresentModesKHR(c.physical(), surface, &n, nullptr));
  std::vector<VkPresentModeKHR> modes(n);
  RS_VK_TRY(vkGetPhysicalDeviceSurfacePresentModesKHR(c.physical(), surface, &n, modes.data()));
  // The program's own swap paces the frames: presenting must not wait for
  // a vertical blank on top of it. FIFO is always there.
  s->mode_ = VK_PRESENT_MODE_FIFO_KHR;
  for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
    if (s->mode_ == VK_PRESENT_MODE_FIFO_KHR && std::find(modes.begin(), modes.end(), want) != modes.end())
      s->mode_ = want;

  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  RS_VK_TRY(vkCreateSemaphore(c.device(), &si, nullptr, &s->acquired_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  RS_VK_TRY(vkCreateFence(c.device(), &fi, nullptr, &s->fence_));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = c.commandPool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  RS_VK_TRY(vkAllocateCommandBuffers(c.device(), &ai, &s->cb_));
  return s;
}

void Swapchain::destroyChain(VkSwapchainKHR chain) {
  if (!chain) return;
  vkDestroySwapchainKHR(c_.device(), chain, nullptr);
}

Swapchain::~Swapchain() {
  VkDevice d = c_.device();
  vkDeviceWaitIdle(d);
  for (VkSemaphore s : done_) vkDestroySemaphore(d, s, nullptr);
  destroyChain(chain_);
  if (acquired_) vkDestroySemaphore(d, acquired_, nullptr);
  if (fence_) vkDestroyFence(d, fence_, nullptr);
  if (cb_) vkFreeCommandBuffers(d, c_.commandPool(), 1, &cb_);
  staging_.reset();
  if (surface_) vkDestroySurfaceKHR(c_.instance(), surface_, nullptr);
}

Status Swapchain::rebuild(uint32_t width, uint32_t height) {
  VkDevice d = c_.device();
  // Every present of the old swapchain has been waited for (the fence after
  // each submit); the presentation engine may still hold its images.
  vkDeviceWaitIdle(d);
  stale_ = false;
  VkSurfaceCapabilitiesKHR caps;
  RS_VK_TRY(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(c_.physical(), surface_, &caps));
  VkExtent2D e = caps.currentExtent;
  if (e.width == UINT32_MAX) {  // the surface takes the swapchain's size
    e.width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    e.height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  for (VkSemaphore s : done_) vkDestroySemaphore(d, s, nullptr);
  done_.clear();
  images_.clear();
  if (e.width == 0 || e.height == 0) {  // minimized: nothing to show until it has a size again
    destroyChain(chain_);
    chain_ = VK_NULL_HANDLE;
    extent_ = {0, 0};
    return Ok{};
  }
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    return Error{VK_ERROR_FEATURE_NOT_PRESENT, "the window's swapchain images cannot be copied into"};
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface_;
  ci.minImageCount = caps.minImageCount + 1;
  if (caps.maxImageCount && ci.minImageCount > caps.maxImageCount) ci.minImageCount = caps.maxImageCount;
  ci.imageFormat = format_.format;
  ci.imageColorSpace = format_.colorSpace;
  ci.imageExtent = e;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                        ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                        : caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & ci.compositeAlpha))
    for (uint32_t bit = 1; bit <= VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR; bit <<= 1)
      if (caps.supportedCompositeAlpha & bit) {
        ci.compositeAlpha = VkCompositeAlphaFlagBitsKHR(bit);
        break;
      }
  ci.presentMode = mode_;
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = chain_;
  VkSwapchainKHR chain = VK_NULL_HANDLE;
  const VkResult r = vkCreateSwapchainKHR(d, &ci, nullptr, &chain);
  destroyChain(chain_);
  chain_ = VK_NULL_HANDLE;
  if (r != VK_SUCCESS) return Error{r, "vkCreateSwapchainKHR"};
  chain_ = chain;
  extent_ = e;
  ++builds_;
  uint32_t n = 0;
  RS_VK_TRY(vkGetSwapchainImagesKHR(d, chain_, &n, nullptr));
  images_.resize(n);
  RS_VK_TRY(vkGetSwapchainImagesKHR(d, chain_, &n, images_.data()));
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  done_.assign(n, VK_NULL_HANDLE);
  for (VkSemaphore& s : done_) RS_VK_TRY(vkCreateSemaphore(d, &si, nullptr, &s));
  const VkDeviceSize bytes = VkDeviceSize(e.width) * e.height * 4;
  if (staging_.size() < bytes) {
    staging_.reset();
    auto b = Buffer::create(c_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    if (!b) return b.error();
    staging_ = std::move(*b);
  }
  return Ok{};
}

Result<bool> Swapchain::present(const Pixels& px, uint32_t width, uint32_t height) {
  if (width == 0 || height == 0) return false;
  if (!chain_ || stale_ || extent_.width != width || extent_.height != height) {
    auto st = rebuild(width, height);
    if (!st) return st.error();
  }
  if (!chain_) return false;
  VkDevice d = c_.device();
  uint32_t index = 0;
  VkResult r = vkAcquireNextImageKHR(d, chain_, kAcquireTimeoutNs, acquired_, VK_NULL_HANDLE, &index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    auto st = rebuild(width, height);
    if (!st) return st.error();
    if (!chain_) return false;
    r = vkAcquireNextImageKHR(d, chain_, kAcquireTimeoutNs, acquired_, VK_NULL_HANDLE, &index);
  }
  if (r == VK_TIMEOUT || r == VK_NOT_READY || r == VK_ERROR_OUT_OF_DATE_KHR) {
    stale_ = stale_ || r == VK_ERROR_OUT_OF_DATE_KHR;
    return false;
  }
  if (r == VK_SUBOPTIMAL_KHR) stale_ = true;  // shown now, rebuilt for the next frame
  else if (r != VK_SUCCESS) return Error{r, "vkAcquireNextImageKHR"};

  // The pixels, scaled (nearest) to the extent, in the swapchain's byte order.
  bool bgra = false;
  copyable(format_.format, bgra);
  const uint32_t w = extent_.width, h = extent_.height;
  auto* dst = static_cast<uint8_t*>(staging_.mapped());
  if (px.width == 0 || px.height == 0 || px.rgba.size() < size_t(px.width) * px.height * 4) {
    std::memset(dst, 0, size_t(w) * h * 4);
  } else {
    std::vector<uint32_t> column(w);
    for (uint32_t x = 0; x < w; ++x) column[x] = uint32_t(uint64_t(x) * px.width / w);
    for (uint32_t y = 0; y < h; ++y) {
      const uint8_t* row = &px.rgba[size_t(uint64_t(y) * px.height / h) * px.width * 4];
      uint8_t* out = dst + size_t(y) * w * 4;
      for (uint32_t x = 0; x < w; ++x, out += 4) {
        const uint8_t* p = row + size_t(column[x]) * 4;
        out[0] = bgra ? p[2] : p[0];
        out[1] = p[1];
        out[2] = bgra ? p[0] : p[2];
        out[3] = 255;
      }
    }
  }

  RS_VK_TRY(vkResetCommandBuffer(cb_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  RS_VK_TRY(vkBeginCommandBuffer(cb_, &bi));
  VkImage image = images_[index];
  barrier(cb_, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT,
          VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  copy.imageExtent = {w, h, 1};
  vkCmdCopyBufferToImage(cb_, staging_.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
  barrier(cb_, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
          VK_ACCESS_TRANSFER_WRITE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
  RS_VK_TRY(vkEndCommandBuffer(cb_));

  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &acquired_;
  si.pWaitDstStageMask = &wait_stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb_;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &done_[index];
  RS_VK_TRY(vkQueueSubmit(c_.queue(), 1, &si, fence_));
  // Waited for here, so that the staging buffer, the command buffer and the
  // acquire semaphore are free again for the next frame.
  r = vkWaitForFences(d, 1, &fence_, VK_TRUE, kFenceTimeoutNs);
  if (r != VK_SUCCESS) return Error{r, "vkWaitForFences (the overlay's copy)"};
  RS_VK_TRY(vkResetFences(d, 1, &fence_));

  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &done_[index];
  pi.swapchainCount = 1;
  pi.pSwapchains = &chain_;
  pi.pImageIndices = &index;
  r = vkQueuePresentKHR(c_.queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
    stale_ = true;
    return r == VK_SUBOPTIMAL_KHR;
  }
  if (r != VK_SUCCESS) return Error{r, "vkQueuePresentKHR"};
  return true;
}

}  // namespace restyle::vk
