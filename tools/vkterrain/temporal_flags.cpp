// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/temporal_flags.h"

#include "host/grid/model_names.h"

#include <map>
#include <memory>
#include <string>

namespace vkt::cli {

void add_temporal_flags(CLI::App* app, TemporalRun& run, bool map_out) {
  temporal::TemporalOptions& o = run.options;
  app->add_flag("--temporal", run.on,
                "terrain over a drive: classify each scan with the points of the scans before "
                "it, moved by the poses (host/temporal/README.md); scans in order");
  app->add_option("--poses", run.poses,
                  "with --temporal: one row-major 3 x 4 sensor-to-world pose a line, one a scan "
                  "(default: each sequence folder's poses.txt, camera frame, through calib.txt's "
                  "Tr:)");
  if (map_out)
    app->add_option("--odom-frame", run.odom_frame,
                    "with --temporal and a bag: the poses are this frame -> the cloud's frame at "
                    "the cloud's stamp, from the bag's /tf and /tf_static (through tf2)")
        ->capture_default_str();
  if (map_out)
    app->add_option("--map-out", run.map_out,
                    "with --temporal: also write the drive's map in the world frame (labels.npy, "
                    "labels.png, map.pgm, map.yaml; with --layers also ground_height.npy, "
                    "max_height.npy in world heights and point_count.npy) into this directory");
  if (map_out)
    app->add_option("--fused-out", run.fused_out,
                    "with --temporal: also write each scan's fused points (the scan's, then the "
                    "earlier scans' in its sensor frame) as DIR/<scan>/scan.bin, for `vkterrain "
                    "train --scans` on fused cells (perf/temporal/temporal_eval.py)");
  app->add_option("--temporal-max-age", o.max_age, "with --temporal: frames a point is kept")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app->add_option("--temporal-fill-below", o.fill_below,
                  "with --temporal: earlier points go only into world cells where the scan has "
                  "fewer returns than this")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  const std::map<std::string, temporal::FillRule> rules = {{"world", temporal::FillRule::World},
                                                           {"sensor", temporal::FillRule::Sensor},
                                                           {"both", temporal::FillRule::Both}};
  app->add_option(
         "--temporal-fill-in", o.fill_in,
         "with --temporal: where --temporal-fill-below counts the scan's returns: the "
         "world cell of the stored point, the sensor cell it falls into (default), or both")
      ->transform(CLI::CheckedTransformer(rules, CLI::ignore_case));
  app->add_option("--temporal-range", o.use_range_m,
                  "with --temporal: earlier points go to the classifier only within this "
                  "horizontal range of the sensor, m (default inf: the whole grid)")
      ->check(CLI::PositiveNumber);
  app->add_option("--temporal-points", o.points_per_cell,
                  "with --temporal: points kept per world cell")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_flag("--carry-labels", run.carry_labels,
                "with --temporal: the previous labels as a prior: a cell without returns of the "
                "scan takes the label its world cell got when a scan last had "
                "--carry-strong returns there, if at most --carry-max-age scans ago "
                "(host/temporal/label_carry.h)");
  app->add_option("--carry-strong", run.carry.strong_returns,
                  "with --carry-labels: own returns a cell needs for its label to be remembered")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app->add_option("--carry-max-age", run.carry.max_age,
                  "with --carry-labels: scans a remembered label is used for")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  const std::map<std::string, temporal::LabelCarryOptions::Rule> carry_rules = {
      {"any", temporal::LabelCarryOptions::Rule::Any},
      {"drivable-first", temporal::LabelCarryOptions::Rule::DrivableFirst}};
  app->add_option("--carry-rule", run.carry.rule,
                  "with --carry-labels: any (a remembered label replaces the classifier's) or "
                  "drivable-first (the default: a remembered obstacle only fills a cell left "
                  "unknown)")
      ->transform(CLI::CheckedTransformer(carry_rules, CLI::ignore_case));
  app->add_option("--own-model", run.own_model,
                  "with --temporal: a second class model (a built-in name or a file) for the "
                  "cells with --own-min returns of the scan itself or more; the --model scores "
                  "the rest (host/temporal/README.md \"Two class models\")");
  app->add_option("--own-min", run.own_min,
                  "with --own-model: the scan's own returns a cell needs for that model")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app->add_flag("--own-features", run.own_features,
                "with --own-model: those cells' features from the scan's own points alone (a "
                "second feature pass; default: from the fused points)");
  app->add_flag(
      "--no-carve", [&o](int64_t) { o.carve = false; },
      "with --temporal: keep stored points the scan's beams pass through (for "
      "comparison: moving objects then leave trails until they age out)");
}

void apply_own_model(const TemporalRun& run, mrf::ClassifierOptions& options) {
  if (run.own_model.empty()) {
    if (run.own_features) throw CLI::ValidationError("--own-features", "needs --own-model");
    return;
  }
  if (!run.on) throw CLI::ValidationError("--own-model", "needs --temporal");
  try {
    options.own_cell_model =
        std::make_shared<const grid::ClassModel>(grid::class_model_named(run.own_model));
  } catch (const std::exception& e) {
    throw CLI::ValidationError("--own-model", e.what());
  }
  options.own_cell_min = run.own_min;
  options.own_cell_features = run.own_features;
}

}  // namespace vkt::cli
