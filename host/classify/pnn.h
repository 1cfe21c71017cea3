// SPDX-License-Identifier: Apache-2.0
// Probabilistic neural network (seed 002 Sec. 2.3-2.4, Eq. 10-16), one smoothing factor per
// feature group. The class sums run through the kernel-distance pass (kernel_distance.h).
//
// Reading of Eq. 11/14 chosen here: the class-conditional density is the Parzen estimate
//   f_i(x) = 1 / (m_i (2 pi)^(l/2) prod_g sigma_g^(l_g)) sum_j exp(-sum_g |x_g - x_ij,g|^2 / (2
//   sigma_g^2))
// and the posterior is P(C_i | x) = pi_i f_i(x) / sum_k pi_k f_k(x). With the default priors
// pi_i = m_i / M (the class frequencies of the training set) this is exactly Eq. 11/14 as
// printed (a plain sum over the class's samples, no 1/m_i), normalised over classes; given
// priors (e.g. uniform, the paper's "equally likely" case) weight the per-sample-averaged
// densities. The normalising constant is common to all classes, so it cancels in the
// posterior; it is kept in log_density. Decision (Eq. 12): the largest posterior; ties go to
// the smaller class index. Labels are any int32 values, kept sorted ascending as class indices.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "host/classify/kernel_distance.h"

namespace vkt::classify {

struct PnnModel {
  std::vector<int32_t> labels;   // class index -> label as given at fit
  std::vector<uint32_t> groups;  // dims per feature group
  std::vector<double> sigma;     // one per group
  std::vector<double> priors;    // one per class, sum 1
  KernelRefs refs;               // training vectors sorted by class (block = class)

  uint32_t classes() const { return uint32_t(labels.size()); }
  uint32_t dims() const { return refs.dims; }
};

struct PnnPrediction {
  std::vector<float> posteriors;    // N x classes
  std::vector<double> log_density;  // N x classes: log f_i(x), constant included
  std::vector<int32_t> labels;      // N, labels as given at fit
};

// Stores the (already preprocessed) training vectors by class. priors empty => class
// frequencies; otherwise one per class in ascending label order (normalised to sum 1).
PnnModel pnn_fit(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                 std::vector<uint32_t> groups, std::vector<double> sigma,
                 std::vector<double> priors = {});

// Per-dimension scale 1 / (sqrt(2) sigma_g) for the kernel-distance pass.
std::vector<float> pnn_scale(const std::vector<uint32_t>& groups, const std::vector<double>& sigma);

// From log class sums (N x classes, the pass's LogSum output) to posteriors and labels.
PnnPrediction pnn_from_log_sums(const PnnModel& model, std::span<const double> log_sums);

PnnPrediction pnn_predict_cpu(const PnnModel& model, std::span<const float> x);
PnnPrediction pnn_predict_vulkan(Context& ctx, const PnnModel& model, std::span<const float> x,
                                 Profiler* profiler = nullptr);

// Smoothing-factor selection on a validation set. Candidates per group: base_g * 10^t for 16
// t evenly spaced in [-2, 0.5], base_g = sqrt(sum of the training variances of group g).
// One group: a 1-D sweep. Several groups: first one common factor t for all groups, then two
// rounds of coordinate sweeps (each group's sigma with the others held), as 002 tunes sigma_f
// and sigma_t independently. Score: validation accuracy, ties broken by the mean log posterior
// of the true class. Every sweep is one GPU submission (one dispatch per candidate) when ctx is
// given, the CPU reference otherwise.
struct SigmaSweepResult {
  std::vector<double> sigma;
  double accuracy = 0;
  double mean_log_posterior = 0;
  uint32_t evaluations = 0;
};
SigmaSweepResult pnn_select_sigma(Context* ctx, PnnModel& model, std::span<const float> xv,
                                  std::span<const int32_t> yv, Profiler* profiler = nullptr);

}  // namespace vkt::classify
