#include "runtime/buffer.h"

#include <atomic>
#include <utility>

#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {
namespace {
std::atomic<uint64_t> g_next_buffer_id{1};

struct RawBuffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  uint32_t type = 0;
};

RawBuffer allocate(Context& c, size_t bytes, VkBufferUsageFlags usage,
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

// The context's staging buffer: one per process and device, grown on demand and reused.
struct Staging {
  Context* owner = nullptr;
  VkDevice device = VK_NULL_HANDLE;
  RawBuffer raw;
  size_t bytes = 0;
  void* mapped = nullptr;
  bool coherent = true;

  void reserve(Context& c, size_t need) {
    if (owner == &c && device == c.device() && bytes >= need) return;
    release();
    size_t size = 1 << 16;
    while (size < need) size *= 2;
    raw = allocate(c, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                   VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    coherent = c.memory_flags(raw.type) & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VKT_CHECK(vkMapMemory(c.device(), raw.memory, 0, VK_WHOLE_SIZE, 0, &mapped));
    owner = &c;
    device = c.device();
    bytes = size;
  }
  void release() {
    if (!owner) return;
    vkDestroyBuffer(device, raw.buffer, nullptr);
    vkFreeMemory(device, raw.memory, nullptr);
    owner = nullptr;
  }
};
thread_local Staging t_staging;

void flush(VkDevice device, VkDeviceMemory memory) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = memory;
  range.size = VK_WHOLE_SIZE;
  VKT_CHECK(vkFlushMappedMemoryRanges(device, 1, &range));
}
void invalidate(VkDevice device, VkDeviceMemory memory) {
  VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  range.memory = memory;
  range.size = VK_WHOLE_SIZE;
  VKT_CHECK(vkInvalidateMappedMemoryRanges(device, 1, &range));
}

}  // namespace

void release_staging_for(Context& c) {
  if (t_staging.owner == &c) t_staging.release();
}

BufferBase::BufferBase(Context& context, size_t bytes) : context_(&context), bytes_(bytes) {
  if (bytes > context.limits().maxStorageBufferRange) {
    throw VulkanError("a buffer of " + std::to_string(bytes) + " bytes exceeds this device's " +
                      "maxStorageBufferRange of " +
                      std::to_string(context.limits().maxStorageBufferRange));
  }
  // Round up to 4 bytes: vkCmdFillBuffer and storage-buffer access work in 32-bit words.
  size_t alloc = (bytes + 3) & ~size_t(3);
  // Indirect: a buffer a kernel writes may hold the workgroup counts of a later dispatch
  // (CommandList::dispatch_indirect).
  VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
  RawBuffer r;
  if (context.use_staging()) {
    r = allocate(context, alloc, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  } else {
    r = allocate(context, alloc, usage, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                 VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    coherent_ = context.memory_flags(r.type) & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VkResult res = vkMapMemory(context.device(), r.memory, 0, VK_WHOLE_SIZE, 0, &mapped_);
    if (res != VK_SUCCESS) {
      vkDestroyBuffer(context.device(), r.buffer, nullptr);
      vkFreeMemory(context.device(), r.memory, nullptr);
      check(res, "vkMapMemory");
    }
  }
  buffer_ = r.buffer;
  memory_ = r.memory;
  id_ = g_next_buffer_id++;
}

BufferBase::~BufferBase() { release(); }

void BufferBase::release() {
  if (!buffer_) return;
  vkDestroyBuffer(context_->device(), buffer_, nullptr);
  vkFreeMemory(context_->device(), memory_, nullptr);
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

BufferBase::BufferBase(BufferBase&& o) noexcept { *this = std::move(o); }

BufferBase& BufferBase::operator=(BufferBase&& o) noexcept {
  if (this != &o) {
    release();
    context_ = o.context_;
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
    bytes_ = o.bytes_;
    id_ = o.id_;
  }
  return *this;
}

void BufferBase::write_bytes(const void* data, size_t bytes, size_t offset) {
  if (offset + bytes > bytes_) throw std::out_of_range("buffer write beyond its end");
  if (bytes == 0) return;
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    if (!coherent_) flush(context_->device(), memory_);
    return;
  }
  t_staging.reserve(*context_, bytes);
  std::memcpy(t_staging.mapped, data, bytes);
  if (!t_staging.coherent) flush(context_->device(), t_staging.raw.memory);
  context_->run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cmd, t_staging.raw.buffer, buffer_, 1, &region);
  });
}

void BufferBase::read_bytes(void* data, size_t bytes, size_t offset) const {
  if (offset + bytes > bytes_) throw std::out_of_range("buffer read beyond its end");
  if (bytes == 0) return;
  if (mapped_) {
    if (!coherent_) invalidate(context_->device(), memory_);
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  t_staging.reserve(*context_, bytes);
  context_->run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cmd, buffer_, t_staging.raw.buffer, 1, &region);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                         &barrier, 0, nullptr, 0, nullptr);
  });
  if (!t_staging.coherent) invalidate(context_->device(), t_staging.raw.memory);
  std::memcpy(data, t_staging.mapped, bytes);
}

void BufferBase::fill_bytes(uint8_t value) {
  if (mapped_) {
    std::memset(mapped_, value, bytes_);
    if (!coherent_) flush(context_->device(), memory_);
    return;
  }
  uint32_t word = value * 0x01010101u;
  context_->run_once(
      [&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, buffer_, 0, VK_WHOLE_SIZE, word); });
}

}  // namespace vkt
