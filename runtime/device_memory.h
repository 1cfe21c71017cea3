// SPDX-License-Identifier: Apache-2.0
// A VkBuffer with its own VkDeviceMemory, and the flush/invalidate of non-coherent mappings:
// what Buffer and the context's staging buffer both allocate.
#pragma once
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>

namespace vkt {

class Context;

struct RawBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  uint32_t type = 0;  // memory type index
};

// A buffer of `bytes` in a memory type with `required` (preferring `preferred`), bound.
RawBuffer allocate_raw_buffer(Context& context, size_t bytes, VkBufferUsageFlags usage,
                              VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred);
void destroy_raw_buffer(VkDevice device, RawBuffer& raw);

// Whole-allocation flush (host writes -> device) and invalidate (device writes -> host).
void flush_memory(VkDevice device, VkDeviceMemory memory);
void invalidate_memory(VkDevice device, VkDeviceMemory memory);

}  // namespace vkt
