// SPDX-License-Identifier: Apache-2.0
#include "host/classify/update_rule.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace vkt::classify {

namespace {
void check_params(uint32_t n, double eta) {
  if (n == 0) throw std::invalid_argument("update rule: window n must be at least 1");
  if (!(eta > 0) || eta > 1) throw std::invalid_argument("update rule: eta must lie in (0, 1]");
}
}  // namespace

std::vector<int32_t> apply_update_rule(std::span<const int32_t> predicted, uint32_t n, double eta) {
  check_params(n, eta);
  const uint32_t needed = uint32_t(std::ceil(eta * n - 1e-9));
  std::vector<int32_t> modes(predicted.size(), kNoMode);
  std::map<int32_t, uint32_t> counts;
  int32_t mode = kNoMode;
  for (size_t t = 0; t < predicted.size(); ++t) {
    ++counts[predicted[t]];
    if (t >= n) {
      if (--counts[predicted[t - n]] == 0) counts.erase(predicted[t - n]);
    }
    if (t + 1 >= n) {
      uint32_t top = 0;
      for (const auto& [label, c] : counts) top = std::max(top, c);
      if (top >= needed) {
        int32_t winner = kNoMode;
        if (mode != kNoMode && counts.count(mode) && counts[mode] == top) {
          winner = mode;
        } else {
          for (size_t k = t + 1; k-- > t + 1 - n;)  // most recent tied terrain
            if (counts[predicted[k]] == top) {
              winner = predicted[k];
              break;
            }
        }
        mode = winner;
      }
    }
    modes[t] = mode;
  }
  return modes;
}

UpdateRuleStats evaluate_update_rule(std::span<const int32_t> predicted,
                                     std::span<const int32_t> truth, uint32_t n, double eta) {
  if (predicted.size() != truth.size())
    throw std::invalid_argument("update rule: " + std::to_string(predicted.size()) +
                                " predictions for " + std::to_string(truth.size()) +
                                " true labels");
  if (predicted.empty()) throw std::invalid_argument("update rule: empty sequence");
  auto modes = apply_update_rule(predicted, n, eta);
  UpdateRuleStats s;
  s.n = n;
  s.eta = eta;
  for (size_t t = 0; t < modes.size(); ++t) {
    if (modes[t] != kNoMode && (t == 0 || modes[t] != modes[t - 1])) {
      if (s.first_mode_at < 0) s.first_mode_at = int64_t(t);
      ++s.switches;
      s.accurate_switches += modes[t] == truth[t];
    }
  }
  s.robustness = s.switches ? double(s.accurate_switches) / s.switches : 0.0;
  double total_delay = 0;
  for (size_t t0 = 1; t0 < truth.size(); ++t0) {
    if (truth[t0] == truth[t0 - 1]) continue;
    size_t t1 = t0 + 1;
    while (t1 < truth.size() && truth[t1] == truth[t0]) ++t1;
    size_t t = t0;
    while (t < t1 && modes[t] != truth[t0]) ++t;
    if (t == t1) ++s.missed;
    uint32_t delay = uint32_t(t - t0);
    ++s.transitions;
    total_delay += delay;
    s.max_delay = std::max(s.max_delay, delay);
  }
  s.sensitivity = s.transitions ? total_delay / s.transitions : 0.0;
  return s;
}

std::vector<double> default_etas() {
  std::vector<double> etas;
  for (int i = 0; i <= 20; ++i) etas.push_back(0.5 + 0.025 * i);
  return etas;
}

namespace {
bool dominates(const UpdateRuleStats& a, const UpdateRuleStats& b) {
  return a.robustness >= b.robustness && a.sensitivity <= b.sensitivity &&
         (a.robustness > b.robustness || a.sensitivity < b.sensitivity);
}
bool preferred(const UpdateRuleStats& a, const UpdateRuleStats& b) {
  if (a.robustness != b.robustness) return a.robustness > b.robustness;
  if (a.sensitivity != b.sensitivity) return a.sensitivity < b.sensitivity;
  if (a.max_delay != b.max_delay) return a.max_delay < b.max_delay;
  if (a.n != b.n) return a.n < b.n;
  return a.eta < b.eta;
}
}  // namespace

ParetoSearch pareto_search(std::span<const int32_t> predicted, std::span<const int32_t> truth,
                           uint32_t max_n, std::vector<double> etas) {
  if (max_n == 0 || etas.empty()) throw std::invalid_argument("update rule: empty parameter grid");
  ParetoSearch search;
  for (uint32_t n = 1; n <= max_n; ++n)
    for (double eta : etas) search.all.push_back(evaluate_update_rule(predicted, truth, n, eta));
  for (size_t i = 0; i < search.all.size(); ++i) {
    bool dominated = false;
    for (size_t j = 0; j < search.all.size() && !dominated; ++j)
      dominated = dominates(search.all[j], search.all[i]);
    if (!dominated) search.pareto.push_back(i);
    if (preferred(search.all[i], search.all[search.chosen])) search.chosen = i;
  }
  return search;
}

}  // namespace vkt::classify
