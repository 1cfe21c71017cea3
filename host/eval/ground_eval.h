// SPDX-License-Identifier: Apache-2.0
// Point-level ground segmentation scores, as ground-segmentation benchmarks report them
// (`vkterrain eval --points --point-labels`): a point is truly ground when its learning id is
// road, parking, sidewalk, other-ground or terrain (host/eval/label_truth.h); unlabeled points
// and points outside the grid do not count. A point is predicted ground when its cell is
// labelled road or rough (ground_mask_from_labels), or by a per-point mask from another method
// (Patchwork++'s, perf/), scored on the same points.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"

namespace vkt::eval {

constexpr uint8_t kOutsideGrid = 2;  // ground_mask_from_labels: the point has no cell

// Per point 1 (its cell is road or rough), 0 (obstacle or unknown) or kOutsideGrid.
// Throws std::invalid_argument when labels is not the grid's size.
std::vector<uint8_t> ground_mask_from_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> labels,
                                             const grid::GridSpec& grid);

struct GroundEvaluation {
  uint64_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  uint64_t unlabeled = 0, outside_grid = 0;  // left out
  double precision = 0, recall = 0, f1 = 0;  // NaN when undefined (null in JSON)
  nlohmann::json to_json() const;            // ground_precision, ground_recall, ground_f1, ...
};

// predicted[i]: 0 not ground, 1 ground, kOutsideGrid left out. in_grid (optional, same size):
// points whose value there is kOutsideGrid are left out too (scores another method's mask on
// the points our grid covers). Throws std::invalid_argument when sizes differ.
GroundEvaluation evaluate_ground(std::span<const uint8_t> learning_ids,
                                 std::span<const uint8_t> predicted,
                                 std::span<const uint8_t> in_grid = {});

// Per-point labels (host/mrf/point_labels.h: 0 road, 1 rough, 2 obstacle, 3 overhead, 4
// outside the grid, 255 invalid) as a ground mask: 0/1 ground, 2..3 not ground, 4 and 255
// kOutsideGrid (left out). Throws std::invalid_argument naming a value outside that set.
std::vector<uint8_t> ground_mask_from_point_labels(std::span<const uint8_t> point_labels);

// Points per true class (unlabeled, road ground, rough ground, obstacle: point_class of the
// learning id) and predicted point label (road, rough, obstacle, overhead, outside, invalid).
struct PointConfusion {
  static constexpr int kTruth = 4, kPredicted = 6;
  uint64_t count[kTruth][kPredicted] = {};
  nlohmann::json to_json() const;  // {"truth": [...], "predicted": [...], "counts": [[...]]}
};
// Throws std::invalid_argument when the sizes differ or a label is outside the set above.
PointConfusion point_confusion(std::span<const uint8_t> learning_ids,
                               std::span<const uint8_t> point_labels);

}  // namespace vkt::eval
