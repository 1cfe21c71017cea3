// SPDX-License-Identifier: Apache-2.0
#include "host/classify/svm_grid.h"

#include <libsvm/svm.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "host/classify/svm_libsvm.h"
#include "host/common/random.h"

namespace vkt::classify {

using namespace svm_detail;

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
  Mt19937 rng(seed);
  std::vector<uint32_t> group_fold(group_label.size());
  uint32_t next = 0;
  for (int32_t c : classes) {
    std::vector<size_t> gs;
    for (size_t g = 0; g < group_label.size(); ++g)
      if (group_label[g] == c) gs.push_back(g);
    vkt::shuffle(std::span<size_t>(gs), rng);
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
