// SPDX-License-Identifier: Apache-2.0
#include "runtime/command_list.h"

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/error.h"
#include "runtime/profiler.h"
#include "runtime/vk_loader.h"

namespace vkt {

CommandList::CommandList(Context& context, uint32_t max_timestamps)
    : context_(context), max_timestamps_(max_timestamps) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = context.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VKT_CHECK(vkAllocateCommandBuffers(context.device(), &ai, &cmd_));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VKT_CHECK(vkCreateFence(context.device(), &fi, nullptr, &fence_));
  if (context.timestamp_valid_bits() > 0 && max_timestamps > 0) {
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = max_timestamps;
    VKT_CHECK(vkCreateQueryPool(context.device(), &qi, nullptr, &queries_));
  }
}

CommandList::~CommandList() {
  if (in_flight_) vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, UINT64_MAX);
  if (queries_) vkDestroyQueryPool(context_.device(), queries_, nullptr);
  vkDestroyFence(context_.device(), fence_, nullptr);
  vkFreeCommandBuffers(context_.device(), context_.command_pool(), 1, &cmd_);
}

void CommandList::begin() {
  if (in_flight_) wait();
  VKT_CHECK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VKT_CHECK(vkBeginCommandBuffer(cmd_, &bi));
  // Queries are reset inside the command buffer, so every (re)submission starts clean.
  if (queries_) vkCmdResetQueryPool(cmd_, queries_, 0, max_timestamps_);
  used_timestamps_ = 0;
  region_count_ = 0;
  open_regions_.clear();
  held_sets_.clear();  // the old recording is gone (the wait above made sure it finished)
  dispatches_ = barriers_ = 0;
  pending_writes_ = skip_barrier_ = false;
  recording_ = true;
  recorded_ = false;
}

void CommandList::end() {
  if (!recording_) throw VulkanError("CommandList::end without begin");
  if (!open_regions_.empty())
    throw VulkanError("region '" + regions_[open_regions_.back()].name + "' not ended");
  // Make the last writes visible to the host after the fence.
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
  VKT_CHECK(vkEndCommandBuffer(cmd_));
  recording_ = false;
  recorded_ = true;
}

void CommandList::before_command() {
  if (!recording_) throw VulkanError("CommandList: record between begin() and end()");
  if (pending_writes_ && !skip_barrier_) barrier();
  skip_barrier_ = false;
  pending_writes_ = true;
}

VkDescriptorSet CommandList::checked_set(Kernel& kernel,
                                         std::initializer_list<const BufferBase*> buffers,
                                         uint32_t push_bytes) {
  if (push_bytes != kernel.push_constant_bytes()) {
    throw VulkanError(kernel.name() + ": shader expects " +
                      std::to_string(kernel.push_constant_bytes()) +
                      " push-constant bytes, the caller gave " + std::to_string(push_bytes));
  }
  DescriptorSetRef set =
      kernel.descriptor_set(std::span<const BufferBase* const>(buffers.begin(), buffers.size()));
  if (held_sets_.empty() || held_sets_.back() != set) held_sets_.push_back(set);
  return set->handle();
}

void CommandList::bind(Kernel& kernel, VkDescriptorSet set, const void* push, uint32_t push_bytes) {
  before_command();
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.pipeline());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1, &set, 0,
                          nullptr);
  if (push_bytes)
    vkCmdPushConstants(cmd_, kernel.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  ++dispatches_;
}

void CommandList::record_dispatch(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                                  const void* push, uint32_t push_bytes, Extent groups) {
  VkDescriptorSet set = checked_set(kernel, buffers, push_bytes);
  if (groups.x == 0 || groups.y == 0 || groups.z == 0) return;  // nothing to do, no barrier
  bind(kernel, set, push, push_bytes);
  vkCmdDispatch(cmd_, groups.x, groups.y, groups.z);
}

void CommandList::record_dispatch_indirect(Kernel& kernel,
                                           std::initializer_list<const BufferBase*> buffers,
                                           const void* push, uint32_t push_bytes,
                                           const BufferBase& counts, size_t offset_bytes) {
  VkDescriptorSet set = checked_set(kernel, buffers, push_bytes);
  if (offset_bytes % 4 != 0 || offset_bytes + 12 > counts.bytes()) {
    throw VulkanError(kernel.name() + ": indirect workgroup counts at byte " +
                      std::to_string(offset_bytes) + " do not fit a " +
                      std::to_string(counts.bytes()) + "-byte buffer on a 4-byte boundary");
  }
  bind(kernel, set, push, push_bytes);
  vkCmdDispatchIndirect(cmd_, counts.handle(), offset_bytes);
}

