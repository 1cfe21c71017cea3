// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/cli_common.h"

#include <cstdio>
#include <iostream>
#include <optional>
#include <vector>

#include "tools/vkterrain/auto_backend.h"

namespace vkt::cli {

void warn(const std::string& message) {
  std::fprintf(stderr, "vkterrain: warning: %s\n", message.c_str());
}

void add_common_options(CLI::App* command, CommonOptions& o, bool with_backend) {
  o.command = command->get_name();
  for (CLI::App* p = command->get_parent(); p && p->get_parent(); p = p->get_parent())
    o.command = p->get_name() + " " + o.command;
  if (with_backend) {
    command
        ->add_option("--backend", o.backend,
                     "auto (Vulkan, else CPU with a warning), vulkan or cpu")
        ->check(CLI::IsMember({"auto", "vulkan", "cpu"}))
        ->capture_default_str();
    command->add_option("--device", o.device,
                        "Vulkan device index (see `vkterrain devices`); "
                        "default: VKTERRAIN_DEVICE or the best device");
  }
  command->add_flag("--profile", o.profile, "per-pass timing table on stderr");
  command->add_option("--trace", o.trace, "write a Chrome trace (opens in Perfetto) to this file");
  command->add_flag("--json", o.json, "print one JSON object on stdout");
}

namespace {

// The device a context would open, described through a throw-away instance: much cheaper than a
// context (no device, no pipeline cache), which a command auto sends to the CPU then never makes.
std::optional<DeviceInfo> device_to_open(int option) {
  try {
    int chosen = -1;
    std::vector<DeviceInfo> list = Context::list_devices(&chosen);
    const int index = option >= 0 ? option : chosen;
    if (index >= 0 && index < int(list.size())) return list[size_t(index)];
  } catch (const VulkanError&) {
    // no loader, driver or device: choose_backend says so and falls back
  }
  return std::nullopt;
}

}  // namespace

Session::Session(const CommonOptions& options, bool needs_backend, size_t scans)
    : options_(options) {
  if (!needs_backend) {
    choice_.backend = "cpu";
    choice_.device = "cpu";
    return;
  }
  if (options.backend == "auto") {
    if (auto d = device_to_open(options.device)) {
      AutoChoice a = auto_backend(options.command, *d);
      if (a.backend == "measured" && scans == 1) a = {a.command, "cpu", mrf::kOneScanReason};
      if (a.backend == "cpu") {
        choice_.backend = "cpu";
        choice_.device = "cpu";
        auto_json_ = {{"choice", "cpu"}, {"reason", a.reason}, {"measured", false}};
        return;
      }
    }
  }
  ContextOptions co;
  co.device = options.device;
  choice_ = choose_backend(parse_backend(options.backend), co, warn);
  if (options.backend == "auto" && choice_.context) {
    AutoChoice a = auto_backend(options.command, choice_.context->info());
    auto_measured_ = a.backend == "measured";
    auto_json_ = {{"choice", a.backend}, {"reason", a.reason}};
  }
}

void Session::settle_auto(const mrf::PathChoice& c) {
  if (!auto_measured_) return;  // a forced backend, a GPU or no Vulkan: said already
  auto_json_ = {{"choice", c.choice}, {"reason", c.reason}, {"measured", c.measured}};
  if (c.cpu_ms >= 0) auto_json_["cpu_ms"] = c.cpu_ms;
  if (c.vulkan_ms >= 0) auto_json_["vulkan_ms"] = c.vulkan_ms;
  if (c.vulkan_setup_ms >= 0) auto_json_["vulkan_setup_ms"] = c.vulkan_setup_ms;
  if (c.choice == "cpu") {
    choice_.backend = "cpu";
    choice_.device = "cpu";
  }
}

void Session::finish(nlohmann::json result) {
  result["backend"] = choice_.backend;
  result["device"] = choice_.device;
  result["total_ms"] = profiler_.now_ms();
  if (!auto_json_.empty()) result["auto"] = auto_json_;
  if (options_.profile) {
    result["passes"] = profiler_.passes_json();
    profiler_.print_table(std::cerr);
  }
  if (!options_.trace.empty()) profiler_.write_trace(options_.trace);
  if (options_.json) std::cout << result.dump(2) << std::endl;
}

}  // namespace vkt::cli
