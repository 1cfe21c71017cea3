// SPDX-License-Identifier: Apache-2.0
// Buffer<T>: a typed storage buffer. On CPU and unified-memory devices (lavapipe, integrated
// GPUs) the memory is mapped directly; on discrete GPUs it is device-local and uploads and
// downloads go through the context's staging buffer (Context::staging).
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkt {

class Context;

class BufferBase {
 public:
  BufferBase(Context& context, size_t bytes);
  ~BufferBase();
  BufferBase(BufferBase&& other) noexcept;
  BufferBase& operator=(BufferBase&& other) noexcept;
  BufferBase(const BufferBase&) = delete;
  BufferBase& operator=(const BufferBase&) = delete;

  VkBuffer handle() const { return buffer_; }
  size_t bytes() const { return bytes_; }
  uint64_t id() const { return id_; }  // unique per allocation (descriptor caches key on it)
  Context& context() const { return *context_; }

  void write_bytes(const void* data, size_t bytes, size_t offset = 0);
  void read_bytes(void* data, size_t bytes, size_t offset = 0) const;
  // Fills every byte with `value` (tests poison outputs so an unwritten element fails).
  void fill_bytes(uint8_t value);

 private:
  void release();
  Context* context_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  void* mapped_ = nullptr;  // null when staging is used
  bool coherent_ = true;
  size_t bytes_ = 0;
  uint64_t id_ = 0;
};

template <class T>
class Buffer : public BufferBase {
 public:
  // A buffer of `count` elements (at least one element is allocated, so empty inputs work).
  Buffer(Context& context, size_t count)
      : BufferBase(context, (count ? count : 1) * sizeof(T)), count_(count) {}
  Buffer(Context& context, std::span<const T> data) : Buffer(context, data.size()) { upload(data); }

  size_t size() const { return count_; }

  void upload(std::span<const T> data, size_t first = 0) {
    check_range(first, data.size());
    write_bytes(data.data(), data.size() * sizeof(T), first * sizeof(T));
  }
  void upload(const std::vector<T>& data, size_t first = 0) {
    upload(std::span<const T>(data), first);
  }
  void download(std::span<T> out, size_t first = 0) const {
    check_range(first, out.size());
    read_bytes(out.data(), out.size() * sizeof(T), first * sizeof(T));
  }
  std::vector<T> download() const {
    std::vector<T> out(count_);
    download(std::span<T>(out));
    return out;
  }

 private:
  void check_range(size_t first, size_t n) const {
    if (first + n > count_) {
      throw std::out_of_range("buffer access [" + std::to_string(first) + ", " +
                              std::to_string(first + n) + ") beyond " + std::to_string(count_) +
                              " elements");
    }
  }
  size_t count_;
};

}  // namespace vkt
