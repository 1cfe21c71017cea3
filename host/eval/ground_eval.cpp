// SPDX-License-Identifier: Apache-2.0
#include "host/eval/ground_eval.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "host/eval/label_truth.h"
#include "host/grid/class_model.h"

namespace vkt::eval {

std::vector<uint8_t> ground_mask_from_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> labels,
                                             const grid::GridSpec& grid) {
  const size_t n = size_t(grid.cells_per_side());
  if (labels.size() != n * n) {
    throw std::invalid_argument(std::to_string(labels.size()) + " labels for a " +
                                std::to_string(n) + " x " + std::to_string(n) + " grid");
  }
  std::vector<uint8_t> mask(points.size(), kOutsideGrid);
  const grid::CellIndexer cells_of(grid);
  for (size_t i = 0; i < points.size(); ++i) {
    const int64_t c = cells_of.index(points[i].x, points[i].y);
    if (c < 0) continue;
    const uint8_t l = labels[size_t(c)];
    mask[i] = l == grid::kRoad || l == grid::kRough ? 1 : 0;
  }
  return mask;
}

namespace {
double ratio(uint64_t a, uint64_t b) { return b ? double(a) / double(b) : NAN; }
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }
}  // namespace

GroundEvaluation evaluate_ground(std::span<const uint8_t> ids, std::span<const uint8_t> predicted,
                                 std::span<const uint8_t> in_grid) {
  if (predicted.size() != ids.size() || (!in_grid.empty() && in_grid.size() != ids.size())) {
    throw std::invalid_argument(std::to_string(predicted.size()) + " predictions for " +
                                std::to_string(ids.size()) + " labelled points");
  }
  GroundEvaluation e;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (predicted[i] == kOutsideGrid || (!in_grid.empty() && in_grid[i] == kOutsideGrid)) {
      ++e.outside_grid;
      continue;
    }
    if (point_class(ids[i]) == PointClass::Unlabeled) {
      ++e.unlabeled;
      continue;
    }
    const bool truth = is_ground(ids[i]), pred = predicted[i] != 0;
    if (truth && pred) ++e.true_positive;
    if (!truth && pred) ++e.false_positive;
    if (truth && !pred) ++e.false_negative;
    if (!truth && !pred) ++e.true_negative;
  }
  e.precision = ratio(e.true_positive, e.true_positive + e.false_positive);
  e.recall = ratio(e.true_positive, e.true_positive + e.false_negative);
  e.f1 = ratio(2 * e.true_positive, 2 * e.true_positive + e.false_positive + e.false_negative);
  return e;
}

nlohmann::json GroundEvaluation::to_json() const {
  return {{"ground_precision", number(precision)},
          {"ground_recall", number(recall)},
          {"ground_f1", number(f1)},
          {"points",
           {{"true_positive", true_positive},
            {"false_positive", false_positive},
            {"false_negative", false_negative},
            {"true_negative", true_negative},
            {"unlabeled", unlabeled},
            {"outside_grid", outside_grid}}}};
}

namespace {
// The column of a point label in PointConfusion; throws for a value that is not one.
int predicted_column(uint8_t label) {
  if (label <= 4) return label;
  if (label == 255) return 5;
  throw std::invalid_argument("point label " + std::to_string(label) +
                              " is not 0..4 or 255 (point_labels.npy)");
}
}  // namespace

std::vector<uint8_t> ground_mask_from_point_labels(std::span<const uint8_t> point_labels) {
  std::vector<uint8_t> mask(point_labels.size());
  for (size_t i = 0; i < mask.size(); ++i) {
    const int c = predicted_column(point_labels[i]);
    mask[i] = c <= 1 ? 1 : c <= 3 ? 0 : kOutsideGrid;
  }
  return mask;
}

PointConfusion point_confusion(std::span<const uint8_t> ids, std::span<const uint8_t> labels) {
  if (ids.size() != labels.size())
    throw std::invalid_argument(std::to_string(labels.size()) + " point labels for " +
                                std::to_string(ids.size()) + " labelled points");
  PointConfusion c;
  for (size_t i = 0; i < ids.size(); ++i)
    ++c.count[int(point_class(ids[i]))][predicted_column(labels[i])];
  return c;
}

nlohmann::json PointConfusion::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : count) rows.push_back(std::vector<uint64_t>(r, r + kPredicted));
  return {{"truth", {"unlabeled", "road", "rough", "obstacle"}},
          {"predicted", {"road", "rough", "obstacle", "overhead", "outside", "invalid"}},
          {"counts", rows}};
}

}  // namespace vkt::eval
