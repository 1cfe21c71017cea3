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

}  // namespace vkt::eval
