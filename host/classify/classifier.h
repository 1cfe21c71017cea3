// SPDX-License-Identifier: Apache-2.0
// A whole classifier as `vkterrain classifier fit/predict` uses it: preprocessing (normaliser,
// PCA per feature group) + PNN or RBF-SVM, saved as a model directory:
//   MODEL_DIR/model.json      kind, labels, preprocessor, feature groups, PNN sigma/priors or
//                             SVM parameters, and the fit report (sigma sweep, explained variance)
//   MODEL_DIR/pnn_train.npy   PNN: the preprocessed training vectors, sorted by class (float32)
//   MODEL_DIR/svm.model       SVM: libsvm's own text format (svm-predict reads it, on
//                             preprocessed features)
// Predictions: posteriors N x classes (columns in ascending label order) and labels as given at
// fit. SVM labels are the argmax of the coupled probabilities (svm_predict_probability's).
// On Vulkan the projection and the kernel-distance pass are one submission.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/classify/pnn.h"
#include "host/classify/preprocess.h"
#include "host/classify/svm.h"

namespace vkt::classify {

struct FitOptions {
  std::string kind = "pnn";      // "pnn" or "svm"
  std::vector<uint32_t> groups;  // input columns per feature group (empty: one group)
  Normalisation normalisation = Normalisation::MinMax;
  PcaChoice pca;
  std::vector<double> sigma;   // PNN: one per group, or one for all; empty: sweep
  std::vector<double> priors;  // PNN: per class in ascending label order; empty: frequencies
  SvmParams svm;
};

struct ClassifierModel {
  std::string kind;
  Preprocessor pre;
  std::vector<int32_t> labels;  // ascending: the posterior columns
  std::optional<PnnModel> pnn;
  std::optional<SvmModel> svm;
  nlohmann::json report = nlohmann::json::object();
};

// x: N x dims raw features, y: N labels. Validation (xv, yv) may be empty; a PNN without sigma
// and without validation data holds out every 5th training row for the sweep (then keeps all
// rows in the model). ctx null: CPU for the sweep.
ClassifierModel fit_classifier(Context* ctx, std::span<const float> x, uint32_t dims,
                               std::span<const int32_t> y, const FitOptions& options,
                               std::span<const float> xv, std::span<const int32_t> yv,
                               Profiler* profiler = nullptr);

void save_classifier(const ClassifierModel& model, const std::string& dir);
ClassifierModel load_classifier(const std::string& dir);  // throws "<file>: <what is wrong>"

struct ClassifierOutput {
  std::vector<float> posteriors;  // N x classes
  std::vector<int32_t> labels;
};
ClassifierOutput predict_classifier(Context* ctx, const ClassifierModel& model,
                                    std::span<const float> x, Profiler* profiler = nullptr);

}  // namespace vkt::classify
