// SPDX-License-Identifier: Apache-2.0
// Stratified k-fold cross-validation of a whole classifier (classifier.h: normaliser, optional PCA,
// PNN or RBF-SVM), with everything that is fitted fitted inside each training fold only:
//   * folds: group_folds (svm_grid.h) with every row its own group: per class, the rows shuffled
//     with `seed` and dealt round-robin, so each fold holds every class in proportion;
//   * per fold, on its training rows only: the normaliser and PCA; the SVM's (C, gamma) by
//     svm_grid_search (an inner stratified k-fold on those rows, libsvm's grid); the PNN's sigma
//     by fit_classifier's sweep (every 5th training row held out);
//   * the held-out fold is predicted once, by the model fitted without it.
// Accuracy: held-out predictions right / rows. Per-class recall and the confusion matrix
// (rows: truth, columns: predicted, both in ascending label order) over all folds.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/classify/classifier.h"
#include "host/classify/svm_grid.h"

namespace vkt::classify {

struct CvOptions {
  std::string model = "svm";  // "svm" or "pnn"
  uint32_t folds = 10;
  uint32_t seed = 1;
  Normalisation normalisation = Normalisation::ZScore;
  PcaChoice pca;
  SvmGrid grid;  // the inner search (grid.folds inner folds)
};

struct CvFold {
  size_t train_rows = 0, test_rows = 0;
  double accuracy = 0;
  double C = 0, gamma = 0;    // SVM: chosen inside the fold
  std::vector<double> sigma;  // PNN: chosen inside the fold
  Preprocessor pre;           // fitted on the fold's training rows
};

struct CvResult {
  uint32_t folds = 0;
  std::vector<int32_t> labels;     // ascending
  std::vector<uint32_t> fold;      // per row
  std::vector<int32_t> predicted;  // per row, held out
  double accuracy = 0;
  std::vector<double> per_class_recall;  // per label
  std::vector<std::vector<uint32_t>> confusion;
  std::vector<CvFold> fold_detail;
};

// x: N x dims raw features, y: N labels. Throws std::invalid_argument on bad sizes, fewer than
// two classes, or a class with fewer rows than folds.
CvResult cross_validate(Context* ctx, std::span<const float> x, uint32_t dims,
                        std::span<const int32_t> y, const CvOptions& options,
                        Profiler* profiler = nullptr);

}  // namespace vkt::classify
