// SPDX-License-Identifier: Apache-2.0
// saxpy: y = a x + y. The smallest pass: CPU reference and Vulkan side by side, as every pass
// in host/ is laid out. `vkterrain selfcheck` and tests/selfcheck use it.
#pragma once
#include <span>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::selfcheck {

void saxpy_cpu(float a, std::span<const float> x, std::span<float> y);

// Push constants of shaders/saxpy.comp (size checked against the shader when dispatched).
struct SaxpyPush {
  uint32_t n;
  float a;
};
static_assert(sizeof(SaxpyPush) == 8);

void saxpy_vulkan(Context& ctx, float a, std::span<const float> x, std::span<float> y,
                  Profiler* profiler = nullptr);

}  // namespace vkt::selfcheck
