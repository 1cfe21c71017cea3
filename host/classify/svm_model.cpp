// SPDX-License-Identifier: Apache-2.0
#include "host/classify/svm_model.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "host/classify/svm_libsvm.h"

namespace vkt::classify {

using namespace svm_detail;

SvmModel::SvmModel(svm_model* owned) : model_(owned) { extract(); }
SvmModel::SvmModel(SvmModel&& o) noexcept { *this = std::move(o); }
SvmModel& SvmModel::operator=(SvmModel&& o) noexcept {
  if (this != &o) {
    if (model_) svm_free_and_destroy_model(&model_);
    model_ = o.model_;
    o.model_ = nullptr;
    classes_ = o.classes_;
    dims_ = o.dims_;
    gamma_ = o.gamma_;
    labels_ = std::move(o.labels_);
    rho_ = std::move(o.rho_);
    prob_a_ = std::move(o.prob_a_);
    prob_b_ = std::move(o.prob_b_);
    refs_ = std::move(o.refs_);
    storage_ = std::move(o.storage_);
  }
  return *this;
}
SvmModel::~SvmModel() {
  if (model_) svm_free_and_destroy_model(&model_);
}

void SvmModel::extract() {
  const svm_model* m = model_;
  if (m->param.svm_type != C_SVC || m->param.kernel_type != RBF)
    throw std::runtime_error("SVM model: only C-SVC with an RBF kernel is supported");
  if (!svm_check_probability_model(m))
    throw std::runtime_error("SVM model: no probability information (train with -b 1)");
  classes_ = uint32_t(m->nr_class);
  if (classes_ < 2 || classes_ - 1 > kMaxWeights)
    throw std::runtime_error("SVM model: " + std::to_string(classes_) + " classes, need 2.." +
                             std::to_string(kMaxWeights + 1));
  gamma_ = m->param.gamma;
  labels_.assign(m->label, m->label + classes_);
  const uint32_t P = pairs();
  rho_.assign(m->rho, m->rho + P);
  prob_a_.assign(m->probA, m->probA + P);
  prob_b_.assign(m->probB, m->probB + P);
  dims_ = 0;
  for (int s = 0; s < m->l; ++s)
    for (const svm_node* n = m->SV[s]; n->index != -1; ++n)
      dims_ = std::max(dims_, uint32_t(n->index));
  if (dims_ == 0 || dims_ > kMaxDims) throw std::runtime_error("SVM model: bad feature dimension");
  refs_ = KernelRefs{};
  refs_.dims = dims_;
  refs_.weights = classes_ - 1;
  refs_.data.assign(size_t(m->l) * dims_, 0.0f);
  refs_.coef.resize(size_t(m->l) * refs_.weights);
  for (int s = 0; s < m->l; ++s) {
    for (const svm_node* n = m->SV[s]; n->index != -1; ++n)
      refs_.data[size_t(s) * dims_ + n->index - 1] = float(n->value);
    for (uint32_t w = 0; w < refs_.weights; ++w)
      refs_.coef[size_t(s) * refs_.weights + w] = float(m->sv_coef[w][s]);
  }
  refs_.block_start = {0};
  for (uint32_t c = 0; c < classes_; ++c)
    refs_.block_start.push_back(refs_.block_start.back() + m->nSV[c]);
}

SvmModel SvmModel::load(const std::string& path) {
  svm_model* m = svm_load_model(path.c_str());
  if (!m) throw std::runtime_error(path + ": not a readable libsvm model");
  try {
    return SvmModel(m);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

void SvmModel::save(const std::string& path) const {
  if (svm_save_model(path.c_str(), model_) != 0)
    throw std::runtime_error(path + ": cannot write model");
}

void SvmModel::pad_to(uint32_t dims) {
  if (dims < dims_ || dims > kMaxDims)
    throw std::invalid_argument("SVM: cannot narrow the feature dimension");
  if (dims == dims_) return;
  std::vector<float> padded(size_t(refs_.rows()) * dims, 0.0f);
  for (uint32_t r = 0; r < refs_.rows(); ++r)
    std::copy_n(&refs_.data[size_t(r) * dims_], dims_, &padded[size_t(r) * dims]);
  refs_.data = std::move(padded);
  refs_.dims = dims_ = dims;
}

SvmModel svm_fit(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                 const SvmParams& params) {
  if (dims == 0 || dims > kMaxDims) throw std::invalid_argument("SVM: bad feature dimension");
  if (labels.empty() || x.size() != labels.size() * dims)
    throw std::invalid_argument("SVM: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(x.size() / dims) + " training rows");
  // The trained model points into the problem's nodes, so they live in the SvmModel.
  auto storage = std::make_shared<std::vector<svm_node>>(dense_rows(x, labels.size(), dims));
  std::vector<svm_node*> rows;
  std::vector<double> y(labels.begin(), labels.end());
  for (size_t i = 0; i < labels.size(); ++i) rows.push_back(storage->data() + i * (dims + 1));
  svm_problem prob{int(labels.size()), y.data(), rows.data()};
  svm_parameter param =
      libsvm_param(params, params.C, params.gamma > 0 ? params.gamma : 1.0 / dims, true);
  if (const char* err = svm_check_parameter(&prob, &param))
    throw std::invalid_argument(std::string("SVM: ") + err);
  if (std::adjacent_find(labels.begin(), labels.end(), std::not_equal_to<>()) == labels.end())
    throw std::invalid_argument("SVM: training labels hold a single class");
  svm_set_print_string_function(silent);
  std::srand(params.seed);  // libsvm's probability cross-validation shuffles with rand()
  SvmModel model(svm_train(&prob, &param));
  model.storage_ = storage;
  return model;
}

double platt_sigmoid(double decision, double a, double b) {  // libsvm's sigmoid_predict
  double f = decision * a + b;
  return f >= 0 ? std::exp(-f) / (1.0 + std::exp(-f)) : 1.0 / (1 + std::exp(f));
}

void couple_pairwise(uint32_t k, const std::vector<double>& r, std::vector<double>& p) {
  // libsvm's multiclass_probability (Wu, Lin and Weng 2004, method 2), r is k x k row-major.
  const int max_iter = std::max(100, int(k));
  const double eps = 0.005 / k;
  std::vector<double> Q(size_t(k) * k), Qp(k);
  p.assign(k, 1.0 / k);
  for (uint32_t t = 0; t < k; ++t) {
    Q[t * k + t] = 0;
    for (uint32_t j = 0; j < t; ++j) {
      Q[t * k + t] += r[j * k + t] * r[j * k + t];
      Q[t * k + j] = Q[j * k + t];
    }
    for (uint32_t j = t + 1; j < k; ++j) {
      Q[t * k + t] += r[j * k + t] * r[j * k + t];
      Q[t * k + j] = -r[j * k + t] * r[t * k + j];
    }
  }
  for (int iter = 0; iter < max_iter; ++iter) {
    double pQp = 0;
    for (uint32_t t = 0; t < k; ++t) {
      Qp[t] = 0;
      for (uint32_t j = 0; j < k; ++j) Qp[t] += Q[t * k + j] * p[j];
      pQp += p[t] * Qp[t];
    }
    double max_error = 0;
    for (uint32_t t = 0; t < k; ++t) max_error = std::max(max_error, std::fabs(Qp[t] - pQp));
    if (max_error < eps) break;
    for (uint32_t t = 0; t < k; ++t) {
      double diff = (-Qp[t] + pQp) / Q[t * k + t];
      p[t] += diff;
      pQp = (pQp + diff * (diff * Q[t * k + t] + 2 * Qp[t])) / (1 + diff) / (1 + diff);
      for (uint32_t j = 0; j < k; ++j) {
        Qp[j] = (Qp[j] + diff * Q[t * k + j]) / (1 + diff);
        p[j] /= (1 + diff);
      }
    }
  }
}

void svm_finish_prediction(const SvmModel& model, SvmPrediction& p) {
  const uint32_t C = model.classes(), P = model.pairs();
  const size_t n = p.decision.size() / P;
  p.classes = C;
  p.pairs = P;
  p.probabilities.assign(n * C, 0.0);
  p.vote_labels.resize(n);
  p.probability_labels.resize(n);
  std::vector<double> r(size_t(C) * C), prob;
  std::vector<int> votes(C);
  const double min_prob = 1e-7;
  for (size_t i = 0; i < n; ++i) {
    const double* dec = &p.decision[i * P];
    std::fill(votes.begin(), votes.end(), 0);
    uint32_t k = 0;
    for (uint32_t a = 0; a < C; ++a)
      for (uint32_t b = a + 1; b < C; ++b, ++k) {
        ++votes[dec[k] > 0 ? a : b];
        double pr = platt_sigmoid(dec[k], model.prob_a()[k], model.prob_b()[k]);
        r[a * C + b] = std::min(std::max(pr, min_prob), 1 - min_prob);
        r[b * C + a] = 1 - r[a * C + b];
      }
    if (C == 2) {
      prob = {r[1], r[2]};  // libsvm >= 3.24 takes the pair's sigmoid directly for two classes
    } else {
      couple_pairwise(C, r, prob);
    }
    uint32_t vote_best = 0, prob_best = 0;
    for (uint32_t c = 1; c < C; ++c) {
      if (votes[c] > votes[vote_best]) vote_best = c;
      if (prob[c] > prob[prob_best]) prob_best = c;
    }
    std::copy(prob.begin(), prob.end(), &p.probabilities[i * C]);
    p.vote_labels[i] = model.labels()[vote_best];
    p.probability_labels[i] = model.labels()[prob_best];
  }
}

std::vector<double> svm_decisions_from_sums(const SvmModel& model, std::span<const double> sums) {
  const uint32_t C = model.classes(), W = C - 1, P = model.pairs();
  const size_t n = sums.size() / (size_t(C) * W);
  std::vector<double> dec(n * P);
  for (size_t i = 0; i < n; ++i) {
    const double* s = &sums[i * C * W];
    uint32_t k = 0;
    for (uint32_t a = 0; a < C; ++a)
      for (uint32_t b = a + 1; b < C; ++b, ++k)
        dec[i * P + k] = s[a * W + (b - 1)] + s[b * W + a] - model.rho()[k];
  }
  return dec;
}

void SvmModel::set_sigmoids(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != pairs() || b.size() != pairs())
    throw std::invalid_argument("SVM: one sigmoid per pair");
  for (uint32_t k = 0; k < pairs(); ++k) {
    model_->probA[k] = a[k];
    model_->probB[k] = b[k];
  }
  prob_a_ = a;
  prob_b_ = b;
}

SvmPrediction svm_predict_libsvm(const SvmModel& model, std::span<const float> x) {
  check_input(model, x);
  const size_t n = x.size() / model.dims();
  SvmPrediction p;
  p.classes = model.classes();
  p.pairs = model.pairs();
  p.decision.resize(n * p.pairs);
  p.probabilities.resize(n * p.classes);
  p.vote_labels.resize(n);
  p.probability_labels.resize(n);
  for (size_t i = 0; i < n; ++i) {
    auto nodes = dense_nodes(&x[i * model.dims()], model.dims());
    p.vote_labels[i] =
        int32_t(svm_predict_values(model.raw(), nodes.data(), &p.decision[i * p.pairs]));
    p.probability_labels[i] = int32_t(
        svm_predict_probability(model.raw(), nodes.data(), &p.probabilities[i * p.classes]));
  }
  return p;
}

SvmPrediction svm_predict_cpu(const SvmModel& model, std::span<const float> x) {
  check_input(model, x);
  SvmPrediction p;
  auto sums = kernel_distance_cpu(x, model.refs(), rbf_scale(model), KernelMode::Weighted);
  p.decision = svm_decisions_from_sums(model, sums);
  svm_finish_prediction(model, p);
  return p;
}

SvmPrediction svm_predict_vulkan(Context& ctx, const SvmModel& model, std::span<const float> x,
                                 Profiler* profiler) {
  check_input(model, x);
  SvmPrediction p;
  auto sums = kernel_distance_vulkan(ctx, x, model.refs(), rbf_scale(model), KernelMode::Weighted,
                                     DistanceForm::Direct, profiler);
  {
    Profiler::CpuScope scope(profiler, "svm_coupling");
    p.decision = svm_decisions_from_sums(model, std::vector<double>(sums.begin(), sums.end()));
    svm_finish_prediction(model, p);
  }
  return p;
}

}  // namespace vkt::classify
