// SPDX-License-Identifier: Apache-2.0
#include "runtime/device_memory.h"

#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {

RawBuffer allocate_raw_buffer(Context& c, size_t bytes, VkBufferUsageFlags usage,
                              VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  RawBuffer r;
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = bytes;
  bi.usage = usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VKT_CHECK(vkCreateBuffer(c.device(), &bi, nullptr, &r.buffer));
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(c.device(), r.buffer, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  try {
    r.type = c.memory_type(req.memoryTypeBits, required, preferred);
    ai.memoryTypeIndex = r.type;
    VKT_CHECK(vkAllocateMemory(c.device(), &ai, nullptr, &r.memory));
  } catch (...) {
    vkDestroyBuffer(c.device(), r.buffer, nullptr);
    throw;
  }
  vkBindBufferMemory(c.device(), r.buffer, r.memory, 0);
  return r;
}

void destroy_raw_buffer(VkDevice device, RawBuffer& raw) {
  if (raw.buffer) vkDestroyBuffer(device, raw.buffer, nullptr);
  if (raw.memory) vkFreeMemory(device, raw.memory, nullptr);
  raw = {};
}

void flush_memory(VkDevice device, VkDeviceMemory memory) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = memory;
  range.size = VK_WHOLE_SIZE;
  VKT_CHECK(vkFlushMappedMemoryRanges(device, 1, &range));
}

void invalidate_memory(VkDevice device, VkDeviceMemory memory) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = memory;
  range.size = VK_WHOLE_SIZE;
  VKT_CHECK(vkInvalidateMappedMemoryRanges(device, 1, &range));
}

}  // namespace vkt
