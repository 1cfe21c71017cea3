// SPDX-License-Identifier: Apache-2.0
// What `--backend auto` runs per command: Vulkan on GPUs; on CPU-type Vulkan devices (lavapipe)
// the path the benchmarks found faster there (README "Commands", perf/results/auto-backend.md),
// or, for pipeline A's commands, "measured": both paths timed on the first scan
// (host/mrf/auto_path.h; Session::settle_auto reports the outcome).
#pragma once
#include <string>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::cli {

struct AutoChoice {
  std::string command;  // "classify", "features glcm", ...
  std::string backend;  // "vulkan", "cpu" or "measured" (decided by the command, on its input)
  std::string reason;   // the measurement behind it, one line
};

// The backend auto takes for `command` on `device` (a command not in the table: Vulkan).
AutoChoice auto_backend(const std::string& command, const DeviceInfo& device);
// The whole table for one device (`vkterrain devices`).
std::vector<AutoChoice> auto_table(const DeviceInfo& device);

}  // namespace vkt::cli
