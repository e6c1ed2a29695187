// Errors as values (after vk-bootstrap's Result<T>): a failed Vulkan call
// comes back with its VkResult and a reason; nothing is thrown.
#pragma once

#include <string>
#include <utility>
#include <variant>

#include <vulkan/vulkan.h>

namespace restyle::vk {

struct Error {
  VkResult result = VK_ERROR_UNKNOWN;
  std::string reason;
  std::string str() const;  // "reason (VK_ERROR_...)"
};

const char* resultName(VkResult r);

template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error e) : v_(std::move(e)) {}
  explicit operator bool() const { return v_.index() == 0; }
  T& value() { return std::get<0>(v_); }
  const T& value() const { return std::get<0>(v_); }
  T& operator*() { return value(); }
  T* operator->() { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

struct Ok {};
using Status = Result<Ok>;

}  // namespace restyle::vk

// Evaluates a Vulkan call; on any result but VK_SUCCESS returns an Error
// naming the call from the enclosing function (which returns a Result).
// Never compiled out.
#define RS_VK_TRY(call)                                                               \
  do {                                                                                \
    VkResult rs_vk_result_ = (call);                                                  \
    if (rs_vk_result_ != VK_SUCCESS) return ::restyle::vk::Error{rs_vk_result_, #call}; \
  } while (0)
