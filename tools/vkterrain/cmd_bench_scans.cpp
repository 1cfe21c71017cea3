// SPDX-License-Identifier: Apache-2.0
// Speed on logged scans (issue 16): one warmed classifier over the given files.
//   vkterrain bench scans SCAN... [--repeat K] [--interval-ms MS] [classify's options]
//       [--backend B] [--json]
// Prints backend, device, scans and per_scan_ms {median, mean, max} over every classify() call
// (K calls per scan, the scans in turn); the files are read before timing. --interval-ms: an
// idle MS between calls (not timed), as a live sensor paces them (the ROS node's clouds come
// every 100 ms): back to back (0, the default) the classifier's threads and caches stay warm.
#include <algorithm>
#include <bit>
#include <optional>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <numeric>
#include <thread>

#include "host/common/long_run.h"
#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/grid/model_names.h"
#include "host/io/point_cloud.h"
#include "host/io/remission.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"
#include "host/mrf/terrain_classifier.h"
#include "host/temporal/drive_poses.h"
#include "host/temporal/temporal_fusion.h"
#include "tools/vkterrain/classify_flags.h"
#include "tools/vkterrain/classify_scans.h"
#include "tools/vkterrain/temporal_flags.h"
#include "tools/vkterrain/commands.h"
#include "tools/vkterrain/sensor_flags.h"

