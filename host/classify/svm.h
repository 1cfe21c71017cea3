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

// A model resident on the device: pipeline built and support vectors uploaded once, so that
// each predict() is one upload, one dispatch, one download and the host coupling (what a
// vehicle does per frame; svm_predict_vulkan builds all of that per call).
class SvmPredictor {
 public:
  SvmPredictor(Context& ctx, const SvmModel& model);
  SvmPrediction predict(std::span<const float> x, Profiler* profiler = nullptr);

 private:
  Context& ctx_;
  const SvmModel& model_;
  KernelDistancePass pass_;
  KernelRefsGpu refs_;
  Buffer<float> scale_;
  std::unique_ptr<Buffer<float>> queries_, out_;
  CommandList list_;
  uint32_t recorded_rows_ = 0;
};

// Pair sums from the Weighted pass (N x classes x (classes-1)) to decision values.
std::vector<double> svm_decisions_from_sums(const SvmModel& model, std::span<const double> sums);

// libsvm's pairwise coupling (multiclass_probability) and Platt sigmoid, in double.
double platt_sigmoid(double decision, double a, double b);
void couple_pairwise(uint32_t k, const std::vector<double>& r, std::vector<double>& p);

}  // namespace vkt::classify
