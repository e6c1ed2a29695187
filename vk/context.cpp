#include "vk/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>

namespace restyle::vk {

const char* resultName(VkResult r) {
  switch (r) {
#define RS_CASE(x) \
  case x:          \
    return #x;
    RS_CASE(VK_SUCCESS)
    RS_CASE(VK_NOT_READY)
    RS_CASE(VK_TIMEOUT)
    RS_CASE(VK_INCOMPLETE)
    RS_CASE(VK_SUBOPTIMAL_KHR)
    RS_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    RS_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    RS_CASE(VK_ERROR_INITIALIZATION_FAILED)
    RS_CASE(VK_ERROR_DEVICE_LOST)
    RS_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    RS_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    RS_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    RS_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    RS_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    RS_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    RS_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    RS_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    RS_CASE(VK_ERROR_SURFACE_LOST_KHR)
    RS_CASE(VK_ERROR_UNKNOWN)
#undef RS_CASE
    default:
      return "VK_ERROR_(other)";
  }
}

std::string Error::str() const { return reason + " (" + resultName(result) + ")"; }

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    default: return "other";
  }
}

bool hasExtension(VkPhysicalDevice pd, const char* name) {
  uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> v(n);
  vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, v.data());
  for (const auto& e : v)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

int graphicsFamily(VkPhysicalDevice pd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> q(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, q.data());
  for (uint32_t i = 0; i < n; ++i)
    if (q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) return int(i);
  return -1;
}

DeviceInfo describe(VkPhysicalDevice pd, uint32_t index) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(pd, &p);
  VkPhysicalDeviceFeatures f;
  vkGetPhysicalDeviceFeatures(pd, &f);
  DeviceInfo d;
  d.index = index;
  d.name = p.deviceName;
  d.type = typeName(p.deviceType);
  d.api_version = p.apiVersion;
  if (p.apiVersion < VK_API_VERSION_1_2)
    d.why_not = "Vulkan 1.2 or later needed";
  else if (graphicsFamily(pd) < 0)
    d.why_not = "no graphics queue";
  else if (!f.geometryShader)
    d.why_not = "no geometry shaders";
  else if (!f.shaderClipDistance)
    d.why_not = "no clip distances";
  else if (p.apiVersion < VK_API_VERSION_1_3 && !hasExtension(pd, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME))
    d.why_not = "no dynamic rendering";
  d.usable = d.why_not.empty();
  return d;
}

bool layerAvailable(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> v(n);
  vkEnumerateInstanceLayerProperties(&n, v.data());
  for (const auto& l : v)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

Result<VkInstance> makeInstance(bool validate, const std::vector<std::string>& extra = {}) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "restyle";
  app.pEngineName = "restyle";
  app.apiVersion = VK_API_VERSION_1_3;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  std::vector<const char*> layers, extensions;
  if (validate) {
    if (!layerAvailable(kValidationLayer))
      return Error{VK_ERROR_LAYER_NOT_PRESENT, "validation asked for but VK_LAYER_KHRONOS_validation is not installed"};
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  for (const std::string& e : extra) extensions.push_back(e.c_str());
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  RS_VK_TRY(vkCreateInstance(&ci, nullptr, &instance));
  return instance;
}

}  // namespace

Result<std::vector<DeviceInfo>> Context::listDevices() {
  auto instance = makeInstance(false);
  if (!instance) return instance.error();
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(*instance, &n, nullptr);
  std::vector<VkPhysicalDevice> pds(n);
  vkEnumeratePhysicalDevices(*instance, &n, pds.data());
  std::vector<DeviceInfo> out;
  for (uint32_t i = 0; i < n; ++i) out.push_back(describe(pds[i], i));
  vkDestroyInstance(*instance, nullptr);
  return out;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT, const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* self) {
  auto* c = static_cast<Context*>(self);
  const char* text = data && data->pMessage ? data->pMessage : "(no message)";
  std::fprintf(stderr, "restyle: validation: %s\n", text);
  c->messages_.fetch_add(1);
  std::lock_guard<std::mutex> lock(c->message_mutex_);
  c->last_message_ = text;
  (void)severity;
  return VK_FALSE;
}

