// SPDX-License-Identifier: Apache-2.0
// vkterrain devices: every Vulkan device, the one that would be used marked with '*'.
// vkterrain selfcheck: a map kernel and a reduction on the chosen backend, checked against
// the CPU reference (the quick start's first check that Vulkan works here).
#include <cmath>
#include <cstdio>
#include <vector>

#include "host/common/random.h"
#include "host/selfcheck/reduce_sum.h"
#include "host/selfcheck/saxpy.h"
#include "tools/vkterrain/auto_backend.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

// What --backend auto runs on this device, per command that differs from Vulkan.
nlohmann::json auto_json(const DeviceInfo& d) {
  nlohmann::json a = nlohmann::json::object();
  for (const AutoChoice& c : auto_table(d)) a[c.command] = c.backend;
  a["other commands"] = "vulkan";
  return a;
}

nlohmann::json device_json(const DeviceInfo& d, bool chosen) {
  return {{"index", d.index},
          {"name", d.name},
          {"type", d.type},
          {"driver", d.driver},
          {"api_version", d.api_version},
          {"subgroup_size", d.subgroup_size},
          {"subgroup_operations", subgroup_operation_names(d.subgroup_operations)},
          {"shared_memory_bytes", d.shared_memory_bytes},
          {"timestamps", d.timestamps},
          {"paths", d.paths},
          {"auto", auto_json(d)},
          {"chosen", chosen}};
}

void run_devices(const CommonOptions& o) {
  Session session(o, false);
  int chosen = -1;
  auto devices = Context::list_devices(&chosen);
  if (o.device >= 0) chosen = o.device;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : devices) list.push_back(device_json(d, d.index == chosen));
  if (!o.json) {
    std::printf("  %-3s %-40s %-10s %-8s %-9s %-10s %s\n", "#", "name", "type", "subgroup",
                "shared KiB", "timestamps", "driver");
    for (const auto& d : devices) {
      std::printf("%c %-3d %-40s %-10s %-8u %-10u %-10s %s\n", d.index == chosen ? '*' : ' ',
                  d.index, d.name.c_str(), d.type.c_str(), d.subgroup_size,
                  d.shared_memory_bytes / 1024, d.timestamps ? "yes" : "no", d.driver.c_str());
    }
    for (const auto& d : devices) {
      if (d.index != chosen) continue;
      std::string cpu, measured;
      for (const AutoChoice& c : auto_table(d)) {
        if (c.backend == "cpu") cpu += (cpu.empty() ? "" : ", ") + c.command;
        if (c.backend == "measured") measured += (measured.empty() ? "" : ", ") + c.command;
      }
      std::string text = cpu.empty() ? "" : "the CPU for " + cpu + "; ";
      if (!measured.empty()) text += "the faster path on the first scan for " + measured + "; ";
      text += text.empty() ? "Vulkan for every command" : "Vulkan for the rest";
      std::printf("--backend auto on device %d: %s\n", d.index, text.c_str());
    }
  }
  session.finish({{"devices", list}});
}

void run_selfcheck(const CommonOptions& o, size_t n) {
  Session session(o);
  Random<SplitMix64, float> rng(12345);  // the same inputs on every standard library
  std::vector<float> x(n), y(n);
  for (auto& v : x) v = rng.uniform(-1.0f, 1.0f);
  for (auto& v : y) v = rng.uniform(-1.0f, 1.0f);
  std::vector<float> expect = y;
  selfcheck::saxpy_cpu(1.5f, x, expect);
  double sum_ref = selfcheck::reduce_sum_cpu(x);

  std::vector<float> got = y;
  double sum = 0;
  if (Context* ctx = session.context()) {
    selfcheck::saxpy_vulkan(*ctx, 1.5f, x, got, session.profiler());
    sum = selfcheck::reduce_sum_vulkan(*ctx, x, session.profiler());
  } else {
    Profiler::CpuScope s(session.profiler(), "saxpy");
    selfcheck::saxpy_cpu(1.5f, x, got);
    sum = selfcheck::reduce_sum_cpu(x);
  }
  size_t mismatches = 0;
  for (size_t i = 0; i < n; ++i) mismatches += got[i] != expect[i];
  double sum_err = std::abs(sum - sum_ref) / std::max(1.0, std::abs(sum_ref));
  bool ok = mismatches == 0 && sum_err < 1e-4;
  if (!o.json) {
    std::printf("selfcheck on %s (%s): saxpy %zu/%zu exact, sum %.6f vs %.6f: %s\n",
                session.device().c_str(), session.backend().c_str(), n - mismatches, n, sum,
                sum_ref, ok ? "ok" : "FAILED");
  }
  session.finish({{"ok", ok},
                  {"elements", n},
                  {"saxpy_mismatches", mismatches},
                  {"sum_relative_error", sum_err}});
  if (!ok)
    throw std::runtime_error("selfcheck failed: the device disagrees with the CPU reference");
}

}  // namespace

void register_device_commands(CommandGroups& groups) {
  static CommonOptions devices_opts;
  CLI::App* devices =
      groups.app->add_subcommand("devices", "list Vulkan devices; '*' marks the one used");
  add_common_options(devices, devices_opts);
  devices->callback([] { run_devices(devices_opts); });

  static CommonOptions check_opts;
  static size_t n = 1000003;
  CLI::App* check = groups.app->add_subcommand(
      "selfcheck", "run a map kernel and a reduction on the chosen device against the CPU");
  add_common_options(check, check_opts);
  check->add_option("--elements", n, "input length")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 28));
  check->callback([] { run_selfcheck(check_opts, n); });
}

}  // namespace vkt::cli
