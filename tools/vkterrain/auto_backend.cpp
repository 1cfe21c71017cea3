// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/auto_backend.h"

namespace vkt::cli {
namespace {

// Commands that run faster on the CPU backend than on a CPU-type Vulkan device, with the
// side-by-side measurement (llvmpipe on the 2-core VM: perf/results/bench_texture.md and
// bench_classify.md; the cell features and scan to labels in the history of bench_grid.md and
// bench_mrf.md in git). Everything else stays on Vulkan: there llvmpipe was measured faster
// (scan to labels: Vulkan 40-127 ms against the CPU path's 148-152 ms; PNN 17 ms against
// 548 ms; SVM prediction 9.6x libsvm), and every command on a GPU.
struct Row {
  const char* command;
  const char* reason;
};
constexpr Row kCpuFaster[] = {
    {"features cells",
     "binning + cell features of 200 x 200 cells: CPU reference 2.21 ms, llvmpipe 4.98 ms"},
    {"train", "cell features of each training scan: CPU reference 2.21 ms, llvmpipe 4.98 ms"},
    {"features glcm",
     "GLCM + 20 features of 640 x 480 at 256 / 32 levels: CPU reference 5.06 / 0.95 ms, "
     "llvmpipe 7.07 / 2.00 ms"},
};

}  // namespace

AutoChoice auto_backend(const std::string& command, const DeviceInfo& device) {
  if (device.type == "cpu") {
    for (const Row& r : kCpuFaster)
      if (command == r.command) return {command, "cpu", r.reason};
  }
  return {command, "vulkan",
          device.type == "cpu" ? "Vulkan is faster or as fast here on llvmpipe" : "a GPU"};
}

std::vector<AutoChoice> auto_table(const DeviceInfo& device) {
  std::vector<AutoChoice> t;
  for (const Row& r : kCpuFaster) t.push_back(auto_backend(r.command, device));
  return t;
}

}  // namespace vkt::cli
