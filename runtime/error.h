// SPDX-License-Identifier: Apache-2.0
// Errors of the runtime. Every VkResult is checked; a failure throws with the call and the
// result's name, e.g. "vkCreateDevice: VK_ERROR_INITIALIZATION_FAILED".
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace vkt {

class VulkanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// No loader, no ICD or no device: the CPU backend still works (see backend.h).
class NoVulkanError : public VulkanError {
 public:
  using VulkanError::VulkanError;
};

const char* result_name(VkResult result);

inline void check(VkResult result, const char* call) {
  if (result != VK_SUCCESS) throw VulkanError(std::string(call) + ": " + result_name(result));
}

}  // namespace vkt

// VKT_CHECK(vkCreateBuffer(...)) throws "vkCreateBuffer: VK_ERROR_...".
#define VKT_CHECK(call)                                              \
  do {                                                               \
    VkResult vkt_result_ = (call);                                   \
    if (vkt_result_ != VK_SUCCESS) ::vkt::check(vkt_result_, #call); \
  } while (0)
