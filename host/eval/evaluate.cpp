// SPDX-License-Identifier: Apache-2.0
#include "host/eval/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace vkt::eval {
namespace {
constexpr const char* kNames[4] = {"road", "rough", "obstacle", "unknown"};
double ratio(uint64_t a, uint64_t b) {
  return b ? double(a) / double(b) : std::numeric_limits<double>::quiet_NaN();
}
nlohmann::json number_or_null(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}
std::string percent(double v) {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * v);
  return buf;
}

// A truth obstacle cell is isolated when no cell of its 8-neighbourhood inside the grid is one.
bool isolated_obstacle(std::span<const uint8_t> truth, size_t rows, size_t cols, size_t r,
                       size_t c) {
  if (truth[r * cols + c] != 2) return false;
  for (size_t y = r ? r - 1 : 0; y <= std::min(rows - 1, r + 1); ++y)
    for (size_t x = c ? c - 1 : 0; x <= std::min(cols - 1, c + 1); ++x)
      if ((y != r || x != c) && truth[y * cols + x] == 2) return false;
  return true;
}
}  // namespace

Evaluation evaluate_labels(std::span<const uint8_t> truth, std::span<const uint8_t> labels) {
  if (truth.size() != labels.size()) {
    throw std::invalid_argument("truth has " + std::to_string(truth.size()) + " cells, labels " +
                                std::to_string(labels.size()));
  }
  Evaluation e;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kIgnoredTruth && labels[i] <= 3) {
      ++e.ignored_cells;
      continue;
    }
    if (truth[i] > 3 || labels[i] > 3) {
      throw std::invalid_argument("cell " + std::to_string(i) + ": class id " +
                                  std::to_string(std::max(truth[i], labels[i])) + " above 3");
    }
    ++e.confusion[truth[i]][labels[i]];
  }
  return evaluation_from_confusion(e.confusion, e.ignored_cells);
}

Evaluation evaluation_from_confusion(const std::array<std::array<uint64_t, 4>, 4>& confusion,
                                     uint64_t ignored_cells) {
  Evaluation e;
  e.confusion = confusion;
  e.ignored_cells = ignored_cells;
  for (const auto& row : confusion)
    for (uint64_t v : row) e.cells += v;
  uint64_t correct = 0;
  for (int c = 0; c < 4; ++c) {
    uint64_t row = 0, col = 0;
    for (int k = 0; k < 4; ++k) row += e.confusion[c][k], col += e.confusion[k][c];
    e.recall[c] = ratio(e.confusion[c][c], row);
    e.precision[c] = ratio(e.confusion[c][c], col);
    correct += e.confusion[c][c];
  }
  uint64_t drivable = 0, drivable_ok = 0;
  for (int t = 0; t < 2; ++t) {
    for (int p = 0; p < 4; ++p) drivable += e.confusion[t][p];
    drivable_ok += e.confusion[t][0] + e.confusion[t][1];
  }
  e.drivable_recall = ratio(drivable_ok, drivable);
  e.obstacle_recall = e.recall[2];
  e.accuracy = ratio(correct, e.cells);
  e.unknown_cells = e.confusion[3][3];
  e.observed_cells = e.cells - e.unknown_cells;
  e.observed_accuracy = ratio(correct - e.unknown_cells, e.observed_cells);
  return e;
}

nlohmann::json Evaluation::to_json() const {
  nlohmann::json j;
  j["classes"] = {"road", "rough", "obstacle", "unknown"};
  j["confusion"] = confusion;
  nlohmann::json r = nlohmann::json::object(), p = nlohmann::json::object();
  for (int c = 0; c < 4; ++c) {
    r[kNames[c]] = number_or_null(recall[c]);
    p[kNames[c]] = number_or_null(precision[c]);
  }
  j["recall"] = r;
  j["precision"] = p;
  j["drivable_recall"] = number_or_null(drivable_recall);
  j["obstacle_recall"] = number_or_null(obstacle_recall);
  j["accuracy"] = number_or_null(accuracy);
  j["cells"] = cells;
  j["observed_accuracy"] = number_or_null(observed_accuracy);
  j["observed_cells"] = observed_cells;
  j["unknown_cells"] = unknown_cells;
  j["ignored_cells"] = ignored_cells;
  return j;
}

