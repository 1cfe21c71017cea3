// SPDX-License-Identifier: Apache-2.0
#include "runtime/staging_buffer.h"

#include <cstring>

#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {

StagingBuffer::~StagingBuffer() { release(); }

void StagingBuffer::reserve(size_t need) {
  if (bytes_ >= need) return;
  release();
  size_t size = 1 << 16;
  while (size < need) size *= 2;
  raw_ = allocate_raw_buffer(
      context_, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
  coherent_ = context_.memory_flags(raw_.type) & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  try {
    VKT_CHECK(vkMapMemory(context_.device(), raw_.memory, 0, VK_WHOLE_SIZE, 0, &mapped_));
  } catch (...) {
    destroy_raw_buffer(context_.device(), raw_);
    throw;
  }
  bytes_ = size;
}

void StagingBuffer::write(const void* data, size_t bytes) {
  std::memcpy(mapped_, data, bytes);
  if (!coherent_) flush_memory(context_.device(), raw_.memory);
}

void StagingBuffer::read(void* data, size_t bytes) {
  if (!coherent_) invalidate_memory(context_.device(), raw_.memory);
  std::memcpy(data, mapped_, bytes);
}

void StagingBuffer::release() {
  destroy_raw_buffer(context_.device(), raw_);  // unmapped with its memory
  bytes_ = 0;
  mapped_ = nullptr;
}

}  // namespace vkt
