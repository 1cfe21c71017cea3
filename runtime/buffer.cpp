// SPDX-License-Identifier: Apache-2.0
#include "runtime/buffer.h"

#include <atomic>
#include <utility>

#include "runtime/context.h"
#include "runtime/device_memory.h"
#include "runtime/error.h"
#include "runtime/staging_buffer.h"
#include "runtime/vk_loader.h"

namespace vkt {
namespace {
std::atomic<uint64_t> g_next_buffer_id{1};
}  // namespace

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
    r = allocate_raw_buffer(context, alloc, usage, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  } else {
    r = allocate_raw_buffer(
        context, alloc, usage, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
        VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    coherent_ = context.memory_flags(r.type) & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VkResult res = vkMapMemory(context.device(), r.memory, 0, VK_WHOLE_SIZE, 0, &mapped_);
    if (res != VK_SUCCESS) {
      destroy_raw_buffer(context.device(), r);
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
    if (!coherent_) flush_memory(context_->device(), memory_);
    return;
  }
  StagingBuffer& staging = context_->staging();
  staging.reserve(bytes);
  staging.write(data, bytes);
  context_->run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, offset, bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), buffer_, 1, &region);
  });
}

void BufferBase::read_bytes(void* data, size_t bytes, size_t offset) const {
  if (offset + bytes > bytes_) throw std::out_of_range("buffer read beyond its end");
  if (bytes == 0) return;
  if (mapped_) {
    if (!coherent_) invalidate_memory(context_->device(), memory_);
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return;
  }
  StagingBuffer& staging = context_->staging();
  staging.reserve(bytes);
  context_->run_once([&](VkCommandBuffer cmd) {
    VkBufferCopy region{offset, 0, bytes};
    vkCmdCopyBuffer(cmd, buffer_, staging.handle(), 1, &region);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                         &barrier, 0, nullptr, 0, nullptr);
  });
  staging.read(data, bytes);
}

void BufferBase::fill_bytes(uint8_t value) {
  if (mapped_) {
    std::memset(mapped_, value, bytes_);
    if (!coherent_) flush_memory(context_->device(), memory_);
    return;
  }
  uint32_t word = value * 0x01010101u;
  context_->run_once(
      [&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, buffer_, 0, VK_WHOLE_SIZE, word); });
}

}  // namespace vkt
