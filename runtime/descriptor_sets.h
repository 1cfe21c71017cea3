// SPDX-License-Identifier: Apache-2.0
// Descriptor sets of one kernel, cached per combination of buffers. A recorded CommandList can
// be resubmitted any number of times, so the sets it binds must outlive the recording: the list
// holds a shared reference to each set it records, and the cache, when it trims itself, frees
// only the sets that nobody else holds. A set is returned to the context's pool when its last
// holder lets go.
#pragma once
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

namespace vkt {

class Context;
class BufferBase;

// One allocated descriptor set; freed to the context's pool on destruction.
class DescriptorSet {
 public:
  DescriptorSet(Context& context, VkDescriptorSet set) : context_(context), set_(set) {}
  ~DescriptorSet();
  DescriptorSet(const DescriptorSet&) = delete;
  DescriptorSet& operator=(const DescriptorSet&) = delete;
  VkDescriptorSet handle() const { return set_; }

 private:
  Context& context_;
  VkDescriptorSet set_;
};
using DescriptorSetRef = std::shared_ptr<const DescriptorSet>;

class DescriptorSetCache {
 public:
  // Above this many cached sets, the ones no CommandList holds are freed (the buffers of
  // finished frames are gone anyway); held ones stay however many there are.
  static constexpr size_t kTrimAbove = 256;

  DescriptorSetCache(Context& context, VkDescriptorSetLayout layout)
      : context_(context), layout_(layout) {}

  // The set binding `buffers` to bindings 0..n-1, allocated and written on first use.
  DescriptorSetRef get(std::span<const BufferBase* const> buffers);
  size_t size() const { return sets_.size(); }

 private:
  void trim();
  DescriptorSetRef allocate(std::span<const BufferBase* const> buffers);

  Context& context_;
  VkDescriptorSetLayout layout_;
  std::map<std::vector<uint64_t>, DescriptorSetRef> sets_;
  std::vector<uint64_t> key_;  // get()'s lookup key, reused: a hit allocates nothing
};

}  // namespace vkt
