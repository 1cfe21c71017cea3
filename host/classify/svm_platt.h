// SPDX-License-Identifier: Apache-2.0
// Platt's sigmoids of the SVM's pairs, refitted on grouped cross-validation folds.
#pragma once
#include <cstdint>
#include <span>

#include "host/classify/svm_model.h"

namespace vkt::classify {

// libsvm's sigmoid_train (Platt, with Lin, Lin and Weng's Newton method and targets):
// P(positive | f) = 1 / (1 + exp(A f + B)).
void platt_fit(std::span<const double> decision, std::span<const uint8_t> positive, double& A,
               double& B);

// svm_fit, then Platt's sigmoids refitted on the decision values of a k-fold cross-validation
// whose folds keep every group in one fold (group_folds; fold models with the same C and gamma,
// no probabilities). libsvm fits them on 5 random row folds: the rows of one group (neighbouring
// road patches of one stretch, the frames of one patch) then sit on both sides of a fold, the
// held-out decision values are as good as on training data and the sigmoids come out too steep
// (over-confident). A pair without held-out decision values of both its classes keeps libsvm's.
SvmModel svm_fit_grouped(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                         std::span<const int32_t> groups, const SvmParams& params,
                         uint32_t folds = 5);

}  // namespace vkt::classify
