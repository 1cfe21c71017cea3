// Class models of pipeline A: per class (road, rough, obstacle) and per used cell feature, the
// mean and standard deviation of the feature over training cells ("initial learning", 000
// Sec. III, feeding the Gaussian feature energy of its Eq. 4).
//
// JSON format (version 1), written by save() and `vkterrain train`:
//   {
//     "format": "vkterrain-class-model",
//     "version": 1,
//     "classes": ["road", "rough", "obstacle"],
//     "features": ["height_std", "height_disturbance", ...],  // names from cell_feature_names()
//     "mean":   {"road": [...], "rough": [...], "obstacle": [...]},  // one value per feature
//     "stddev": {"road": [...], "rough": [...], "obstacle": [...]},  // > 0
//     "training": {"scans": 12, "cells": {"road": 1234, "rough": ..., "obstacle": ...}}  // optional
//   }
// feature_index is derived from the names on load (an optional "feature_index" array must agree).
// Training uses only cells with at least one point (count > 0) whose truth is 0, 1 or 2;
// standard deviations are population ones, floored at kMinStddev.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "host/grid/cell_features.h"

namespace vkt::grid {

enum Terrain : uint8_t { kRoad = 0, kRough = 1, kObstacle = 2, kUnknown = 3 };
const char* terrain_name(int terrain);  // "road", "rough", "obstacle", "unknown"

constexpr float kMinStddev = 1e-3f;

struct ClassModel {
  int version = 1;
  std::vector<std::string> features;  // names feeding the energy
  std::vector<int> feature_index;     // into cell_feature_names()
  std::array<std::vector<float>, 3> mean, stddev;  // per class road/rough/obstacle, per used feature
  size_t training_scans = 0;
  std::array<size_t, 3> training_cells{};

  // Throws std::runtime_error "<path>: <what is wrong>" for unreadable files, bad JSON, another
  // format or version, unknown feature names, wrong array lengths, non-positive stddev.
  static ClassModel load(const std::string& path);
  static ClassModel from_json(const std::string& text, const std::string& name);
  void save(const std::string& path) const;
  std::string to_json() const;
  // Embedded default (host/grid/builtin_model.inc), trained on simulated scans; README says how.
  static ClassModel builtin();
  void validate(const std::string& name) const;
};

// The default features of a new model (those that separate the classes without depending on
// the sensor height): height_std, height_range, height_disturbance, max_step,
// height_above_ground.
std::vector<std::string> default_model_features();

// truths[i] is rows x cols class ids of features[i] (same orientation). Throws
// std::invalid_argument on mismatched sizes, unknown features or a class without cells.
ClassModel train_class_model(const std::vector<CellFeatures>& features,
                             const std::vector<std::vector<uint8_t>>& truths,
                             const std::vector<std::string>& feature_names);

}  // namespace vkt::grid
