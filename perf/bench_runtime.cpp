// SPDX-License-Identifier: Apache-2.0
// Cost of the runtime itself on the current device (VK_ICD_FILENAMES picks lavapipe here):
//   BM_CommandListDispatch/N  N empty dispatches (with barriers) in one CommandList, recorded,
//                             submitted once and waited for; time per dispatch reported.
//   BM_BareVulkanDispatch/N   the same commands written against raw Vulkan, the baseline the
//                             runtime must stay within 1.25x of.
//   BM_SubmitAndWait          one submit-and-wait of a recorded one-dispatch list.
// Run: build/bin/bench_runtime --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>

#include "runtime/vk_loader.h"
#include "runtime/vkt.h"

namespace {

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

void BM_CommandListDispatch(benchmark::State& state) {
  auto& ctx = context();
  vkt::Buffer<uint32_t> data(ctx, 64);
  vkt::Kernel kernel(ctx, "empty", {64, 1, 1});
  vkt::CommandList list(ctx);
  const int n = int(state.range(0));
  for (auto _ : state) {
    list.begin();
    for (int i = 0; i < n; ++i) list.dispatch(kernel, {&data}, {64});
    list.end();
    list.run();
  }
  state.counters["us_per_dispatch"] =
      benchmark::Counter(double(n) * double(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_CommandListDispatch)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

// Raw Vulkan: the commands CommandList records, without the runtime's bookkeeping.
void BM_BareVulkanDispatch(benchmark::State& state) {
  auto& ctx = context();
  vkt::Buffer<uint32_t> data(ctx, 64);
  vkt::Kernel kernel(ctx, "empty", {64, 1, 1});  // pipeline creation is not what is timed
  const vkt::BufferBase* buffers[] = {&data};
  vkt::DescriptorSetRef set_ref = kernel.descriptor_set(buffers);
  VkDescriptorSet set = set_ref->handle();
  VkDevice dev = ctx.device();
  VkCommandBuffer cmd;
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.command_pool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  vkAllocateCommandBuffers(dev, &ai, &cmd);
  VkFence fence;
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  vkCreateFence(dev, &fi, nullptr, &fence);
  const int n = int(state.range(0));
  for (auto _ : state) {
    vkResetCommandBuffer(cmd, 0);
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    vkBeginCommandBuffer(cmd, &bi);
    for (int i = 0; i < n; ++i) {
      if (i > 0) {
        VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                             VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &b, 0, nullptr, 0,
                             nullptr);
      }
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.pipeline());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1, &set, 0,
                              nullptr);
      vkCmdDispatch(cmd, 1, 1, 1);
    }
    vkEndCommandBuffer(cmd);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    vkResetFences(dev, 1, &fence);
    vkQueueSubmit(ctx.queue(), 1, &si, fence);
    vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX);
  }
  vkDestroyFence(dev, fence, nullptr);
  vkFreeCommandBuffers(dev, ctx.command_pool(), 1, &cmd);
  state.counters["us_per_dispatch"] =
      benchmark::Counter(double(n) * double(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_BareVulkanDispatch)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SubmitAndWait(benchmark::State& state) {
  auto& ctx = context();
  vkt::Buffer<uint32_t> data(ctx, 64);
  vkt::Kernel kernel(ctx, "empty", {64, 1, 1});
  vkt::CommandList list(ctx);
  list.begin();
  list.dispatch(kernel, {&data}, {64});
  list.end();
  for (auto _ : state) list.run();
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_SubmitAndWait)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
