// SPDX-License-Identifier: Apache-2.0
#include "runtime/descriptor_sets.h"

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/vk_loader.h"

namespace vkt {

DescriptorSet::~DescriptorSet() {
  vkFreeDescriptorSets(context_.device(), context_.descriptor_pool(), 1, &set_);
}

DescriptorSetRef DescriptorSetCache::get(std::span<const BufferBase* const> buffers) {
  key_.clear();
  for (const BufferBase* b : buffers) key_.push_back(b->id());
  if (auto it = sets_.find(key_); it != sets_.end()) return it->second;
  if (sets_.size() >= kTrimAbove) trim();
  DescriptorSetRef set = allocate(buffers);
  sets_.emplace(key_, set);
  return set;
}

// Frees the sets only the cache holds; a set a recorded CommandList uses is not touched.
void DescriptorSetCache::trim() {
  std::erase_if(sets_, [](const auto& entry) { return entry.second.use_count() == 1; });
}

DescriptorSetRef DescriptorSetCache::allocate(std::span<const BufferBase* const> buffers) {
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = context_.descriptor_pool();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout_;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VkResult result = vkAllocateDescriptorSets(context_.device(), &ai, &set);
  if (result == VK_ERROR_OUT_OF_POOL_MEMORY || result == VK_ERROR_FRAGMENTED_POOL) {
    trim();  // the pool is shared by every kernel: give back what this one no longer needs
    result = vkAllocateDescriptorSets(context_.device(), &ai, &set);
  }
  check(result, "vkAllocateDescriptorSets");
  auto owned = std::make_shared<const DescriptorSet>(context_, set);
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (size_t i = 0; i < buffers.size(); ++i) {
    infos[i] = {buffers[i]->handle(), 0, VK_WHOLE_SIZE};
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = uint32_t(i);
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &infos[i];
  }
  vkUpdateDescriptorSets(context_.device(), uint32_t(writes.size()), writes.data(), 0, nullptr);
  return owned;
}

}  // namespace vkt
