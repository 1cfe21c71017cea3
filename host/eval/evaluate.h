// SPDX-License-Identifier: Apache-2.0
// Label maps against ground truth (`vkterrain eval`, the quality tests, `vkterrain demo`).
// confusion[t][p] counts cells of truth class t labelled p (ids 0 road, 1 rough, 2 obstacle,
// 3 unknown). recall[c] = confusion[c][c] / sum_p confusion[c][p]; precision[c] =
// confusion[c][c] / sum_t confusion[t][c] (NaN when the denominator is 0, null in JSON).
// drivable_recall: of the truth road-or-rough cells, the fraction labelled road or rough (000's
// "drivable"); obstacle_recall = recall[obstacle]. Truth cells holding kIgnoredTruth (255, the
// "ignored" cells of truth from point labels, host/eval/label_truth.h) are left out and counted.
// Observed cells are those with points: a truth or a label other than unknown. Most of a 100 m
// grid has no points (unknown in both, trivially right), so observed_accuracy is the figure to
// read; accuracy counts every cell and is kept for comparison with earlier runs.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

namespace vkt::eval {

constexpr uint8_t kIgnoredTruth = 255;  // == kIgnored (label_truth.h)

struct Evaluation {
  std::array<std::array<uint64_t, 4>, 4> confusion{};
  std::array<double, 4> recall{}, precision{};
  double drivable_recall = 0, obstacle_recall = 0;
  double accuracy = 0;                     // over all cells
  double observed_accuracy = 0;            // over the observed cells
  uint64_t cells = 0, observed_cells = 0;  // cells scored (ignored ones left out)
  uint64_t ignored_cells = 0;              // truth kIgnoredTruth, left out
  uint64_t unknown_cells = 0;              // unknown in both truth and labels
  nlohmann::json to_json() const;
  std::string table() const;  // Markdown: confusion matrix, precision, recall, summary line
};

// Throws std::invalid_argument when the sizes differ or a label is above 3.
Evaluation evaluate_labels(std::span<const uint8_t> truth, std::span<const uint8_t> labels);
// Every ratio from the counts (e.g. confusion summed over several scans).
Evaluation evaluation_from_confusion(const std::array<std::array<uint64_t, 4>, 4>& confusion,
                                     uint64_t ignored_cells = 0);

// What segmentation benchmarks report beside the confusion (`vkterrain eval`, issue 25):
//   iou[c] = TP / (TP + FP + FN) of road, rough and obstacle over the cells the Evaluation
//     scored (ignored truth left out; a truth or label unknown counts against the other class),
//     NaN when TP + FP + FN = 0; mean_iou: the mean of the defined ones (NaN if none).
//   rough_recall = recall[rough], obstacle_precision = precision[obstacle].
//   isolated obstacles: truth obstacle cells none of whose 8 neighbours (inside the grid) is a
//     truth obstacle (a pole, a trunk, a post: seed 000 asks that they stay obstacles); kept when
//     labelled obstacle; isolated_obstacle_recall = kept / cells (NaN without any).
struct SegmentationScores {
  std::array<double, 3> iou{};
  double mean_iou = 0, rough_recall = 0, obstacle_precision = 0;
  uint64_t isolated_obstacles = 0, isolated_kept = 0;
  double isolated_obstacle_recall = 0;
  nlohmann::json to_json() const;  // iou {road, rough, obstacle}, mean_iou, rough_recall, ...
  std::string summary() const;     // two lines of text
};

// truth and labels are rows x cols (row-major), e the Evaluation of the same pair. Throws
// std::invalid_argument when a size is not rows x cols.
SegmentationScores segmentation_scores(const Evaluation& e, std::span<const uint8_t> truth,
                                       std::span<const uint8_t> labels, size_t rows, size_t cols);

}  // namespace vkt::eval
