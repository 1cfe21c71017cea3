// SPDX-License-Identifier: Apache-2.0
// Model selection of the RBF SVM's (C, gamma) by grouped, stratified k-fold cross-validation.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "host/classify/svm_model.h"

namespace vkt::classify {

// Model selection as libsvm's guide recommends (Hsu, Chang and Lin, "A practical guide to SVM
// classification", and tools/grid.py): k-fold cross-validation on the training part over a grid
// of log2 C and log2 gamma; libsvm's default grid (C 2^-5..2^15, gamma 2^3..2^-15, step 2^2).
// Folds keep every group (e.g. the camera frames of one road patch) in one fold, stratified by
// the group's label (the label of its first row), groups shuffled with `seed`. The fold models
// are trained without probabilities (svm_train, probability 0) and predicted with svm_predict.
// Score: balanced accuracy (mean per-class recall). Best: the highest score; ties go to the
// smaller C, then the smaller gamma (the smoother model).
struct SvmGrid {
  std::vector<double> log2_C{-5, -3, -1, 1, 3, 5, 7, 9, 11, 13, 15};
  std::vector<double> log2_gamma{3, 1, -1, -3, -5, -7, -9, -11, -13, -15};
  uint32_t folds = 5;
  size_t max_rows = 0;  // > 0: the search uses every ceil(N / max_rows)-th row only (0: all rows)
};

struct SvmGridResult {
  double C = 0, gamma = 0, score = 0;
  std::vector<double> scores;  // log2_C.size() x log2_gamma.size()
  uint32_t folds = 0;          // folds used (at most the number of groups)
  size_t rows = 0;             // rows the search used
  // At the chosen (C, gamma): the label and the cross-validated prediction of each row used
  // (for a confusion matrix of held-out predictions).
  std::vector<int32_t> cv_labels, cv_predicted;
};

// groups: one id per row (any int32 values); empty: every row its own group. Needs at least two
// classes and two groups; throws std::invalid_argument otherwise. params: cache, eps, seed.
SvmGridResult svm_grid_search(std::span<const float> x, uint32_t dims,
                              std::span<const int32_t> labels, std::span<const int32_t> groups,
                              const SvmGrid& grid, const SvmParams& params);

// Row -> fold for k-fold cross-validation keeping each group (any int32 id; groups empty: each row
// its own) in one fold, stratified by the label of the group's first row, groups shuffled with
// `seed` and dealt round-robin. used = min(folds, groups); throws if fewer than two groups.
std::vector<uint32_t> group_folds(std::span<const int32_t> labels, std::span<const int32_t> groups,
                                  uint32_t folds, uint32_t seed, uint32_t& used);

}  // namespace vkt::classify