std::string Context::lastValidationMessage() const {
  std::lock_guard<std::mutex> lock(message_mutex_);
  return last_message_;
}

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& options) {
  std::unique_ptr<Context> c(new Context());
  auto instance = makeInstance(options.validate, options.instance_extensions);
  if (!instance) return instance.error();
  c->instance_ = *instance;
  if (options.validate) {
    VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = &Context::onMessage;
    mi.pUserData = c.get();
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(c->instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) return Error{VK_ERROR_EXTENSION_NOT_PRESENT, "vkCreateDebugUtilsMessengerEXT missing"};
    RS_VK_TRY(create(c->instance_, &mi, nullptr, &c->messenger_));
  }
  uint32_t n = 0;
  RS_VK_TRY(vkEnumeratePhysicalDevices(c->instance_, &n, nullptr));
  std::vector<VkPhysicalDevice> pds(n);
  RS_VK_TRY(vkEnumeratePhysicalDevices(c->instance_, &n, pds.data()));
  if (n == 0) return Error{VK_ERROR_INITIALIZATION_FAILED, "no Vulkan device (is mesa-vulkan-drivers installed?)"};
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < n; ++i) infos.push_back(describe(pds[i], i));
  int pick = -1;
  const std::string& want = options.device;
  if (want.empty()) {
    for (const auto& d : infos)
      if (d.usable && d.type == "cpu") { pick = int(d.index); break; }
    if (pick < 0)
      for (const auto& d : infos)
        if (d.usable) { pick = int(d.index); break; }
    if (pick < 0) return Error{VK_ERROR_INITIALIZATION_FAILED, "no usable Vulkan device: " + infos[0].name + ": " + infos[0].why_not};
  } else {
    const bool numeric = std::all_of(want.begin(), want.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    for (const auto& d : infos)
      if (numeric ? std::to_string(d.index) == want : lower(d.name).find(lower(want)) != std::string::npos) {
        pick = int(d.index);
        break;
      }
    if (pick < 0) return Error{VK_ERROR_INITIALIZATION_FAILED, "no Vulkan device matches '" + want + "' (see restyle devices)"};
    if (!infos[pick].usable)
      return Error{VK_ERROR_FEATURE_NOT_PRESENT, "device " + infos[pick].name + " is not usable: " + infos[pick].why_not};
  }
  c->physical_ = pds[pick];
  c->info_ = infos[pick];
  vkGetPhysicalDeviceProperties(c->physical_, &c->props_);
  vkGetPhysicalDeviceMemoryProperties(c->physical_, &c->memory_);
  c->family_ = uint32_t(graphicsFamily(c->physical_));

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = c->family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkPhysicalDeviceFeatures supported;
  vkGetPhysicalDeviceFeatures(c->physical_, &supported);
  VkPhysicalDeviceFeatures features{};
  features.geometryShader = VK_TRUE;
  features.shaderClipDistance = VK_TRUE;
  features.largePoints = supported.largePoints;
  features.samplerAnisotropy = VK_FALSE;
  VkPhysicalDeviceDynamicRenderingFeatures dynamic{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES};
  dynamic.dynamicRendering = VK_TRUE;
  std::vector<const char*> extensions;
  const bool core13 = c->props_.apiVersion >= VK_API_VERSION_1_3;
  if (!core13) extensions.push_back(VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
  for (const std::string& e : options.device_extensions) extensions.push_back(e.c_str());
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.pNext = &dynamic;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.pEnabledFeatures = &features;
  di.enabledExtensionCount = uint32_t(extensions.size());
  di.ppEnabledExtensionNames = extensions.data();
  RS_VK_TRY(vkCreateDevice(c->physical_, &di, nullptr, &c->device_));
  vkGetDeviceQueue(c->device_, c->family_, 0, &c->queue_);
  c->cmdBeginRendering = reinterpret_cast<PFN_vkCmdBeginRendering>(
      vkGetDeviceProcAddr(c->device_, core13 ? "vkCmdBeginRendering" : "vkCmdBeginRenderingKHR"));
  c->cmdEndRendering = reinterpret_cast<PFN_vkCmdEndRendering>(
      vkGetDeviceProcAddr(c->device_, core13 ? "vkCmdEndRendering" : "vkCmdEndRenderingKHR"));
  if (!c->cmdBeginRendering || !c->cmdEndRendering)
    return Error{VK_ERROR_EXTENSION_NOT_PRESENT, "dynamic rendering entry points missing"};
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = c->family_;
  RS_VK_TRY(vkCreateCommandPool(c->device_, &pi, nullptr, &c->pool_));
  return c;
}

Context::~Context() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (pool_) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

Result<uint32_t> Context::memoryType(uint32_t bits, VkMemoryPropertyFlags wanted) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
  return Error{VK_ERROR_OUT_OF_DEVICE_MEMORY, "no memory type with the properties needed"};
}

Result<VkCommandBuffer> Context::beginOneShot() {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  RS_VK_TRY(vkAllocateCommandBuffers(device_, &ai, &cb));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VkResult r = vkBeginCommandBuffer(cb, &bi);
  if (r != VK_SUCCESS) {
    vkFreeCommandBuffers(device_, pool_, 1, &cb);
    return Error{r, "vkBeginCommandBuffer"};
  }
  return cb;
}

Status Context::submitRecorded(VkCommandBuffer cb) {
  struct Free {
    VkDevice d;
    VkCommandPool p;
    VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } free_after{device_, pool_, cb};
  RS_VK_TRY(vkEndCommandBuffer(cb));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb;
  RS_VK_TRY(vkQueueSubmit(queue_, 1, &si, VK_NULL_HANDLE));
  RS_VK_TRY(vkQueueWaitIdle(queue_));
  return Ok{};
}

}  // namespace restyle::vk
