// SPDX-License-Identifier: Apache-2.0
// Class models of pipeline A: per class (road, rough, obstacle) and per used cell feature, the
// mean and standard deviation of the feature over training cells ("initial learning", 000
// Sec. III, feeding the Gaussian feature energy of its Eq. 4).
//
// JSON format (version 2; version 1 is the same without "class_offset"), written by save() and
// `vkterrain train`:
//   {
//     "format": "vkterrain-class-model",
//     "version": 1,
//     "classes": ["road", "rough", "obstacle"],
//     "features": ["height_std", "height_disturbance", ...],  // names from cell_feature_names()
//     "mean":   {"road": [...], "rough": [...], "obstacle": [...]},  // one value per feature
//     "stddev": {"road": [...], "rough": [...], "obstacle": [...]},  // > 0
//     "class_offset": {"road": 0, "rough": 0, "obstacle": -1.5},  // version 2, optional: added to
//     Ef "training": {"scans": 12, "cells": {"road": 1234, "rough": ..., "obstacle": ...}}  //
//     optional
//   }
// feature_index is derived from the names on load (an optional "feature_index" array must agree).
// Training uses only cells with at least one point (count > 0) whose truth is 0, 1 or 2;
// standard deviations are population ones, floored at kMinStddev.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "host/grid/cell_features.h"

namespace vkt::grid {

enum Terrain : uint8_t { kRoad = 0, kRough = 1, kObstacle = 2, kUnknown = 3 };
const char* terrain_name(int terrain);               // "road", "rough", "obstacle", "unknown"
int model_class_from_name(const std::string& name);  // 0, 1, 2 for road, rough, obstacle; else -1

constexpr float kMinStddev = 1e-3f;

constexpr int kClassModelVersion = 2;  // written by save(); versions 1 and 2 load

struct ClassModel {
  int version = kClassModelVersion;
  std::vector<std::string> features;  // names feeding the energy
  std::vector<int> feature_index;     // into cell_feature_names()
  std::array<std::vector<float>, 3> mean,
      stddev;  // per class road/rough/obstacle, per used feature
  // Version 2: per class road/rough/obstacle a constant added to the feature energy Ef (a class
  // prior / cost offset, chosen on validation scans; host/mrf/README.md). Version 1: all 0.
  std::array<float, 3> class_offset{};
  // Version 2: mixture components (empty: one Gaussian per class, mean/stddev above). Each is a
  // Gaussian over `features` of the class's training cells whose split feature lies in
  // [from, to); weight = its share of the class's cells. The energy takes, per class, the
  // least (Eq. 4 of a component - log weight) (host/mrf/README.md "Class model").
  struct SplitRange {
    std::string feature;
    float from = -INFINITY, to = INFINITY;  // [from, to); +-inf at the ends
  };
  struct Component {
    int cls = 0;
    std::vector<SplitRange> splits;  // the cell features the class was split on, and ranges
    float weight = 1.0f;
    // Point-count band (a split on "count"): the component scores only cells whose count is in
    // [count_from, count_to); +-inf: every cell.
    float count_from = -INFINITY, count_to = INFINITY;
    float offset = 0.0f;  // energy added to this component (a per-band class offset)
    size_t cells = 0;
    std::vector<float> mean, stddev;
  };
  std::vector<Component> components;
  // Version 2, optional ("point_filter": {"max_z": Z}): points with z > max_z (sensor frame, m)
  // are left out before binning, in training and classification alike, so that canopies, roofs
  // and signs over the road do not make the cells under them look like obstacles (real scans;
  // host/grid/README.md "Real scans"). +inf: every point is used (the simulator's model).
  float max_z = INFINITY;
  // Version 2, optional ("point_filter": {"height_cap_m": H}): the overhead cut of the features
  // the model was trained on (GridSpec::height_cap_m: points more than H above their cell's
  // lowest point are left out); classification uses the model's. +inf: none.
  float height_cap_m = INFINITY;
  // Version 2, optional ("ground_window_m": W): the ground window the model's features were
  // made with (GridSpec::ground_window_m, `train --ground-window`); classification uses the
  // model's, as it does height_cap_m. NaN: the default window (every model before this key).
  float ground_window_m = NAN;
  // Version 2, optional ("heights": "ground"): the model was trained on scans levelled to their
  // ground plane (host/sensors scan_frame.h: z = height above the plane found per scan, or
  // given), so its heights and max_z are above the ground, and classification levels each scan
  // the same way. false ("heights" absent, every older model file): heights in the sensor frame,
  // the scan is binned as read.
  bool ground_frame = false;
  // Version 2, optional ("sweeps": {"t0", "rate", "tmin", "stop_fraction"}): the annealing
  // schedule to classify with (host/mrf use_model_sweeps; the caller's own options win).
  // Unset: the MRF's defaults (t0 3, rate 0.96, tmin 0.05, no early stop).
  struct Sweeps {
    bool set = false;
    float t0 = 0, rate = 0, tmin = 0;
    double stop_fraction = 0;
  } sweeps;
  // Version 2, optional ("obstacle_lock": M): the energy's obstacle lock margin
  // (host/mrf/energy.h EnergyModel::obstacle_lock). +inf: off.
  float obstacle_lock = INFINITY;
  size_t training_scans = 0;
  std::array<size_t, 3> training_cells{};

