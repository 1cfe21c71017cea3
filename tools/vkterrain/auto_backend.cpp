// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/auto_backend.h"

namespace vkt::cli {
namespace {

// Commands that run faster on the CPU backend than on a CPU-type Vulkan device, with the
// side-by-side measurement (perf/auto_backend.sh regenerates them: perf/results/auto-backend.md).
// Pipeline A's commands are not in it: which path wins there depends on the model's schedule,
// so they measure both on their first scan (kMeasured, host/mrf/auto_path.h). Everything else
// stays on Vulkan, and every command on a GPU.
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
    // Whole commands, process start to exit (perf/results/auto-backend.md): on lavapipe the
    // context and pipeline set-up outweighs the faster kernels at these sizes.
    {"features psd", "4096 x 512 profiles in one call, end to end: CPU 1.14 s, llvmpipe 3.57 s"},
    {"features iri", "a batch of 2000 x 2000 samples, end to end: CPU 0.71 s, llvmpipe 1.39 s"},
    {"classifier predict",
     "PNN of 2000 training rows on 5000 x 20, end to end: CPU 1.19 s, llvmpipe 1.90 s"},
    {"fuse", "a 1-minute drive (fixed SVM), end to end: CPU 3.2 s, llvmpipe 6.8 s"},
    {"striper", "20 samples a class, end to end: CPU 10.4 s, llvmpipe 64.5 s"},
};

// Pipeline A: the classifier's two paths timed on the first scan (AutoPathClassifier).
constexpr const char* kMeasured[] = {"classify", "demo", "bench scans"};

}  // namespace

AutoChoice auto_backend(const std::string& command, const DeviceInfo& device) {
  if (device.type == "cpu") {
    for (const char* m : kMeasured)
      if (command == m) return {command, "measured", "measured on the first scan"};
    for (const Row& r : kCpuFaster)
      if (command == r.command) return {command, "cpu", r.reason};
  }
  return {command, "vulkan",
          device.type == "cpu" ? "Vulkan is faster or as fast here on llvmpipe" : "a GPU"};
}

std::vector<AutoChoice> auto_table(const DeviceInfo& device) {
  std::vector<AutoChoice> t;
  for (const Row& r : kCpuFaster) t.push_back(auto_backend(r.command, device));
  for (const char* m : kMeasured) t.push_back(auto_backend(m, device));
  return t;
}

}  // namespace vkt::cli
