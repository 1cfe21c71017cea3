// SPDX-License-Identifier: Apache-2.0
#include "runtime/backend.h"

#include <cstdio>
#include <stdexcept>

#include "runtime/error.h"

namespace vkt {

Backend parse_backend(const std::string& name) {
  if (name == "auto") return Backend::Auto;
  if (name == "vulkan") return Backend::Vulkan;
  if (name == "cpu") return Backend::Cpu;
  throw std::invalid_argument("unknown backend '" + name + "' (auto, vulkan or cpu)");
}

BackendChoice choose_backend(Backend requested, const ContextOptions& options,
                             void (*warn)(const std::string&)) {
  BackendChoice choice;
  if (requested != Backend::Cpu) {
    try {
      choice.context = std::make_unique<Context>(options);
      choice.backend = "vulkan";
      choice.device = choice.context->info().name;
      return choice;
    } catch (const VulkanError& e) {
      if (requested == Backend::Vulkan) throw;
      std::string msg = std::string(e.what()) + "; falling back to the CPU backend";
      if (warn)
        warn(msg);
      else
        std::fprintf(stderr, "vkterrain: warning: %s\n", msg.c_str());
    }
  }
  choice.backend = "cpu";
  choice.device = "cpu";
  return choice;
}

}  // namespace vkt
