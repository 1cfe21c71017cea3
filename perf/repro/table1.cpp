// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/table1.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "host/common/progress.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "perf/repro/report_writer.h"

namespace vkt::mrf {
namespace {

struct Summary {
  double mean = 0, std = 0, min = 0, max = 0;
};
Summary summarise(const std::vector<double>& v) {
  Summary s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  double var = 0;
  for (double x : v) var += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(var / double(v.size()));
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

MrfOptions schedule_options(const std::string& schedule) {
  MrfOptions o;
  o.schedule.t0 = 3.0f;
  o.schedule.rate = 0.96f;
  if (schedule == "fixed") {
    o.schedule.tmin = 0.0f;
    o.schedule.max_sweeps = 100;
  } else if (schedule == "converge") {
    o.schedule.tmin = 0.05f;
    o.schedule.max_sweeps = 100;
    o.schedule.stop_fraction = 0.001;
  } else {
    throw std::invalid_argument("table1: unknown schedule '" + schedule + "'");
  }
  return o;
}

}  // namespace

std::vector<Table1Row> run_table1(const Table1Options& opt, const grid::ClassModel& model,
                                  Context* ctx) {
  if (opt.frames < 1) throw std::invalid_argument("table1: frames must be >= 1");
  std::vector<io::PointCloud> clouds;
  {
    Progress progress("simulating scans", size_t(opt.frames), "scans");
    const std::vector<std::string> scenes = {"urban", "rural", "forest"};  // the real scenes
    for (int i = 0; i < opt.frames; ++i) {
      sim::ScanSimOptions so;
      so.scene = scenes[size_t(i) % scenes.size()];
      so.seed = uint64_t(i + 1);
      clouds.push_back(sim::simulate_scan(so).points);
      progress.advance();
    }
  }
  size_t max_points = 0;
  for (const auto& c : clouds) max_points = std::max(max_points, c.size());

  std::vector<Table1Row> rows;
  size_t runs =
      opt.grids_m.size() * opt.schedules.size() * opt.algorithms.size() * size_t(opt.frames);
  Progress progress("table1", runs, "scans");
  for (float grid_m : opt.grids_m) {
    for (const auto& schedule : opt.schedules) {
      for (const auto& algorithm : opt.algorithms) {
        if (algorithm == "vulkan" && !ctx) continue;
        ClassifierOptions co;
        co.grid.size_m = grid_m;
        co.mrf = schedule_options(schedule);
        co.max_points = std::max<size_t>(1, max_points);
        if (algorithm == "basic")
          co.cpu_algorithm = CpuAlgorithm::Basic;
        else if (algorithm == "feature")
          co.cpu_algorithm = CpuAlgorithm::Feature;
        else if (algorithm == "multicore")
          co.cpu_algorithm = CpuAlgorithm::Multicore;
        else if (algorithm != "vulkan")
          throw std::invalid_argument("table1: unknown algorithm '" + algorithm + "'");
        TerrainClassifier classifier(algorithm == "vulkan" ? ctx : nullptr, model, co);
        classifier.classify(clouds[0]);  // warm-up: first-use costs are not what is timed
        std::vector<double> sweeps_ms, total_ms;
        double sweeps = 0;
        for (const auto& cloud : clouds) {
          const ScanResult& r = classifier.classify(cloud);
          sweeps_ms.push_back(r.timings.sweeps_ms);
          total_ms.push_back(r.timings.total_ms);
          sweeps += r.sweeps.sweeps;
          progress.advance();
        }
        for (const char* scope : {"sweeps", "scan_to_labels"}) {
          Summary s = summarise(std::string(scope) == "sweeps" ? sweeps_ms : total_ms);
          rows.push_back({algorithm, scope, schedule, grid_m, sweeps / double(clouds.size()),
                          opt.frames, s.mean, s.std, s.min, s.max});
        }
      }
    }
  }
  return rows;
}

std::string table1_markdown(const std::vector<Table1Row>& rows, const std::string& device) {
  using experiments::format;
  experiments::MarkdownTable t({"algorithm", "scope", "schedule", "grid [m]", "sweeps", "frames",
                                "mean", "std", "min", "max"});
  for (const auto& r : rows) {
    auto star = [](double v) { return v < 67.0 ? "*" : ""; };
    t.row({r.algorithm, r.scope, r.schedule, format("%.0f x %.0f", r.grid_m, r.grid_m),
           format("%.1f", r.sweeps), std::to_string(r.frames),
           format("%.2f%s", r.mean_ms, star(r.mean_ms)), format("%.2f", r.std_ms),
           format("%.2f", r.min_ms), format("%.2f%s", r.max_ms, star(r.max_ms))});
  }
  return "Table I on " + device + " (ms; * = under 67 ms)\n\n" + t.str();
}

std::string table1_svg(const std::vector<Table1Row>& rows, const std::string& device) {
  using experiments::format;
  using experiments::svg_element;
  const double W = 720, H = 440, left = 70, right = 200, top = 40, bottom = 60;
  double ymax = 67.0 * 1.2, xmin = 1e9, xmax = 0;
  for (const auto& r : rows) {
    if (r.scope != "sweeps") continue;
    ymax = std::max(ymax, r.mean_ms * 1.1);
    xmin = std::min<double>(xmin, r.grid_m);
    xmax = std::max<double>(xmax, r.grid_m);
  }
  if (xmax <= xmin) xmax = xmin + 1;
  auto X = [&](double g) { return left + (g - xmin) / (xmax - xmin) * (W - left - right); };
  auto Y = [&](double ms) { return H - bottom - ms / ymax * (H - top - bottom); };
  auto f1 = [](double v) { return format("%.1f", v); };
  auto line = [&](double x1, double y1, double x2, double y2, std::string colour) {
    return experiments::SvgAttrs{
        {"x1", f1(x1)}, {"y1", f1(y1)}, {"x2", f1(x2)}, {"y2", f1(y2)}, {"stroke", colour}};
  };
  experiments::Svg svg(W, H, 12, true);
  svg.line(svg_element("text", {{"x", format("%.0f", left)}, {"y", "20"}, {"font-size", "14"}},
                       "Mean runtime of the sweeps (000 Fig. 4) on " + device));
  // Axes and ticks.
  svg.line(svg_element("line", line(left, H - bottom, W - right, H - bottom, "black")));
  svg.line(svg_element("line", line(left, top, left, H - bottom, "black")));
  for (const auto& r : rows) {
    if (r.scope != "sweeps" || r.algorithm != rows.front().algorithm ||
        r.schedule != rows.front().schedule)
      continue;
    svg.line(svg_element(
        "text", {{"x", f1(X(r.grid_m))}, {"y", f1(H - bottom + 18)}, {"text-anchor", "middle"}},
        format("%.0f x %.0f", r.grid_m, r.grid_m)));
  }
  for (int i = 0; i <= 5; ++i) {
    double v = ymax * i / 5;
    svg.line(svg_element("text", {{"x", f1(left - 6)}, {"y", f1(Y(v) + 4)}, {"text-anchor", "end"}},
                         format("%.0f", v)));
  }
  svg.line(svg_element(
      "text", {{"x", f1((left + W - right) / 2)}, {"y", f1(H - 20)}, {"text-anchor", "middle"}},
      "grid size [m x m]"));
  const double mid = (top + H - bottom) / 2;
  svg.line(svg_element("text",
                       {{"x", "16"},
                        {"y", f1(mid)},
                        {"transform", "rotate(-90 16 " + f1(mid) + ")"},
                        {"text-anchor", "middle"}},
                       "mean [ms]"));
  // The 67 ms real-time line (dashed orange, as in 000 Fig. 4).
  auto limit = line(left, Y(67), W - right, Y(67), "orange");
  limit.push_back({"stroke-dasharray", "6 4"});
  limit.push_back({"stroke-width", "2"});
  svg.line(svg_element("line", limit));
  svg.line(svg_element("text", {{"x", f1(W - right + 6)}, {"y", f1(Y(67) + 4)}, {"fill", "orange"}},
                       "67 ms"));
  const std::map<std::string, std::string> colour = {{"basic", "#1f77b4"},
                                                     {"feature", "#2ca02c"},
                                                     {"multicore", "#9467bd"},
                                                     {"vulkan", "#d62728"}};
  std::map<std::string, std::vector<const Table1Row*>> series;
  std::vector<std::string> order;
  for (const auto& r : rows) {
    if (r.scope != "sweeps") continue;
    std::string key = r.algorithm + " (" + r.schedule + ")";
    if (!series.count(key)) order.push_back(key);
    series[key].push_back(&r);
  }
  double ly = top + 10;
  for (const auto& key : order) {
    const auto& pts = series[key];
    std::string c = colour.count(pts[0]->algorithm) ? colour.at(pts[0]->algorithm) : "black";
    bool dashed = pts[0]->schedule != "fixed";
    std::string poly;
    for (const auto* r : pts) poly += f1(X(r->grid_m)) + "," + f1(Y(r->mean_ms)) + " ";
    experiments::SvgAttrs style = {{"stroke", c}, {"stroke-width", "2"}};
    if (dashed) style.push_back({"stroke-dasharray", "2 3"});
    experiments::SvgAttrs polyline = {{"fill", "none"}};
    polyline.insert(polyline.end(), style.begin(), style.end());
    polyline.push_back({"points", poly});
    svg.line(svg_element("polyline", polyline));
    for (const auto* r : pts)
      svg.line(svg_element(
          "circle",
          {{"cx", f1(X(r->grid_m))}, {"cy", f1(Y(r->mean_ms))}, {"r", "3"}, {"fill", c}}));
    auto entry = line(W - right + 10, ly, W - right + 30, ly, c);
    entry.insert(entry.end(), style.begin() + 1, style.end());
    svg.line(svg_element("line", entry) +
             svg_element("text", {{"x", f1(W - right + 34)}, {"y", f1(ly + 4)}}, key));
    ly += 18;
  }
  return svg.str();
}

}  // namespace vkt::mrf