void CommandList::concurrent() { skip_barrier_ = true; }

void CommandList::barrier() {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                    VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT |
                    VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  VkPipelineStageFlags stages =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  // The indirect stage too: a dispatch_indirect reads its counts there, before its shader runs.
  vkCmdPipelineBarrier(cmd_, stages, stages | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1, &b, 0,
                       nullptr, 0, nullptr);
  ++barriers_;
  pending_writes_ = false;
}

void CommandList::copy(const BufferBase& src, BufferBase& dst) {
  if (dst.bytes() < src.bytes())
    throw VulkanError("CommandList::copy: destination smaller than source");
  before_command();
  VkBufferCopy region{0, 0, src.bytes()};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
}

void CommandList::fill(BufferBase& dst, uint32_t word) {
  before_command();
  vkCmdFillBuffer(cmd_, dst.handle(), 0, VK_WHOLE_SIZE, word);
}

void CommandList::begin_region(std::string_view name) {
  if (!recording_) throw VulkanError("CommandList: record between begin() and end()");
  open_regions_.push_back(region_count_);
  if (region_count_ == regions_.size()) regions_.emplace_back();
  Region& r = regions_[region_count_++];
  r.name.assign(name);  // within the old name's capacity: no allocation
  r.begin_query = r.end_query = UINT32_MAX;
  if (!queries_) return;
  if (used_timestamps_ + 2 > max_timestamps_) {
    throw VulkanError("CommandList: more than " + std::to_string(max_timestamps_ / 2) +
                      " timed regions in one recording");
  }
  r.begin_query = used_timestamps_++;
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, r.begin_query);
}

void CommandList::end_region() {
  if (open_regions_.empty()) throw VulkanError("CommandList::end_region without begin_region");
  Region& r = regions_[open_regions_.back()];
  open_regions_.pop_back();
  if (!queries_ || r.begin_query == UINT32_MAX) return;
  r.end_query = used_timestamps_++;
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, r.end_query);
}

void CommandList::submit(Profiler* profiler) {
  if (!recorded_) throw VulkanError("CommandList::submit before end()");
  if (in_flight_) wait();
  profiler_ = profiler;
  submit_ms_ = profiler ? profiler->now_ms() : 0;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  VKT_CHECK(vkResetFences(context_.device(), 1, &fence_));
  VKT_CHECK(vkQueueSubmit(context_.queue(), 1, &si, fence_));
  in_flight_ = true;
}

void CommandList::wait() {
  if (!in_flight_) return;
  VKT_CHECK(vkWaitForFences(context_.device(), 1, &fence_, VK_TRUE, UINT64_MAX));
  in_flight_ = false;
  collect_timestamps();
}

void CommandList::collect_timestamps() {
  last_gpu_ms_ = 0;
  if (!queries_ || used_timestamps_ == 0) return;
  std::vector<uint64_t>& ticks = ticks_;
  ticks.resize(used_timestamps_);
  VKT_CHECK(vkGetQueryPoolResults(context_.device(), queries_, 0, used_timestamps_,
                                  ticks.size() * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                  VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  uint32_t bits = context_.timestamp_valid_bits();
  uint64_t mask = bits >= 64 ? ~uint64_t(0) : ((uint64_t(1) << bits) - 1);
  for (auto& t : ticks) t &= mask;
  double ns_per_tick = double(context_.info().timestamp_period_ns);
  auto ms_between = [&](uint64_t a, uint64_t b) {
    uint64_t d = (b - a) & mask;  // wraps correctly within the valid bits
    return double(d) * ns_per_tick * 1e-6;
  };
  uint64_t first = ticks.front();
  last_gpu_ms_ = ms_between(first, ticks.back());
  if (!profiler_) return;
  for (size_t k = 0; k < region_count_; ++k) {
    const Region& r = regions_[k];
    if (r.begin_query == UINT32_MAX || r.end_query == UINT32_MAX) continue;
    profiler_->record(r.name, submit_ms_ + ms_between(first, ticks[r.begin_query]),
                      ms_between(ticks[r.begin_query], ticks[r.end_query]), "gpu");
  }
}

}  // namespace vkt
