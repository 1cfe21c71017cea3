// SPDX-License-Identifier: Apache-2.0
// Update rule (seed 002 Sec. 2.5, after its ref. [26]): turns a sequence of per-sample terrain
// classifications into control modes that ignore isolated misclassifications.
//
// Definitions chosen here (the paper gives them in words only):
//   Rule: at sample t (0-based) with t >= n-1, the window is predicted[t-n+1 .. t]. If the most
//     frequent terrain in it has count c >= eta * n, the mode becomes that terrain; otherwise
//     the last mode is held. Before t = n-1 there is no mode yet (kNoMode): the paper's initial
//     n-1 sample delay. Ties for the most frequent terrain: the current mode if it is among
//     them, else the tied terrain seen most recently in the window.
//   Switch: a sample where the mode differs from the one before (the first mode counts). It is
//     accurate when the new mode equals the true terrain at that sample.
//   Robustness: accurate switches / switches ("accurate control modes used over control modes
//     used"); 0 when the rule never produces a mode.
//   Delay at a true transition t0 (truth[t0] != truth[t0-1]): the first t >= t0 with
//     mode[t] == truth[t0], minus t0, searched up to the next true transition t1; never reached
//     there: t1 - t0 (a missed transition, counted in `missed`). Sensitivity: the mean delay in
//     samples over true transitions (smaller = more sensitive; 0 without transitions).
//   Pareto set: (n, eta) pairs that no other pair beats in both robustness (higher) and
//     sensitivity (lower delay) with at least one strictly better.
//   Choice (002 Sec. 3.3.5): the highest robustness (perfect, 1, when reachable), then the
//     smallest mean delay, then the smallest max delay, then the smallest n, then the smallest eta.
#pragma once
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace vkt::classify {

inline constexpr int32_t kNoMode = std::numeric_limits<int32_t>::min();

struct UpdateRuleStats {
  uint32_t n = 0;
  double eta = 0;
  uint32_t switches = 0, accurate_switches = 0;
  double robustness = 0;
  double sensitivity = 0;  // mean delay in samples
  uint32_t max_delay = 0;
  uint32_t transitions = 0, missed = 0;
  int64_t first_mode_at = -1;  // sample of the first mode (n - 1 when the first window decides)
};

std::vector<int32_t> apply_update_rule(std::span<const int32_t> predicted, uint32_t n, double eta);
UpdateRuleStats evaluate_update_rule(std::span<const int32_t> predicted,
                                     std::span<const int32_t> truth, uint32_t n, double eta);

struct ParetoSearch {
  std::vector<UpdateRuleStats> all;  // every (n, eta), n outer, eta inner
  std::vector<size_t> pareto;        // indices into all
  size_t chosen = 0;                 // index into all
};
// Defaults: n = 1..20, eta = 0.5, 0.525, ..., 1.0 (seed 002 Sec. 2.5).
std::vector<double> default_etas();
ParetoSearch pareto_search(std::span<const int32_t> predicted, std::span<const int32_t> truth,
                           uint32_t max_n = 20, std::vector<double> etas = default_etas());

// Its picture (002 Fig. 6) is an experiments figure: perf/repro/pareto_plot.h.

}  // namespace vkt::classify
