// SPDX-License-Identifier: Apache-2.0
// vkterrain: terrain classification for ground robots on the GPU (Vulkan) with a CPU
// reference. Subcommands are registered per capability (commands.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "tools/vkterrain/classify_scans.h"
#include "tools/vkterrain/commands.h"

int main(int argc, char** argv) {
  CLI::App app{
      "vkterrain: terrain classification on the GPU through Vulkan compute, "
      "with a CPU reference for every pass"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vkterrain 0.1.0");
  vkt::cli::CommandGroups groups{&app, nullptr, nullptr, nullptr};
  groups.simulate = app.add_subcommand("simulate", "simulate sensor data with ground truth");
  groups.simulate->require_subcommand(1);
  groups.features = app.add_subcommand("features", "compute features (cells, glcm, psd)");
  groups.features->require_subcommand(1);
  groups.bench = app.add_subcommand("bench", "reproduce the papers' timing tables");
  groups.bench->require_subcommand(1);

  vkt::cli::register_device_commands(groups);
  vkt::cli::register_grid_commands(groups);
  vkt::cli::register_classify_commands(groups);
  vkt::cli::register_bench_commands(groups);
  vkt::cli::register_spectral_commands(groups);
  vkt::cli::register_texture_commands(groups);
  vkt::cli::register_classifier_commands(groups);
  vkt::cli::register_striper_commands(groups);
  vkt::cli::register_fusion_commands(groups);
  vkt::cli::register_iri_commands(groups);
  vkt::cli::register_window_commands(groups);
  vkt::cli::register_classifier_cv_command(groups);
  vkt::cli::register_truth_commands(groups);
  vkt::cli::register_eval_commands(groups);
  vkt::cli::register_bench_scans_commands(groups);

  // Groups without subcommands yet stay out of the help text.
  for (CLI::App* g : {groups.simulate, groups.features, groups.bench}) {
    if (g->get_subcommands({}).empty()) app.remove_subcommand(g);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "vkterrain: error: %s (see --help)\n", e.what());
    return 2;
  } catch (const vkt::cli::Interrupted& e) {  // a shell's convention: 128 + the signal
    std::fprintf(stderr, "vkterrain: error: %s\n", e.what());
    return 128 + e.signal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vkterrain: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
