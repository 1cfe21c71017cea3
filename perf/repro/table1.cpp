#include "perf/repro/table1.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "host/common/progress.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"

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
  std::string out =
      "Table I on " + device +
      " (ms; * = under 67 ms)\n\n"
      "| algorithm | scope | schedule | grid [m] | sweeps | frames | mean | std | min | max |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& r : rows) {
    auto star = [](double v) { return v < 67.0 ? "*" : ""; };
    std::snprintf(buf, sizeof buf,
                  "| %s | %s | %s | %.0f x %.0f | %.1f | %d | %.2f%s | %.2f | %.2f | %.2f%s |\n",
                  r.algorithm.c_str(), r.scope.c_str(), r.schedule.c_str(), r.grid_m, r.grid_m,
                  r.sweeps, r.frames, r.mean_ms, star(r.mean_ms), r.std_ms, r.min_ms, r.max_ms,
                  star(r.max_ms));
    out += buf;
  }
  return out;
}

std::string table1_svg(const std::vector<Table1Row>& rows, const std::string& device) {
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
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                "font-family=\"sans-serif\" "
                "font-size=\"12\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                W, H);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "<text x=\"%.0f\" y=\"20\" font-size=\"14\">Mean runtime of the sweeps (000 Fig. "
                "4) on %s</text>\n",
                left, device.c_str());
  s += buf;
  // Axes and ticks.
  std::snprintf(buf, sizeof buf,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n"
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n",
                left, H - bottom, W - right, H - bottom, left, top, left, H - bottom);
  s += buf;
  for (const auto& r : rows) {
    if (r.scope != "sweeps" || r.algorithm != rows.front().algorithm ||
        r.schedule != rows.front().schedule)
      continue;
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%.0f x %.0f</text>\n",
                  X(r.grid_m), H - bottom + 18, r.grid_m, r.grid_m);
    s += buf;
  }
  for (int i = 0; i <= 5; ++i) {
    double v = ymax * i / 5;
    std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.0f</text>\n",
                  left - 6, Y(v) + 4, v);
    s += buf;
  }
  std::snprintf(buf, sizeof buf,
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">grid size [m x m]</text>\n"
                "<text x=\"16\" y=\"%.1f\" transform=\"rotate(-90 16 %.1f)\" "
                "text-anchor=\"middle\">mean [ms]</text>\n",
                (left + W - right) / 2, H - 20, (top + H - bottom) / 2, (top + H - bottom) / 2);
  s += buf;
  // The 67 ms real-time line (dashed orange, as in 000 Fig. 4).
  std::snprintf(buf, sizeof buf,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"orange\" "
                "stroke-dasharray=\"6 4\" stroke-width=\"2\"/>\n"
                "<text x=\"%.1f\" y=\"%.1f\" fill=\"orange\">67 ms</text>\n",
                left, Y(67), W - right, Y(67), W - right + 6, Y(67) + 4);
  s += buf;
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
    for (const auto* r : pts) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(r->grid_m), Y(r->mean_ms));
      poly += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"2\"%s points=\"%s\"/>\n",
                  c.c_str(), dashed ? " stroke-dasharray=\"2 3\"" : "", poly.c_str());
    s += buf;
    for (const auto* r : pts) {
      std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"%s\"/>\n",
                    X(r->grid_m), Y(r->mean_ms), c.c_str());
      s += buf;
    }
    std::snprintf(
        buf, sizeof buf,
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"2\"%s/>"
        "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
        W - right + 10, ly, W - right + 30, ly, c.c_str(),
        dashed ? " stroke-dasharray=\"2 3\"" : "", W - right + 34, ly + 4, key.c_str());
    s += buf;
    ly += 18;
  }
  s += "</svg>\n";
  return s;
}

}  // namespace vkt::mrf