std::string Evaluation::table() const {
  std::string out =
      "| truth \\ label | road | rough | obstacle | unknown | recall "
      "|\n|---|---|---|---|---|---|\n";
  char buf[256];
  for (int t = 0; t < 4; ++t) {
    std::snprintf(buf, sizeof buf, "| %s | %llu | %llu | %llu | %llu | ", kNames[t],
                  (unsigned long long)confusion[t][0], (unsigned long long)confusion[t][1],
                  (unsigned long long)confusion[t][2], (unsigned long long)confusion[t][3]);
    out += buf;
    out += percent(recall[t]) + " |\n";
  }
  out += "| precision |";
  for (int c = 0; c < 4; ++c) out += " " + percent(precision[c]) + " |";
  out += "  |\n\ndrivable recall " + percent(drivable_recall) + ", obstacle recall " +
         percent(obstacle_recall) + ", accuracy " + percent(observed_accuracy) + " over the " +
         std::to_string(observed_cells) + " observed cells (with points); " +
         std::to_string(unknown_cells) + " of " + std::to_string(cells) +
         " cells have no points (unknown in truth and labels)" +
         (ignored_cells ? "; " + std::to_string(ignored_cells) + " ignored cells left out" : "") +
         "\n";
  return out;
}

SegmentationScores segmentation_scores(const Evaluation& e, std::span<const uint8_t> truth,
                                       std::span<const uint8_t> labels, size_t rows, size_t cols) {
  if (truth.size() != rows * cols || labels.size() != rows * cols) {
    throw std::invalid_argument("truth " + std::to_string(truth.size()) + " and labels " +
                                std::to_string(labels.size()) + " cells are not " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  }
  SegmentationScores s;
  double sum = 0;
  int defined = 0;
  for (int c = 0; c < 3; ++c) {
    uint64_t union_cells = 0;  // TP + FP + FN: truth c or label c
    for (int k = 0; k < 4; ++k) union_cells += e.confusion[c][k] + e.confusion[k][c];
    union_cells -= e.confusion[c][c];
    s.iou[c] = ratio(e.confusion[c][c], union_cells);
    if (!std::isnan(s.iou[c])) sum += s.iou[c], ++defined;
  }
  s.mean_iou = defined ? sum / defined : std::numeric_limits<double>::quiet_NaN();
  s.rough_recall = e.recall[1];
  s.obstacle_precision = e.precision[2];
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < cols; ++c) {
      if (!isolated_obstacle(truth, rows, cols, r, c)) continue;
      ++s.isolated_obstacles;
      s.isolated_kept += labels[r * cols + c] == 2;
    }
  }
  s.isolated_obstacle_recall = ratio(s.isolated_kept, s.isolated_obstacles);
  return s;
}

nlohmann::json SegmentationScores::to_json() const {
  nlohmann::json j;
  j["iou"] = {{"road", number_or_null(iou[0])},
              {"rough", number_or_null(iou[1])},
              {"obstacle", number_or_null(iou[2])}};
  j["mean_iou"] = number_or_null(mean_iou);
  j["rough_recall"] = number_or_null(rough_recall);
  j["obstacle_precision"] = number_or_null(obstacle_precision);
  j["isolated_obstacles"] = {{"cells", isolated_obstacles}, {"kept", isolated_kept}};
  j["isolated_obstacle_recall"] = number_or_null(isolated_obstacle_recall);
  return j;
}

std::string SegmentationScores::summary() const {
  return "IoU road " + percent(iou[0]) + ", rough " + percent(iou[1]) + ", obstacle " +
         percent(iou[2]) + ", mean " + percent(mean_iou) + "; rough recall " +
         percent(rough_recall) + ", obstacle precision " + percent(obstacle_precision) +
         "\nisolated obstacles (truth obstacle cells without an obstacle neighbour) kept " +
         std::to_string(isolated_kept) + " of " + std::to_string(isolated_obstacles) + " (" +
         percent(isolated_obstacle_recall) + ")\n";
}

}  // namespace vkt::eval
