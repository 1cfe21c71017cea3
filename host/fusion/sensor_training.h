// SPDX-License-Identifier: Apache-2.0
// Each sensor's classifier in pipeline B (pipeline.h): the rows of its training patches,
// labelled with their patch's true terrain; [0,1] normalisation and PCA fitted on them; an SVM
// with probabilities (C and gamma by a cross-validated grid search, folds by stretch); its labels
// of every row; held-out labels of the training patches for the fusion's choice (fusion_choice.h);
// and the factor of its confidences in the chain MRF.
#pragma once
#include <cstdint>
#include <vector>

#include "host/classify/svm.h"
#include "host/fusion/pipeline.h"

namespace vkt::fusion {

// An SVM prediction as probabilities in terrain order (rows x 4; terrains the model lacks get 0)
// and labels = their argmax (ties to the smaller terrain id).
void terrain_probabilities(const classify::SvmModel& model, const classify::SvmPrediction& pred,
                           std::vector<int32_t>& label, std::vector<float>& probs);

struct SensorPrediction {
  std::vector<int32_t> label;  // per row
  std::vector<float> probs;    // rows x 4, terrain order
};

// Sensor s's classifier trained on the rows of f whose patch is a training patch (test[j] == 0,
// truth[j] >= 0): fills `out`'s row counts, dimensions, C, gamma, the grid search's score and
// confusion and (choose_by_cv) the held-out labels cv_patches, and `trained`'s normalisation,
// PCA and SVM; returns its prediction of every row of f (on the device when ctx is given).
// Throws std::runtime_error when the training patches hold fewer than two terrains.
SensorPrediction train_sensor(int s, const SensorFeatures& f, const std::vector<int32_t>& truth,
                              const std::vector<uint8_t>& test, const FuseConfig& config,
                              Context* ctx, Profiler* profiler, SensorOutcome& out,
                              SensorModel& trained);

// Per label the sensor gives: reliability_weight of that label's recall (recall true: held-out
// rows of terrain L predicted L) or precision (rows predicted L that are L) in its grid search's
// confusion, `fallback` where the label has no such row.
LabelWeights confusion_label_weights(const SensorOutcome& o, bool recall, double fallback);

// FuseConfig::sensor_weights for one sensor: sets o.weight (w_s: 1 for Probability, else
// reliability_weight(cv_score)) and o.label_weight (w_s per label, or per class).
void set_configured_weights(SensorOutcome& o, FuseConfig::SensorWeights weights);

}  // namespace vkt::fusion
