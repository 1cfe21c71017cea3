// SPDX-License-Identifier: Apache-2.0
// 000 Table I and Fig. 4 reproduced (`vkterrain bench table1`, perf/results/table1.md): grids of
// 20 to 100 m at 0.5 m; the Basic, Feature and Multicore CPU algorithms and Vulkan; mean, standard
// deviation (population), minimum and maximum over `frames` simulated scans (scenes urban,
// rural, forest in turn, seeds 1, 2, ...; the same clouds for every grid, each classifier bins
// them into its own grid), after one warm-up scan per configuration.
// Schedules: "fixed" = 100 sweeps (t0 3, rate 0.96, no end temperature); "converge" = the
// default schedule (t0 3, rate 0.96, tmin 0.05: at most 100 sweeps) with the early stop at
// fewer than 0.1 % of the cells changed. Scopes: "sweeps" = the energy minimisation alone, as
// 000 times it (CPU wall clock; Vulkan: GPU timestamps around the recorded schedule);
// "scan_to_labels" = from points in memory to labels in memory (wall clock, everything between).
#pragma once
#include <string>
#include <vector>

#include "host/grid/class_model.h"
#include "runtime/vkt.h"

namespace vkt::mrf {

struct Table1Options {
  int frames = 50;
  std::vector<float> grids_m = {20, 40, 60, 80, 100};
  std::vector<std::string> algorithms = {"basic", "feature", "multicore", "vulkan"};
  std::vector<std::string> schedules = {"fixed", "converge"};
  int threads = 0;  // Multicore: 0 = hardware concurrency
};

struct Table1Row {
  std::string algorithm, scope, schedule;
  float grid_m = 0;
  double sweeps = 0;  // mean sweeps run
  int frames = 0;
  double mean_ms = 0, std_ms = 0, min_ms = 0, max_ms = 0;
};

// ctx may be null: the vulkan rows are then left out.
std::vector<Table1Row> run_table1(const Table1Options& options, const grid::ClassModel& model,
                                  Context* ctx);
std::string table1_markdown(const std::vector<Table1Row>& rows, const std::string& device);
// Means of scope "sweeps" against grid size per algorithm and schedule, with the 67 ms line.
std::string table1_svg(const std::vector<Table1Row>& rows, const std::string& device);

}  // namespace vkt::mrf