namespace vkt::cli {
namespace {

struct BenchScansArgs {
  std::vector<std::string> scans;
  int repeat = 5;
  double interval_ms = 0;      // idle time between classify() calls (not timed)
  mrf::ClassifyValues values;  // classify's options (host/mrf/classify_options.h)
  bool point_labels = false;
  TemporalRun drive;   // --temporal, --poses (temporal_flags.h)
  SensorFlags sensor;  // --sensor, --sensor-height, --sensor-tilt (sensor_flags.h)
};

nlohmann::json stats_json(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  const size_t m = v.size() / 2;
  const double median = v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  return {{"median", median}, {"mean", mean}, {"max", v.back()}, {"min", v.front()}};
}

std::string fmt_ms(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g ms", ms);
  return buf;
}

// Per run: part / whole (the share of each classify spent on the sensor frame).
std::vector<double> share(const std::vector<double>& part, const std::vector<double>& whole) {
  std::vector<double> s(part.size());
  for (size_t k = 0; k < part.size(); ++k) s[k] = whole[k] > 0 ? part[k] / whole[k] : 0.0;
  return s;
}

void run_bench_scans(const CLI::App* app, const CommonOptions& co, const BenchScansArgs& a) {
  if (!a.drive.on && !a.drive.poses.empty()) throw CLI::ValidationError("--poses needs --temporal");
  if (!a.drive.on && a.drive.carry_labels)
    throw CLI::ValidationError("--carry-labels", "--carry-labels needs --temporal");
  if (!std::isfinite(a.interval_ms))  // CLI::Range lets a NaN through
    throw CLI::ValidationError("--interval-ms", "must be a number of milliseconds 0..10000");
  const std::vector<ScanJob> jobs = expand_scans(a.scans);  // as classify takes them
  tune_heap_for_long_run();  // as the many-scan classify and the node: the same heap
  Session session(co, true, jobs.size() * size_t(a.repeat));
  std::vector<io::Scan> scans;
  size_t most = 1;
  for (const auto& job : jobs) {
    scans.push_back(io::read_scan(job.path));  // no-returns dropped, ring ids kept (--sensor auto)
    io::normalise_remission(scans.back().points, scans.back().reflectivity);  // as classify
    most = std::max(most, scans.back().points.size());
  }
  // --temporal: each repeat drives the scans in order from an empty store; the time per scan
  // then includes the fusion (fusion_ms apart).
  temporal::DrivePoses poses;
  std::optional<temporal::TemporalFusion> fusion;
  if (a.drive.on) {
    poses = temporal::drive_poses(jobs, a.drive.poses);
    most = std::bit_ceil(most * 2);  // room for the fused points (grown below if not)
  }
  const grid::ClassModel model = grid::class_model_named(a.values.model);
  mrf::ClassifierOptions o = classify_flag_options(app, a.values, model);
  o.max_points = most;
  apply_own_model(a.drive, o);
  if (a.drive.on) fusion.emplace(a.drive.options, o.grid);
  std::optional<temporal::LabelCarry> carry;
  if (a.drive.on && a.drive.carry_labels) carry.emplace(a.drive.carry, o.grid);
  o.point_labels = a.point_labels;
  o.sensor = a.sensor.setup();
  mrf::AutoPathClassifier classifier(session.context(), model, o, scans.size() * size_t(a.repeat),
                                     session.auto_measured());
  std::vector<double> total, features, energy, sweeps, point_labels, fusion_ms, fused, frame;
  Profiler* p = session.profiler();
  for (int r = 0; r < a.repeat; ++r) {
    if (fusion) fusion->reset();
    if (carry) carry->reset();
    for (size_t k = 0; k < scans.size(); ++k) {
      if (a.interval_ms > 0 && !total.empty())
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(a.interval_ms));
      std::span<const io::Point> input = scans[k].points;
      std::span<const uint16_t> rings = scans[k].ring;
      double fuse_ms = 0;
      if (fusion) {
        if (k > 0 && poses.drive[k] != poses.drive[k - 1]) {
          fusion->reset();
          if (carry) carry->reset();
        }
        const double t0 = p->now_ms();
        input = fusion->fuse(scans[k].points, poses.pose[k]);
        rings = {};  // the ring ids are the scan's own
        fuse_ms = p->now_ms() - t0;
        fusion_ms.push_back(fuse_ms);
        fused.push_back(double(fusion->stats().fused));
        if (input.size() > o.max_points) {  // not timed: a rebuild, once
          o.max_points = std::bit_ceil(input.size());
          classifier.rebuild(o);
        }
      }
      const mrf::ScanResult& res = classifier.classify(input, rings, scans[k].points.size());
      session.settle_auto(classifier.choice());  // after the first scan: which path measures
      if (carry) {  // part of the temporal step: in fusion_ms and the per-scan time
        const double t0 = p->now_ms();
        carry->apply(res.labels, res.rows, res.cols, scans[k].points, poses.pose[k]);
        const double carry_ms = p->now_ms() - t0;
        fuse_ms += carry_ms;
        fusion_ms.back() += carry_ms;
      }
      const mrf::ScanTimings& t = res.timings;
      total.push_back(t.total_ms + fuse_ms);
      features.push_back(t.features_ms);
      energy.push_back(t.energy_ms);
      sweeps.push_back(t.sweeps_ms);
      point_labels.push_back(t.point_labels_ms);
      frame.push_back(t.sensor_ms + t.plane_ms + t.level_ms);
      const double now = p->now_ms();
      p->record("cell_features", now, t.features_ms);
      p->record("feature_energy", now, t.energy_ms);
      p->record("gibbs_sweeps", now, t.sweeps_ms);
      if (a.point_labels) p->record("point_labels", now, t.point_labels_ms);
      if (fusion) p->record("temporal_fusion", now, fuse_ms);
      p->record("classify", now, t.total_ms);
    }
  }
  nlohmann::json per = stats_json(total);
  if (!co.json) {
    std::printf(
        "%zu scans x %d%s on %s (%s), model %s: per scan median %.2f ms, mean %.2f ms, max "
        "%.2f ms\n",
        scans.size(), a.repeat,
        a.interval_ms > 0 ? (", " + fmt_ms(a.interval_ms) + " apart").c_str() : "",
        session.device().c_str(), session.backend().c_str(), a.values.model.c_str(),
        per["median"].get<double>(), per["mean"].get<double>(), per["max"].get<double>());
  }
  nlohmann::json j = {{"scans", jobs.size()},
                      {"repeat", a.repeat},
                      {"interval_ms", a.interval_ms},
                      {"model", a.values.model},
                      {"per_scan_ms", per},
                      {"cell_features_ms", stats_json(features)},
                      {"feature_energy_ms", stats_json(energy)},
                      {"gibbs_sweeps_ms", stats_json(sweeps)},
                      // the sensor, the ground plane, the levelling and the count scale
                      {"sensor_frame_ms", stats_json(frame)},
                      {"sensor_frame_share", stats_json(share(frame, total))}};
  if (a.point_labels) j["point_labels_ms"] = stats_json(point_labels);
  j["temporal"] = a.drive.on;
  if (fusion) {
    j["fusion_ms"] = stats_json(fusion_ms);
    j["fused_points"] = stats_json(fused);
  }
  session.finish(j);
}

}  // namespace

void register_bench_scans_commands(CommandGroups& groups) {
  static CommonOptions opts;
  static BenchScansArgs a;
  CLI::App* b = groups.bench->add_subcommand(
      "scans", "time one warmed classifier over logged scans (per-scan median, mean, max)");
  b->add_option("SCAN", a.scans,
                "point clouds (.bin, .pcd, .npy), directories of them or SemanticKITTI sequence "
                "folders, as classify takes them")
      ->required()
      ->expected(1, -1);
  b->add_option("--repeat", a.repeat, "classify each scan this many times")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  b->add_option("--interval-ms", a.interval_ms,
                "idle milliseconds between classify calls, not timed (a live sensor's pacing: "
                "the ROS node's clouds come 100 ms apart; 0: back to back)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  add_classify_flags(b, a.values);
  add_sensor_flags(b, a.sensor);
  b->add_flag("--point-labels", a.point_labels,
              "also label every point (included in the per-scan time; point_labels_ms apart)");
  add_temporal_flags(b, a.drive, false);
  add_common_options(b, opts);
  b->callback([b] { run_bench_scans(b, opts, a); });
}

}  // namespace vkt::cli
