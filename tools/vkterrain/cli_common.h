// SPDX-License-Identifier: Apache-2.0
// What every vkterrain command shares: --backend, --device, --profile, --trace, --json, and
// the Session that picks the backend, times the run and prints the result. The contract
// (README "Commands"): with --json a command prints exactly one JSON object on
// stdout holding at least backend, device, total_ms and, with --profile, passes.
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <map>
#include <string>

#include "host/mrf/auto_path.h"
#include "runtime/vkt.h"

namespace vkt::cli {

struct CommonOptions {
  std::string backend = "auto";
  int device = -1;
  bool profile = false;
  std::string trace;
  bool json = false;
  std::string command;  // "classify", "features glcm", ...: set by add_common_options
};

// Adds the shared flags; with_backend=false for commands that never touch the GPU.
void add_common_options(CLI::App* command, CommonOptions& options, bool with_backend = true);

class Session {
 public:
  // Chooses the backend now (when needs_backend), so a Vulkan problem is reported before work.
  // scans: how many scans a pipeline A command will classify (0: not one of those, or unknown);
  // one scan on a CPU-type device takes the CPU under auto without making a Vulkan context.
  explicit Session(const CommonOptions& options, bool needs_backend = true, size_t scans = 0);

  Context* context() { return choice_.context.get(); }  // null on the CPU backend
  Profiler* profiler() { return &profiler_; }
  const std::string& backend() const { return choice_.backend; }
  const std::string& device() const { return choice_.device; }
  bool json() const { return options_.json; }
  // --backend auto left the choice to the command's first input (pipeline A on a CPU-type
  // device): the context stays until settle_auto() says which path ran.
  bool auto_measured() const { return auto_measured_; }
  // What AutoPathClassifier chose (any backend: on a GPU or --backend cpu it says so too);
  // backend() and device() then name the path that classifies, and --json holds `auto`.
  void settle_auto(const mrf::PathChoice& choice);

  // Adds backend, device, total_ms (and passes with --profile) to `result`, prints it on stdout
  // with --json, prints the pass table on stderr with --profile, writes --trace.
  void finish(nlohmann::json result = nlohmann::json::object());

 private:
  CommonOptions options_;
  BackendChoice choice_;
  bool auto_measured_ = false;
  nlohmann::json auto_json_;  // `auto` in --json: {choice, reason, ...} (README "Commands")
  Profiler profiler_;
};

// A named choice for an option whose value is an enum or a bool: maps each name to its value
// and rejects anything else with the names only ("'cv' is not one of: probability, reliability"),
// where CLI's CheckedTransformer would also offer the values' numbers.
template <class T>
CLI::Validator choice(const std::map<std::string, T>& names) {
  std::string list;
  for (const auto& entry : names) list += (list.empty() ? "" : ", ") + entry.first;
  return CLI::Validator(
      [names, list](std::string& value) -> std::string {
        auto it = names.find(value);
        if (it == names.end()) return "'" + value + "' is not one of: " + list;
        value = std::to_string(static_cast<long long>(it->second));  // what CLI then converts to T
        return {};
      },
      "{" + list + "}");
}

// One line on stderr, "vkterrain: warning: ...".
void warn(const std::string& message);

// Every command group's subcommands are registered by one function (commands.h).
struct CommandGroups {
  CLI::App* app;
  CLI::App* simulate;  // vkterrain simulate scan|drive|striper
  CLI::App* features;  // vkterrain features cells|glcm|psd|...
  CLI::App* bench;     // vkterrain bench table1|...
};

}  // namespace vkt::cli
