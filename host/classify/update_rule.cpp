#include "host/classify/update_rule.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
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

std::string pareto_svg(const ParetoSearch& search) {
  const double W = 640, H = 440, L = 70, R = 20, T = 30, B = 60;
  double max_delay = 1, min_rob = 1;
  for (const auto& s : search.all) {
    max_delay = std::max(max_delay, s.sensitivity);
    min_rob = std::min(min_rob, s.robustness);
  }
  min_rob = std::max(0.0, std::floor(min_rob * 20) / 20 - 0.05);
  auto px = [&](double delay) { return L + (W - L - R) * delay / (max_delay * 1.05); };
  auto py = [&](double rob) {
    return T + (H - T - B) * (1 - (rob - min_rob) / (1.0 - min_rob + 1e-12));
  };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n";
  o << "<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - R << "\" y2=\"" << H - B
    << "\" stroke=\"black\"/>\n<line x1=\"" << L << "\" y1=\"" << T << "\" x2=\"" << L << "\" y2=\""
    << H - B << "\" stroke=\"black\"/>\n";
  for (int i = 0; i <= 5; ++i) {
    double d = max_delay * 1.05 * i / 5, r = min_rob + (1 - min_rob) * i / 5;
    o << "<text x=\"" << px(d) << "\" y=\"" << H - B + 18 << "\" text-anchor=\"middle\">"
      << std::round(d * 100) / 100 << "</text>\n";
    o << "<text x=\"" << L - 6 << "\" y=\"" << py(r) + 4 << "\" text-anchor=\"end\">"
      << std::round(r * 1000) / 1000 << "</text>\n";
  }
  o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 15
    << "\" text-anchor=\"middle\">sensitivity: mean delay at true transitions (samples)</text>\n";
  o << "<text transform=\"translate(18," << (T + H - B) / 2
    << ") rotate(-90)\" text-anchor=\"middle\">robustness (accurate switches / switches)</text>\n";
  std::vector<bool> on_front(search.all.size(), false);
  for (size_t i : search.pareto) on_front[i] = true;
  for (size_t i = 0; i < search.all.size(); ++i) {
    const auto& s = search.all[i];
    o << "<circle cx=\"" << px(s.sensitivity) << "\" cy=\"" << py(s.robustness) << "\" r=\""
      << (on_front[i] ? 4 : 2.5) << "\" fill=\"" << (on_front[i] ? "#d62728" : "#999999")
      << "\"><title>n=" << s.n << " eta=" << s.eta << "</title></circle>\n";
  }
  const auto& c = search.all[search.chosen];
  o << "<circle cx=\"" << px(c.sensitivity) << "\" cy=\"" << py(c.robustness)
    << "\" r=\"8\" fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\"/>\n";
  o << "<text x=\"" << W - R << "\" y=\"" << T - 10
    << "\" text-anchor=\"end\">grey: all (n, eta); red: Pareto set; "
    << "blue ring: chosen n=" << c.n << " eta=" << c.eta << "</text>\n</svg>\n";
  return o.str();
}

}  // namespace vkt::classify
