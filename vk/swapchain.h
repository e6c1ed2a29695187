// A window's swapchain that shows RGBA8 pixels (the overlay's output): each
// image is the pixels scaled (nearest) to the window's size and swizzled to
// the swapchain's format on the CPU, uploaded through a host-visible buffer
// and copied into the acquired image. A swapchain that is out of date or
// suboptimal is rebuilt; a window of zero size (minimized) is skipped.
//
// The Context must have been created with VK_KHR_surface, the window
// system's surface extension and VK_KHR_swapchain (ContextOptions'
// instance_extensions and device_extensions).
#pragma once

#include <memory>
#include <vector>

#include "vk/resources.h"
#include "vk/target.h"

namespace restyle::vk {

class Swapchain {
 public:
  // Takes ownership of surface (made on c's instance); fails when c's queue
  // cannot present to it or the surface cannot take transfer writes.
  static Result<std::unique_ptr<Swapchain>> create(Context& c, VkSurfaceKHR surface);
  ~Swapchain();
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  // Shows pixels on the window, whose size is width x height as the caller
  // last set it (the swapchain is rebuilt when that differs from its
  // extent). true: shown; false: skipped (zero size, no image ready in time).
  Result<bool> present(const Pixels& pixels, uint32_t width, uint32_t height);

  VkExtent2D extent() const { return extent_; }
  VkFormat format() const { return format_.format; }
  uint32_t builds() const { return builds_; }  // swapchains created so far

 private:
  explicit Swapchain(Context& c) : c_(c) {}
  Status rebuild(uint32_t width, uint32_t height);
  void destroyChain(VkSwapchainKHR chain);

  Context& c_;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkSwapchainKHR chain_ = VK_NULL_HANDLE;
  VkSurfaceFormatKHR format_{VK_FORMAT_UNDEFINED, VK_COLOR_SPACE_SRGB_NONLINEAR_KHR};
  VkPresentModeKHR mode_ = VK_PRESENT_MODE_FIFO_KHR;
  VkExtent2D extent_{0, 0};
  std::vector<VkImage> images_;
  std::vector<VkSemaphore> done_;  // one per image: the copy finished, present may start
  VkSemaphore acquired_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkCommandBuffer cb_ = VK_NULL_HANDLE;
  Buffer staging_;
  bool stale_ = false;  // the last acquire or present said suboptimal or out of date
  uint32_t builds_ = 0;
};

}  // namespace restyle::vk
