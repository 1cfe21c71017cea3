// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   saxpy  y = a x + y
#include "host/selfcheck/saxpy.h"

#include <cmath>
#include <stdexcept>

namespace vkt::selfcheck {

void saxpy_cpu(float a, std::span<const float> x, std::span<float> y) {
  if (x.size() != y.size()) throw std::invalid_argument("saxpy: x and y differ in length");
  for (size_t i = 0; i < x.size(); ++i) y[i] = a * x[i] + y[i];
}

void saxpy_vulkan(Context& ctx, float a, std::span<const float> x, std::span<float> y,
                  Profiler* profiler) {
  if (x.size() != y.size()) throw std::invalid_argument("saxpy: x and y differ in length");
  Buffer<float> bx(ctx, x), by(ctx, std::span<const float>(y.data(), y.size()));
  Kernel kernel(ctx, "saxpy", {256, 1, 1});
  CommandList list(ctx);
  list.begin();
  list.begin_region("saxpy");
  list.dispatch(kernel, {&bx, &by}, SaxpyPush{uint32_t(x.size()), a}, {uint32_t(x.size())});
  list.end_region();
  list.end();
  list.run(profiler);
  by.download(y);
}

}  // namespace vkt::selfcheck
