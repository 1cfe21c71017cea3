// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/pareto_plot.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "perf/repro/report_writer.h"

namespace vkt::experiments {

std::string pareto_svg(const classify::ParetoSearch& search) {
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
  auto line = [](double x1, double y1, double x2, double y2) {
    return svg_element("line", {{"x1", streamed(x1)},
                                {"y1", streamed(y1)},
                                {"x2", streamed(x2)},
                                {"y2", streamed(y2)},
                                {"stroke", "black"}});
  };
  Svg svg(W, H, 12, true);
  svg.line(line(L, H - B, W - R, H - B));
  svg.line(line(L, T, L, H - B));
  for (int i = 0; i <= 5; ++i) {
    double d = max_delay * 1.05 * i / 5, r = min_rob + (1 - min_rob) * i / 5;
    svg.line(svg_element(
        "text", {{"x", streamed(px(d))}, {"y", streamed(H - B + 18)}, {"text-anchor", "middle"}},
        streamed(std::round(d * 100) / 100)));
    svg.line(svg_element(
        "text", {{"x", streamed(L - 6)}, {"y", streamed(py(r) + 4)}, {"text-anchor", "end"}},
        streamed(std::round(r * 1000) / 1000)));
  }
  svg.line(svg_element(
      "text",
      {{"x", streamed((L + W - R) / 2)}, {"y", streamed(H - 15)}, {"text-anchor", "middle"}},
      "sensitivity: mean delay at true transitions (samples)"));
  svg.line(
      svg_element("text",
                  {{"transform", "translate(18," + streamed((T + H - B) / 2) + ") rotate(-90)"},
                   {"text-anchor", "middle"}},
                  "robustness (accurate switches / switches)"));
  std::vector<bool> on_front(search.all.size(), false);
  for (size_t i : search.pareto) on_front[i] = true;
  for (size_t i = 0; i < search.all.size(); ++i) {
    const auto& s = search.all[i];
    svg.line(svg_parent(
        "circle",
        {{"cx", streamed(px(s.sensitivity))},
         {"cy", streamed(py(s.robustness))},
         {"r", on_front[i] ? "4" : "2.5"},
         {"fill", on_front[i] ? "#d62728" : "#999999"}},
        svg_element("title", {}, "n=" + std::to_string(s.n) + " eta=" + streamed(s.eta))));
  }
  const auto& c = search.all[search.chosen];
  svg.line(svg_element("circle", {{"cx", streamed(px(c.sensitivity))},
                                  {"cy", streamed(py(c.robustness))},
                                  {"r", "8"},
                                  {"fill", "none"},
                                  {"stroke", "#1f77b4"},
                                  {"stroke-width", "2"}}));
  svg.line(svg_element(
      "text", {{"x", streamed(W - R)}, {"y", streamed(T - 10)}, {"text-anchor", "end"}},
      "grey: all (n, eta); red: Pareto set; blue ring: chosen n=" + std::to_string(c.n) +
          " eta=" + streamed(c.eta)));
  return svg.str();
}

}  // namespace vkt::experiments
