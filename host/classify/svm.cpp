#include "host/classify/svm.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

namespace vkt::classify {

namespace {
void silent(const char*) {}

// libsvm's parameter block for an RBF C-SVC.
svm_parameter libsvm_param(const SvmParams& p, double C, double gamma, bool probability) {
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.gamma = gamma;
  param.C = C;
  param.cache_size = p.cache_mb;
  param.eps = p.eps;
  param.shrinking = 1;
  param.probability = probability ? 1 : 0;
  return param;
}

std::vector<svm_node> dense_nodes(const float* x, uint32_t dims) {
  std::vector<svm_node> nodes(dims + 1);
  for (uint32_t d = 0; d < dims; ++d) nodes[d] = {int(d + 1), double(x[d])};
  nodes[dims] = {-1, 0.0};
  return nodes;
}

// Every row of x (n x dims) as libsvm nodes, back to back: row i starts at i * (dims + 1).
std::vector<svm_node> dense_rows(std::span<const float> x, size_t n, uint32_t dims) {
  std::vector<svm_node> storage;
  storage.reserve(n * (dims + 1));
  for (size_t i = 0; i < n; ++i) {
    auto nodes = dense_nodes(&x[i * dims], dims);
    storage.insert(storage.end(), nodes.begin(), nodes.end());
  }
  return storage;
}

// The training set of cross-validation fold f: the rows whose fold is not f, and their labels.
void fold_training_set(std::vector<svm_node>& storage, uint32_t dims,
                       std::span<const int32_t> labels, std::span<const uint32_t> fold, uint32_t f,
                       std::vector<svm_node*>& rows, std::vector<double>& y) {
  rows.clear();
  y.clear();
  for (size_t i = 0; i < labels.size(); ++i)
    if (fold[i] != f) {
      rows.push_back(storage.data() + i * (dims + 1));
      y.push_back(labels[i]);
    }
}
}  // namespace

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

namespace {
void check_input(const SvmModel& model, std::span<const float> x) {
  if (x.size() % model.dims())
    throw std::invalid_argument("SVM: input is not rows x " + std::to_string(model.dims()) +
                                " columns");
}
std::vector<float> rbf_scale(const SvmModel& model) {
  return std::vector<float>(model.dims(), float(std::sqrt(model.gamma())));
}
}  // namespace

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

namespace vkt::classify {

SvmPredictor::SvmPredictor(Context& ctx, const SvmModel& model)
    : ctx_(ctx),
      model_(model),
      pass_(ctx, KernelMode::Weighted, model.refs()),
      refs_(ctx, model.refs()),
      scale_(ctx, std::span<const float>(rbf_scale(model))),
      list_(ctx) {}

SvmPrediction SvmPredictor::predict(std::span<const float> x, Profiler* profiler) {
  check_input(model_, x);
  const uint32_t n = uint32_t(x.size() / model_.dims());
  SvmPrediction p;
  if (n == 0) return p;
  if (n != recorded_rows_) {  // buffers and the recorded list are reused while the size stays
    queries_ = std::make_unique<Buffer<float>>(ctx_, size_t(n) * model_.dims());
    out_ = std::make_unique<Buffer<float>>(ctx_,
                                           size_t(n) * model_.classes() * (model_.classes() - 1));
    list_.begin();
    list_.begin_region("svm_kernel_distance");
    pass_.record(list_, *queries_, n, refs_, scale_, *out_);
    list_.end_region();
    list_.end();
    recorded_rows_ = n;
  }
  queries_->upload(x);
  list_.run(profiler);
  auto sums = out_->download();
  Profiler::CpuScope scope(profiler, "svm_coupling");
  p.decision = svm_decisions_from_sums(model_, std::vector<double>(sums.begin(), sums.end()));
  svm_finish_prediction(model_, p);
  return p;
}

}  // namespace vkt::classify

namespace vkt::classify {

std::vector<uint32_t> group_folds(std::span<const int32_t> labels, std::span<const int32_t> groups,
                                  uint32_t folds, uint32_t seed, uint32_t& used) {
  const size_t n = labels.size();
  if (!groups.empty() && groups.size() != n)
    throw std::invalid_argument("SVM folds: one group per row");
  // Groups in order of first appearance, each with the label of its first row.
  std::map<int32_t, size_t> group_index;
  std::vector<size_t> row_group(n);
  std::vector<int32_t> group_label;
  for (size_t i = 0; i < n; ++i) {
    int32_t g = groups.empty() ? int32_t(i) : groups[i];
    auto [it, fresh] = group_index.emplace(g, group_label.size());
    if (fresh) group_label.push_back(labels[i]);
    row_group[i] = it->second;
  }
  used = uint32_t(std::min<size_t>(folds, group_label.size()));
  if (used < 2) throw std::invalid_argument("SVM folds: need at least two groups");
  std::vector<int32_t> classes(group_label);
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  // Stratified fold of each group: per label, its groups shuffled, dealt round-robin.
  std::mt19937 rng(seed);
  std::vector<uint32_t> group_fold(group_label.size());
  uint32_t next = 0;
  for (int32_t c : classes) {
    std::vector<size_t> gs;
    for (size_t g = 0; g < group_label.size(); ++g)
      if (group_label[g] == c) gs.push_back(g);
    std::shuffle(gs.begin(), gs.end(), rng);
    for (size_t g : gs) group_fold[g] = next++ % used;
  }
  std::vector<uint32_t> fold(n);
  for (size_t i = 0; i < n; ++i) fold[i] = group_fold[row_group[i]];
  return fold;
}

SvmGridResult svm_grid_search(std::span<const float> x_all, uint32_t dims,
                              std::span<const int32_t> labels_all,
                              std::span<const int32_t> groups_all, const SvmGrid& grid,
                              const SvmParams& params) {
  if (dims == 0 || dims > kMaxDims) throw std::invalid_argument("SVM grid: bad feature dimension");
  if (labels_all.empty() || x_all.size() != labels_all.size() * dims)
    throw std::invalid_argument("SVM grid: rows and labels differ");
  if (!groups_all.empty() && groups_all.size() != labels_all.size())
    throw std::invalid_argument("SVM grid: one group per row");
  // Every step-th row (step 1 unless max_rows asks for fewer).
  const size_t step =
      grid.max_rows > 0 ? (labels_all.size() + grid.max_rows - 1) / grid.max_rows : 1;
  std::vector<float> x;
  std::vector<int32_t> labels, groups;
  for (size_t i = 0; i < labels_all.size(); i += step) {
    x.insert(x.end(), x_all.begin() + i * dims, x_all.begin() + (i + 1) * dims);
    labels.push_back(labels_all[i]);
    groups.push_back(groups_all.empty() ? int32_t(i) : groups_all[i]);
  }
  const size_t n = labels.size();
  if (grid.folds < 2 || grid.log2_C.empty() || grid.log2_gamma.empty())
    throw std::invalid_argument("SVM grid: need >= 2 folds and a non-empty grid");
  std::vector<int32_t> classes(labels.begin(), labels.end());
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  if (classes.size() < 2)
    throw std::invalid_argument("SVM grid: training labels hold a single class");
  uint32_t folds = 0;
  const std::vector<uint32_t> row_fold =
      group_folds(labels, groups, grid.folds, params.seed, folds);
  std::vector<svm_node> storage = dense_rows(x, n, dims);
  svm_set_print_string_function(silent);
  SvmGridResult best;
  best.folds = folds;
  best.rows = n;
  best.score = -1;
  best.scores.assign(grid.log2_C.size() * grid.log2_gamma.size(), 0.0);
  std::vector<int32_t> predicted(n);
  for (size_t ci = 0; ci < grid.log2_C.size(); ++ci)
    for (size_t gi = 0; gi < grid.log2_gamma.size(); ++gi) {
      const double C = std::exp2(grid.log2_C[ci]), gamma = std::exp2(grid.log2_gamma[gi]);
      for (uint32_t f = 0; f < folds; ++f) {
        std::vector<svm_node*> rows;
        std::vector<double> y;
        fold_training_set(storage, dims, labels, row_fold, f, rows, y);
        svm_problem prob{int(y.size()), y.data(), rows.data()};
        bool one_class = std::adjacent_find(y.begin(), y.end(), std::not_equal_to<>()) == y.end();
        svm_parameter param = libsvm_param(params, C, gamma, false);
        svm_model* m = one_class ? nullptr : svm_train(&prob, &param);
        for (size_t i = 0; i < n; ++i)
          if (row_fold[i] == f)
            predicted[i] =
                m ? int32_t(svm_predict(m, storage.data() + i * (dims + 1))) : int32_t(y[0]);
        if (m) svm_free_and_destroy_model(&m);
      }
      double score = 0;
      for (int32_t c : classes) {
        size_t right = 0, total = 0;
        for (size_t i = 0; i < n; ++i)
          if (labels[i] == c) ++total, right += predicted[i] == c;
        score += double(right) / double(total);
      }
      score /= double(classes.size());
      best.scores[ci * grid.log2_gamma.size() + gi] = score;
      bool better =
          score > best.score + 1e-12 || (std::fabs(score - best.score) <= 1e-12 &&
                                         (C < best.C || (C == best.C && gamma < best.gamma)));
      if (better) {
        best.score = score;
        best.C = C;
        best.gamma = gamma;
        best.cv_labels = labels;
        best.cv_predicted = predicted;
      }
    }
  return best;
}

}  // namespace vkt::classify

namespace vkt::classify {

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

void platt_fit(std::span<const double> dec, std::span<const uint8_t> positive, double& A,
               double& B) {
  const size_t l = dec.size();
  if (positive.size() != l) throw std::invalid_argument("Platt: one label per decision value");
  double prior1 = 0, prior0 = 0;
  for (uint8_t p : positive) (p ? prior1 : prior0) += 1;
  const int max_iter = 100;
  const double min_step = 1e-10, sigma = 1e-12, eps = 1e-5;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0), lo = 1 / (prior0 + 2.0);
  std::vector<double> t(l);
  for (size_t i = 0; i < l; ++i) t[i] = positive[i] ? hi : lo;
  auto objective = [&](double a, double b) {
    double f = 0;
    for (size_t i = 0; i < l; ++i) {
      double z = dec[i] * a + b;
      f += z >= 0 ? t[i] * z + std::log1p(std::exp(-z)) : (t[i] - 1) * z + std::log1p(std::exp(z));
    }
    return f;
  };
  A = 0.0;
  B = std::log((prior0 + 1.0) / (prior1 + 1.0));
  double fval = objective(A, B);
  for (int iter = 0; iter < max_iter; ++iter) {
    double h11 = sigma, h22 = sigma, h21 = 0, g1 = 0, g2 = 0;
    for (size_t i = 0; i < l; ++i) {
      double z = dec[i] * A + B, p, q;
      if (z >= 0) {
        p = std::exp(-z) / (1.0 + std::exp(-z));
        q = 1.0 / (1.0 + std::exp(-z));
      } else {
        p = 1.0 / (1.0 + std::exp(z));
        q = std::exp(z) / (1.0 + std::exp(z));
      }
      double d2 = p * q, d1 = t[i] - p;
      h11 += dec[i] * dec[i] * d2;
      h22 += d2;
      h21 += dec[i] * d2;
      g1 += dec[i] * d1;
      g2 += d1;
    }
    if (std::fabs(g1) < eps && std::fabs(g2) < eps) break;
    double det = h11 * h22 - h21 * h21;
    double dA = -(h22 * g1 - h21 * g2) / det, dB = -(-h21 * g1 + h11 * g2) / det,
           gd = g1 * dA + g2 * dB;
    double step = 1;
    while (step >= min_step) {
      double na = A + step * dA, nb = B + step * dB, nf = objective(na, nb);
      if (nf < fval + 0.0001 * step * gd) {
        A = na, B = nb, fval = nf;
        break;
      }
      step /= 2.0;
    }
    if (step < min_step) break;
  }
}

SvmModel svm_fit_grouped(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                         std::span<const int32_t> groups, const SvmParams& params, uint32_t folds) {
  SvmModel model = svm_fit(x, dims, labels, params);
  if (folds < 2) throw std::invalid_argument("SVM: need >= 2 folds");
  uint32_t used = 0;
  const std::vector<uint32_t> fold = group_folds(labels, groups, folds, params.seed, used);
  const size_t n = labels.size();
  const uint32_t C = model.classes(), P = model.pairs();
  std::vector<svm_node> storage = dense_rows(x, n, dims);
  // Held-out decision value of every row for every pair (a, b) of the final model's labels
  // (NaN where the fold model lacks a or b).
  std::vector<double> dec(n * P, std::numeric_limits<double>::quiet_NaN());
  svm_set_print_string_function(silent);
  for (uint32_t f = 0; f < used; ++f) {
    std::vector<svm_node*> rows;
    std::vector<double> y;
    fold_training_set(storage, dims, labels, fold, f, rows, y);
    if (y.empty() || std::adjacent_find(y.begin(), y.end(), std::not_equal_to<>()) == y.end())
      continue;
    svm_problem prob{int(y.size()), y.data(), rows.data()};
    svm_parameter param = libsvm_param(params, model.raw()->param.C, model.gamma(), false);
    svm_model* m = svm_train(&prob, &param);
    const int fc = m->nr_class;
    std::vector<int> where(C, -1);  // final class -> fold model class
    for (uint32_t c = 0; c < C; ++c)
      for (int k = 0; k < fc; ++k)
        if (m->label[k] == model.labels()[c]) where[c] = k;
    std::vector<double> fdec(size_t(fc) * (fc - 1) / 2);
    auto fold_pair = [fc](int a, int b) {  // libsvm's index of pair (a, b), a < b
      return a * fc - a * (a + 1) / 2 + (b - a - 1);
    };
    for (size_t i = 0; i < n; ++i) {
      if (fold[i] != f) continue;
      svm_predict_values(m, storage.data() + i * (dims + 1), fdec.data());
      uint32_t k = 0;
      for (uint32_t a = 0; a < C; ++a)
        for (uint32_t b = a + 1; b < C; ++b, ++k) {
          int fa = where[a], fb = where[b];
          if (fa < 0 || fb < 0) continue;
          dec[i * P + k] = fa < fb ? fdec[fold_pair(fa, fb)] : -fdec[fold_pair(fb, fa)];
        }
    }
    svm_free_and_destroy_model(&m);
  }
  std::vector<double> A = model.prob_a(), B = model.prob_b();
  uint32_t k = 0;
  for (uint32_t a = 0; a < C; ++a)
    for (uint32_t b = a + 1; b < C; ++b, ++k) {
      std::vector<double> d;
      std::vector<uint8_t> pos;
      size_t na = 0, nb = 0;
      for (size_t i = 0; i < n; ++i) {
        double v = dec[i * P + k];
        if (std::isnan(v)) continue;
        if (labels[i] == model.labels()[a]) {
          d.push_back(v), pos.push_back(1), ++na;
        } else if (labels[i] == model.labels()[b]) {
          d.push_back(v), pos.push_back(0), ++nb;
        }
      }
      if (na > 0 && nb > 0) platt_fit(d, pos, A[k], B[k]);
    }
  model.set_sigmoids(A, B);
  return model;
}

}  // namespace vkt::classify
