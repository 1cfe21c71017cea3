// SPDX-License-Identifier: Apache-2.0
// CommandList: many dispatches recorded into one command buffer, submitted once, resubmittable
// (a whole annealing schedule is one submission). Dependent dispatches are separated by a
// compute-to-compute barrier automatically; call concurrent() before a dispatch that does not
// depend on the one before it to leave that barrier out.
//
//   vkt::CommandList list(ctx);
//   list.begin();
//   list.begin_region("scale");
//   list.dispatch(kernel, {&in, &out}, Push{n, 2.0f}, {n});
//   list.end_region();
//   list.end();
//   list.run(&profiler);   // submit + wait; timings go to the profiler
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "runtime/kernel.h"

namespace vkt {

class Context;
class BufferBase;
class Profiler;

class CommandList {
 public:
  explicit CommandList(Context& context, uint32_t max_timestamps = 4096);
  ~CommandList();
  CommandList(const CommandList&) = delete;
  CommandList& operator=(const CommandList&) = delete;

  void begin();  // starts a new recording (the previous one is discarded)
  void end();

  // Dispatches enough workgroups to cover `elements` invocations.
  template <class Push>
  void dispatch(Kernel& kernel, std::initializer_list<const BufferBase*> buffers, const Push& push,
                Extent elements) {
    check_push<Push>();
    record_dispatch(kernel, buffers, &push, sizeof(Push), kernel.groups_for(elements));
  }
  void dispatch(Kernel& kernel, std::initializer_list<const BufferBase*> buffers, Extent elements) {
    record_dispatch(kernel, buffers, nullptr, 0, kernel.groups_for(elements));
  }
  // Dispatches exactly `groups` workgroups (checked against the device's limits).
  template <class Push>
  void dispatch_groups(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                       const Push& push, Extent groups) {
    check_push<Push>();
    kernel.check_groups(groups);
    record_dispatch(kernel, buffers, &push, sizeof(Push), groups);
  }

  // Dispatches the workgroup counts x, y, z (uint32 each) found at `offset_bytes` of `counts`
  // when the command runs: an earlier dispatch of the list may write them (0 workgroups: the
  // dispatch does nothing). The barrier before it covers that read. The counts must be within
  // the device's limits (not checked: they are not known when recording).
  template <class Push>
  void dispatch_indirect(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                         const Push& push, const BufferBase& counts, size_t offset_bytes) {
    check_push<Push>();
    record_dispatch_indirect(kernel, buffers, &push, sizeof(Push), counts, offset_bytes);
  }

  void concurrent();  // the next dispatch is independent of the previous: no barrier before it
  void barrier();     // compute/transfer writes -> compute/transfer reads and writes
  void copy(const BufferBase& src, BufferBase& dst);
  void fill(BufferBase& dst, uint32_t word);

  // Timestamped regions (nestable). Names repeat freely: the profiler aggregates them.
  void begin_region(std::string_view name);
  void end_region();

  void submit(Profiler* profiler = nullptr);  // returns at once
  void wait();                                // blocks; collects timings into the profiler
  void run(Profiler* profiler = nullptr) {
    submit(profiler);
    wait();
  }

  uint32_t dispatch_count() const { return dispatches_; }
  // Compute/transfer barriers recorded since begin() (the automatic ones and barrier(); not
  // the host-read barrier of end()).
  uint32_t barrier_count() const { return barriers_; }
  // GPU milliseconds from the first to the last timestamp of the last run (0 without regions).
  double last_gpu_ms() const { return last_gpu_ms_; }

 private:
  template <class Push>
  static void check_push() {
    static_assert(std::is_trivially_copyable_v<Push>, "push constants must be a plain struct");
    static_assert(sizeof(Push) <= 128, "push constants are limited to 128 bytes");
  }
  void record_dispatch(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                       const void* push, uint32_t push_bytes, Extent groups);
  void record_dispatch_indirect(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                                const void* push, uint32_t push_bytes, const BufferBase& counts,
                                size_t offset_bytes);
  // The kernel's descriptor set for `buffers`, after checking the push-constant size; the list
  // holds it until the next begin() or its destruction, so resubmitting stays valid.
  VkDescriptorSet checked_set(Kernel& kernel, std::initializer_list<const BufferBase*> buffers,
                              uint32_t push_bytes);
  // Barrier if needed, then pipeline, set and push constants of the next dispatch.
  void bind(Kernel& kernel, VkDescriptorSet set, const void* push, uint32_t push_bytes);
  void before_command();
  void collect_timestamps();

  struct Region {
    std::string name;
    uint32_t begin_query, end_query;
  };

  Context& context_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  uint32_t max_timestamps_;
  uint32_t used_timestamps_ = 0;
  // The recording's regions are the first region_count_; the entries after them keep their
  // names' storage, so that re-recording the same regions allocates nothing.
  std::vector<Region> regions_;
  size_t region_count_ = 0;
  std::vector<uint64_t> ticks_;              // collect_timestamps()'s, reused
  std::vector<DescriptorSetRef> held_sets_;  // every set the current recording binds
  std::vector<size_t> open_regions_;
  bool recording_ = false, recorded_ = false, in_flight_ = false;
  bool pending_writes_ = false, skip_barrier_ = false;
  uint32_t dispatches_ = 0, barriers_ = 0;
  Profiler* profiler_ = nullptr;
  double submit_ms_ = 0, last_gpu_ms_ = 0;
};

}  // namespace vkt
