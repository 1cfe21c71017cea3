// SPDX-License-Identifier: Apache-2.0
// reduce_sum: the sum of a float array. CPU reference in double; Vulkan by repeated
// workgroup tree reductions (shaders/reduce_sum.comp) recorded into one command list.
#pragma once
#include <span>

#include "runtime/vkt.h"

namespace vkt::selfcheck {

double reduce_sum_cpu(std::span<const float> values);

struct ReduceSumPush {
  uint32_t n;
};
static_assert(sizeof(ReduceSumPush) == 4);

float reduce_sum_vulkan(Context& ctx, std::span<const float> values, Profiler* profiler = nullptr);

}  // namespace vkt::selfcheck
