// SPDX-License-Identifier: Apache-2.0
// RBF C-SVC: trained by libsvm (svm_train, probability estimates on, srand(seed) first so the
// internal 5-fold cross-validation for Platt's sigmoids is reproducible); predicted on the GPU
// through the kernel-distance pass in Weighted mode.
//
// Decision value of pair (i, j), i < j, as libsvm's svm_predict_values:
//   dec_ij(x) = sum_{s in class i} coef[j-1][s] K(x, s) + sum_{s in class j} coef[i][s] K(x, s) -
//   rho_ij
// with K = exp(-gamma |x - s|^2). The pass gives, per query and per class c, the C-1 sums
// sum_{s in c} coef[w][s] K(x, s) (w = 0..C-2); the host combines them into pairs.
// Labels: "vote" labels are libsvm's svm_predict (one-vs-one voting, ties to the earlier class
// in the model's label order); "probability" labels are svm_predict_probability's (argmax of
// the coupled probabilities). Probabilities: Platt's sigmoid per pair clamped to
// [1e-7, 1 - 1e-7], then Wu-Lin-Weng coupling (libsvm's multiclass_probability, reproduced
// here in double; with two classes the pair sigmoid itself, as libsvm 3.24).
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/classify/kernel_distance.h"

struct svm_model;

namespace vkt::classify {

struct SvmParams {
  double C = 1.0;
  double gamma = 0.0;  // 0: libsvm's default 1 / dims
  uint32_t seed = 1;
  double cache_mb = 100.0;
  double eps = 1e-3;
};

class SvmModel {
 public:
  SvmModel() = default;
  explicit SvmModel(
      svm_model* owned);  // takes ownership; checks it is an RBF C-SVC with probabilities
  SvmModel(SvmModel&&) noexcept;
  SvmModel& operator=(SvmModel&&) noexcept;
  ~SvmModel();

  static SvmModel load(const std::string& path);  // libsvm's text format
  void save(const std::string& path) const;
  // Widens the model to `dims` features (libsvm files omit trailing features no SV uses).
  void pad_to(uint32_t dims);

  const svm_model* raw() const { return model_; }
  uint32_t classes() const { return classes_; }
  uint32_t pairs() const { return classes_ * (classes_ - 1) / 2; }
  uint32_t dims() const { return dims_; }
  double gamma() const { return gamma_; }
  uint32_t support_vectors() const { return refs_.rows(); }
  const std::vector<int32_t>& labels() const { return labels_; }  // libsvm's model label order
  const KernelRefs& refs() const { return refs_; }  // SVs by class, coef = sv_coef transposed
  const std::vector<double>& rho() const { return rho_; }
  const std::vector<double>& prob_a() const { return prob_a_; }
  const std::vector<double>& prob_b() const { return prob_b_; }
  // Replaces Platt's sigmoid (A, B) of every pair (libsvm's pair order), in the model too.
  void set_sigmoids(const std::vector<double>& a, const std::vector<double>& b);

 private:
  void extract();
  svm_model* model_ = nullptr;
  uint32_t classes_ = 0, dims_ = 0;
  double gamma_ = 0;
  std::vector<int32_t> labels_;
  std::vector<double> rho_, prob_a_, prob_b_;
  KernelRefs refs_;
  std::shared_ptr<void> storage_;  // training nodes a freshly trained model points into
  friend SvmModel svm_fit(std::span<const float>, uint32_t, std::span<const int32_t>,
                          const SvmParams&);
};

// x: N x dims (preprocessed). Needs at least two classes.
SvmModel svm_fit(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                 const SvmParams& params);

struct SvmPrediction {
  uint32_t classes = 0, pairs = 0;
  std::vector<double> decision;  // N x pairs, libsvm's pair order (0,1), (0,2), ..., (1,2), ...
  std::vector<double> probabilities;  // N x classes, in the model's label order
  std::vector<int32_t> vote_labels, probability_labels;
};

// Fills labels and probabilities from decision values (the host side of every backend).
void svm_finish_prediction(const SvmModel& model, SvmPrediction& p);

SvmPrediction svm_predict_libsvm(const SvmModel& model, std::span<const float> x);  // the oracle
SvmPrediction svm_predict_cpu(const SvmModel& model, std::span<const float> x);     // our reference
SvmPrediction svm_predict_vulkan(Context& ctx, const SvmModel& model, std::span<const float> x,
                                 Profiler* profiler = nullptr);

// Pair sums from the Weighted pass (N x classes x (classes-1)) to decision values.
std::vector<double> svm_decisions_from_sums(const SvmModel& model, std::span<const double> sums);

// libsvm's pairwise coupling (multiclass_probability) and Platt sigmoid, in double.
double platt_sigmoid(double decision, double a, double b);
void couple_pairwise(uint32_t k, const std::vector<double>& r, std::vector<double>& p);

}  // namespace vkt::classify
