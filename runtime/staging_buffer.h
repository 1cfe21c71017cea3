// SPDX-License-Identifier: Apache-2.0
// The context's staging buffer: host-visible memory that uploads and downloads of device-local
// buffers (discrete GPUs, or VKTERRAIN_FORCE_STAGING=1) copy through. The Context owns one,
// grown on demand and reused, and frees it before its device goes away.
#pragma once
#include <vulkan/vulkan.h>

#include <cstddef>

#include "runtime/device_memory.h"

namespace vkt {

class Context;

class StagingBuffer {
 public:
  explicit StagingBuffer(Context& context) : context_(context) {}
  ~StagingBuffer();
  StagingBuffer(const StagingBuffer&) = delete;
  StagingBuffer& operator=(const StagingBuffer&) = delete;

  // Makes room for `bytes` (a power of two from 64 KiB; the old contents are not kept).
  void reserve(size_t bytes);
  VkBuffer handle() const { return raw_.buffer; }
  size_t bytes() const { return bytes_; }
  // Host writes before a device read, and device writes before a host read.
  void write(const void* data, size_t bytes);
  void read(void* data, size_t bytes);

 private:
  void release();
  Context& context_;
  RawBuffer raw_;
  size_t bytes_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
};

}  // namespace vkt
