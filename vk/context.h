// The Vulkan instance and device restyle draws with: lavapipe unless another
// device is asked for, validation layers when asked (and always in tests),
// one graphics queue, a command pool, and memory-type lookup.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vk/result.h"

namespace restyle::vk {

struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  std::string type;     // "cpu", "integrated", "discrete", "virtual", "other"
  uint32_t api_version = 0;
  bool usable = false;  // Vulkan 1.2+, a graphics queue, the features restyle needs
  std::string why_not;  // when not usable
};

struct ContextOptions {
  // "" picks lavapipe (a CPU device) when there is one, else the first usable
  // device; a number picks by index; anything else the first device whose
  // name contains it (case-insensitive).
  std::string device;
  bool validate = false;  // VK_LAYER_KHRONOS_validation with a debug messenger
  // Extensions enabled besides restyle's own: a window's surface extensions
  // (VK_KHR_surface, VK_KHR_xcb_surface) and VK_KHR_swapchain for the overlay.
  std::vector<std::string> instance_extensions, device_extensions;
};

class Context {
 public:
  static Result<std::unique_ptr<Context>> create(const ContextOptions& options);
  // Every physical device, with why it is or is not usable.
  static Result<std::vector<DeviceInfo>> listDevices();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return family_; }
  VkCommandPool commandPool() const { return pool_; }
  const VkPhysicalDeviceProperties& properties() const { return props_; }
  const DeviceInfo& info() const { return info_; }

  // A memory type allowed by type_bits with all of the wanted flags.
  Result<uint32_t> memoryType(uint32_t type_bits, VkMemoryPropertyFlags wanted) const;

  // Validation messages seen so far (warnings and errors); each is also
  // printed to stderr with a "restyle: validation:" prefix.
  uint32_t validationMessages() const { return messages_.load(); }
  std::string lastValidationMessage() const;

  // vkCmdBeginRendering / vkCmdEndRendering (core 1.3, or VK_KHR_dynamic_rendering).
  PFN_vkCmdBeginRendering cmdBeginRendering = nullptr;
  PFN_vkCmdEndRendering cmdEndRendering = nullptr;

  // Records and submits one command buffer and waits for it.
  template <class F>
  Status submitNow(F&& record);

 private:
  Context() = default;
  Status submitRecorded(VkCommandBuffer cb);
  Result<VkCommandBuffer> beginOneShot();
  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT types,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* self);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t family_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  std::atomic<uint32_t> messages_{0};
  mutable std::mutex message_mutex_;
  std::string last_message_;
};

template <class F>
Status Context::submitNow(F&& record) {
  auto cb = beginOneShot();
  if (!cb) return cb.error();
  record(*cb);
  return submitRecorded(*cb);
}

}  // namespace restyle::vk
