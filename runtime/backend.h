// SPDX-License-Identifier: Apache-2.0
// Backend choice shared by every command: auto (Vulkan if it works, else the CPU with a
// warning), vulkan (fail with one line if it does not work) or cpu.
#pragma once
#include <memory>
#include <string>

#include "runtime/context.h"

namespace vkt {

enum class Backend { Auto, Vulkan, Cpu };

// "auto", "vulkan" or "cpu"; throws std::invalid_argument otherwise.
Backend parse_backend(const std::string& name);

struct BackendChoice {
  std::unique_ptr<Context> context;  // null: run on the CPU
  std::string backend;               // "vulkan" or "cpu"
  std::string device;                // device name, or "cpu"
  bool vulkan() const { return context != nullptr; }
};

// `warn` receives the one-line fallback warning for Backend::Auto.
BackendChoice choose_backend(Backend requested, const ContextOptions& options = {},
                             void (*warn)(const std::string&) = nullptr);

}  // namespace vkt
