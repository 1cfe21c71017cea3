// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   reduce_sum  one level of a parallel sum
#include "host/selfcheck/reduce_sum.h"

#include <utility>

namespace vkt::selfcheck {

double reduce_sum_cpu(std::span<const float> values) {
  double s = 0;
  for (float v : values) s += v;
  return s;
}

float reduce_sum_vulkan(Context& ctx, std::span<const float> values, Profiler* profiler) {
  if (values.empty()) return 0.0f;
  constexpr uint32_t kLocal = 256, kPerGroup = 2 * kLocal;
  uint32_t n = uint32_t(values.size());
  Buffer<float> a(ctx, values);
  Buffer<float> b(ctx, (n + kPerGroup - 1) / kPerGroup);
  Kernel kernel(ctx, "reduce_sum", {kLocal, 1, 1});
  CommandList list(ctx);
  list.begin();
  list.begin_region("reduce_sum");
  // Ping-pong between a and b; each level shrinks n by 2 * local size.
  Buffer<float>* src = &a;
  Buffer<float>* dst = &b;
  while (true) {
    uint32_t groups = (n + kPerGroup - 1) / kPerGroup;
    list.dispatch_groups(kernel, {src, dst}, ReduceSumPush{n}, {groups});
    n = groups;
    std::swap(src, dst);
    if (n == 1) break;
  }
  list.end_region();
  list.end();
  list.run(profiler);
  float result = 0;
  src->download(std::span<float>(&result, 1));
  return result;
}

}  // namespace vkt::selfcheck
