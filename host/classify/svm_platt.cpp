// SPDX-License-Identifier: Apache-2.0
#include "host/classify/svm_platt.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "host/classify/svm_grid.h"
#include "host/classify/svm_libsvm.h"

namespace vkt::classify {

using namespace svm_detail;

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
