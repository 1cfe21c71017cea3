// SPDX-License-Identifier: Apache-2.0
// libsvm glue shared by the SVM's files (model, grid search, Platt fitting): parameter blocks,
// dense rows as libsvm nodes, a fold's training set, and the input checks of every predictor.
// Internal to host/classify.
#pragma once
#include <libsvm/svm.h>

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/classify/svm_model.h"

namespace vkt::classify::svm_detail {

inline void silent(const char*) {}

// libsvm's parameter block for an RBF C-SVC.
inline svm_parameter libsvm_param(const SvmParams& p, double C, double gamma, bool probability) {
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

inline std::vector<svm_node> dense_nodes(const float* x, uint32_t dims) {
  std::vector<svm_node> nodes(dims + 1);
  for (uint32_t d = 0; d < dims; ++d) nodes[d] = {int(d + 1), double(x[d])};
  nodes[dims] = {-1, 0.0};
  return nodes;
}

// Every row of x (n x dims) as libsvm nodes, back to back: row i starts at i * (dims + 1).
inline std::vector<svm_node> dense_rows(std::span<const float> x, size_t n, uint32_t dims) {
  std::vector<svm_node> storage;
  storage.reserve(n * (dims + 1));
  for (size_t i = 0; i < n; ++i) {
    auto nodes = dense_nodes(&x[i * dims], dims);
    storage.insert(storage.end(), nodes.begin(), nodes.end());
  }
  return storage;
}

// The training set of cross-validation fold f: the rows whose fold is not f, and their labels.
inline void fold_training_set(std::vector<svm_node>& storage, uint32_t dims,
                              std::span<const int32_t> labels, std::span<const uint32_t> fold,
                              uint32_t f, std::vector<svm_node*>& rows, std::vector<double>& y) {
  rows.clear();
  y.clear();
  for (size_t i = 0; i < labels.size(); ++i)
    if (fold[i] != f) {
      rows.push_back(storage.data() + i * (dims + 1));
      y.push_back(labels[i]);
    }
}

inline void check_input(const SvmModel& model, std::span<const float> x) {
  if (x.size() % model.dims())
    throw std::invalid_argument("SVM: input is not rows x " + std::to_string(model.dims()) +
                                " columns");
}
inline std::vector<float> rbf_scale(const SvmModel& model) {
  return std::vector<float>(model.dims(), float(std::sqrt(model.gamma())));
}

}  // namespace vkt::classify::svm_detail
