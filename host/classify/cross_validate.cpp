// SPDX-License-Identifier: Apache-2.0
#include "host/classify/cross_validate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace vkt::classify {

namespace {

void check_inputs(std::span<const float> x, uint32_t dims, std::span<const int32_t> y,
                  const CvOptions& o, std::vector<int32_t>& labels) {
  if (o.model != "svm" && o.model != "pnn")
    throw std::invalid_argument("model '" + o.model + "': expected svm or pnn");
  if (dims == 0 || y.empty() || x.size() != y.size() * dims)
    throw std::invalid_argument(std::to_string(y.size()) + " labels for " +
                                std::to_string(dims ? x.size() / dims : 0) + " feature rows");
  if (o.folds < 2) throw std::invalid_argument("need at least 2 folds");
  std::map<int32_t, size_t> count;
  for (int32_t l : y) ++count[l];
  if (count.size() < 2) throw std::invalid_argument("labels hold a single class");
  for (auto [l, c] : count)
    if (c < o.folds)
      throw std::invalid_argument("class " + std::to_string(l) + " has " + std::to_string(c) +
                                  " rows, fewer than the " + std::to_string(o.folds) + " folds");
  for (auto [l, c] : count) labels.push_back(l);
}

// Rows of x (and y) whose fold is (or, with keep_fold false, is not) f.
void split(std::span<const float> x, uint32_t dims, std::span<const int32_t> y,
           const std::vector<uint32_t>& fold, uint32_t f, bool in_fold, std::vector<float>& xs,
           std::vector<int32_t>& ys) {
  xs.clear();
  ys.clear();
  for (size_t i = 0; i < y.size(); ++i)
    if ((fold[i] == f) == in_fold) {
      xs.insert(xs.end(), x.begin() + i * dims, x.begin() + (i + 1) * dims);
      ys.push_back(y[i]);
    }
}

}  // namespace

CvResult cross_validate(Context* ctx, std::span<const float> x, uint32_t dims,
                        std::span<const int32_t> y, const CvOptions& o, Profiler* profiler) {
  CvResult r;
  check_inputs(x, dims, y, o, r.labels);
  check_finite(x, dims, "features");
  r.fold = group_folds(y, {}, o.folds, o.seed, r.folds);
  r.predicted.assign(y.size(), 0);
  std::vector<float> xtr, xte;
  std::vector<int32_t> ytr, yte;
  for (uint32_t f = 0; f < r.folds; ++f) {
    split(x, dims, y, r.fold, f, false, xtr, ytr);
    split(x, dims, y, r.fold, f, true, xte, yte);
    FitOptions fit;
    fit.kind = o.model;
    fit.normalisation = o.normalisation;
    fit.pca = o.pca;
    fit.svm.seed = o.seed;
    CvFold detail;
    if (o.model == "svm") {
      // (C, gamma) on the training rows' own preprocessing, by an inner cross-validation.
      Preprocessor pre = fit_preprocessor(xtr, dims, {}, o.normalisation, o.pca);
      std::vector<float> xt = pre.apply_cpu(xtr);
      Profiler::CpuScope scope(profiler, "svm_grid_search");
      SvmGridResult g = svm_grid_search(xt, pre.out_dims, ytr, {}, o.grid, fit.svm);
      fit.svm.C = detail.C = g.C;
      fit.svm.gamma = detail.gamma = g.gamma;
    }
    ClassifierModel m = fit_classifier(ctx, xtr, dims, ytr, fit, {}, {}, profiler);
    ClassifierOutput out = predict_classifier(ctx, m, xte, profiler);
    size_t k = 0, right = 0;
    for (size_t i = 0; i < y.size(); ++i)
      if (r.fold[i] == f) {
        r.predicted[i] = out.labels[k];
        right += out.labels[k] == yte[k];
        ++k;
      }
    detail.train_rows = ytr.size();
    detail.test_rows = yte.size();
    detail.accuracy = double(right) / double(yte.size());
    if (m.pnn) detail.sigma = m.pnn->sigma;
    detail.pre = m.pre;
    r.fold_detail.push_back(std::move(detail));
  }
  const size_t C = r.labels.size();
  r.confusion.assign(C, std::vector<uint32_t>(C, 0));
  auto index = [&](int32_t l) {
    return size_t(std::lower_bound(r.labels.begin(), r.labels.end(), l) - r.labels.begin());
  };
  size_t right = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    ++r.confusion[index(y[i])][index(r.predicted[i])];
    right += y[i] == r.predicted[i];
  }
  r.accuracy = double(right) / double(y.size());
  for (size_t c = 0; c < C; ++c) {
    uint32_t total = 0;
    for (uint32_t v : r.confusion[c]) total += v;
    r.per_class_recall.push_back(double(r.confusion[c][c]) / double(total));
  }
  return r;
}

}  // namespace vkt::classify