  // Throws std::runtime_error "<path>: <what is wrong>" for unreadable files, bad JSON, another
  // format or version, unknown feature names, wrong array lengths, non-positive stddev.
  static ClassModel load(const std::string& path);
  static ClassModel from_json(const std::string& text, const std::string& name);
  void save(const std::string& path) const;
  std::string to_json() const;
  // Embedded model trained on simulated scans (host/grid/builtin_model.inc; README says how):
  // `demo`, Table I and the simulator's quality runs use it.
  static ClassModel builtin();
  // Embedded model trained on real labelled HDL-64E scans (host/grid/builtin_real_model.inc,
  // README "Real scans" says on which): the default of `classify`.
  static ClassModel builtin_real();
  // "real" and "sim": the embedded models; anything else is a path for load().
  static ClassModel named(const std::string& name_or_path);
  void validate(const std::string& name) const;
};

// The default features of a new model (those that separate the classes without depending on
// the sensor height): height_std, height_range, height_disturbance, max_step,
// height_above_ground.
std::vector<std::string> default_model_features();

// A class split into mixture components by one cell feature at the given increasing edges
// (edges {a, b}: components f < a, a <= f < b, f >= b). Parsed from "class:feature:a,b".
struct ComponentSplit {
  int cls = 0;
  std::string feature;
  std::vector<float> edges;
};
ComponentSplit parse_component_split(const std::string& spec);  // throws std::invalid_argument
// Sets the offset of class cls's components per point-count band, in band order (the model's
// components are stored band by band); throws std::invalid_argument when the numbers differ.
void apply_band_offsets(ClassModel& m, int cls, const std::vector<float>& offsets);
// The road/rough prior (MAP between the two drivable classes): class_offset[road] =
// -log(n_road / (n_road + n_rough)), class_offset[rough] likewise, from training_cells; the
// obstacle offset is left as it is (obstacles are scored cost-sensitively, not by frequency).
// Throws std::invalid_argument when the model has no road or no rough training cells.
void apply_drivable_prior(ClassModel& m);
// "CLASS:V1,V2,..." -> the class id and the offsets; throws std::invalid_argument.
std::pair<int, std::vector<float>> parse_band_offsets(const std::string& spec);
// Components with fewer training cells than this are left out (their Gaussian would be noise).
constexpr size_t kMinComponentCells = 30;

// truths[i] is rows x cols class ids of features[i] (same orientation). Throws
// std::invalid_argument on mismatched sizes, unknown features or a class without cells.
// With splits: the model also gets mixture components (version 2). robust: each Gaussian's mean
// and deviation are the median and 1.4826 x the median absolute deviation of its cells' values
// (a few far-off cells, such as walls and cars in the truth's ground cells, no longer widen the
// Gaussian of the many); else the mean and population deviation. Non-finite values are skipped.
ClassModel train_class_model(const std::vector<CellFeatures>& features,
                             const std::vector<std::vector<uint8_t>>& truths,
                             const std::vector<std::string>& feature_names,
                             const std::vector<ComponentSplit>& splits = {}, bool robust = false);

}  // namespace vkt::grid
