// SPDX-License-Identifier: Apache-2.0
// SVM model selection (additive to issue 7, used by host/fusion): folds that keep groups
// together, libsvm's cross-validated grid search for C and gamma, Platt's sigmoid fit, and
// Platt's sigmoids refitted on group-wise folds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "host/classify/svm.h"
#include "tests/classify/blobs.h"

namespace vkt::classify {
namespace {

using test_data::blobs;

TEST(GroupFolds, KeepEachGroupInOneFoldAndStratifyByLabel) {
  // 30 groups of 4 rows: groups 0-19 label 7, 20-29 label -2.
  std::vector<int32_t> labels, groups;
  for (int g = 0; g < 30; ++g)
    for (int r = 0; r < 4; ++r) {
      groups.push_back(100 + g);
      labels.push_back(g < 20 ? 7 : -2);
    }
  uint32_t used = 0;
  auto fold = group_folds(labels, groups, 5, 3, used);
  ASSERT_EQ(used, 5u);
  ASSERT_EQ(fold.size(), labels.size());
  std::map<int32_t, std::set<uint32_t>> folds_of_group;
  std::map<uint32_t, std::map<int32_t, int>> groups_per_fold;
  for (size_t i = 0; i < fold.size(); ++i) {
    ASSERT_LT(fold[i], 5u);
    folds_of_group[groups[i]].insert(fold[i]);
    if (i % 4 == 0) ++groups_per_fold[fold[i]][labels[i]];
  }
  for (auto& [g, f] : folds_of_group) EXPECT_EQ(f.size(), 1u) << "group " << g;
  for (uint32_t f = 0; f < 5; ++f) {  // 20 and 10 groups dealt over 5 folds: 4 and 2 each
    EXPECT_EQ(groups_per_fold[f][7], 4) << f;
    EXPECT_EQ(groups_per_fold[f][-2], 2) << f;
  }
  // Fewer groups than folds: one fold per group.
  std::vector<int32_t> l3{1, 1, 2, 2, 2}, g3{5, 5, 6, 7, 7};
  fold = group_folds(l3, g3, 5, 1, used);
  EXPECT_EQ(used, 3u);
  EXPECT_EQ(fold[0], fold[1]);
  EXPECT_EQ(fold[3], fold[4]);
  EXPECT_NE(fold[2], fold[0]);
  EXPECT_NE(fold[2], fold[3]);
  std::vector<int32_t> one{4, 4};
  EXPECT_THROW(group_folds(l3, std::vector<int32_t>(5, 9), 5, 1, used), std::invalid_argument);
  EXPECT_THROW(group_folds(l3, one, 5, 1, used), std::invalid_argument);
}

TEST(SvmGridSearch, PicksTheBestCellAndBeatsAnUnderfitOne) {
  auto train = blobs(240, 4, {3, 8, 11}, 0.35, 5);
  SvmGrid grid{{-5, 1, 7}, {-15, -3, 1}, 5};
  SvmGridResult r = svm_grid_search(train.x, 4, train.y, {}, grid, SvmParams{});
  ASSERT_EQ(r.scores.size(), 9u);
  EXPECT_EQ(r.folds, 5u);
  EXPECT_EQ(r.rows, 240u);
  EXPECT_DOUBLE_EQ(r.score, *std::max_element(r.scores.begin(), r.scores.end()));
  EXPECT_GT(r.score, 0.9);
  EXPECT_LT(r.scores[0], 0.7);  // C 2^-5, gamma 2^-15: everything in one class, ~1/3
  double lc = std::log2(r.C), lg = std::log2(r.gamma);
  EXPECT_TRUE(lc == -5 || lc == 1 || lc == 7);
  EXPECT_TRUE(lg == -15 || lg == -3 || lg == 1);
  // The chosen model generalises to fresh data from the same blobs.
  auto test = blobs(300, 4, {3, 8, 11}, 0.35, 6);
  SvmModel m = svm_fit(train.x, 4, train.y, SvmParams{r.C, r.gamma, 1});
  auto p = svm_predict_cpu(m, test.x);
  size_t right = 0;
  for (size_t i = 0; i < test.rows(); ++i) right += p.probability_labels[i] == test.y[i];
  EXPECT_GT(double(right) / test.rows(), 0.9);
  // max_rows: every ceil(240 / 100) = 3rd row.
  grid.max_rows = 100;
  EXPECT_EQ(svm_grid_search(train.x, 4, train.y, {}, grid, SvmParams{}).rows, 80u);
}

TEST(SvmGridSearch, RejectsBadInput) {
  auto train = blobs(40, 3, {1, 2}, 0.5, 40);
  SvmGrid grid{{0}, {0}, 5};
  std::vector<int32_t> one_class(40, 1), short_groups(10, 0);
  EXPECT_THROW(svm_grid_search(train.x, 3, one_class, {}, grid, {}), std::invalid_argument);
  EXPECT_THROW(svm_grid_search(train.x, 3, train.y, short_groups, grid, {}), std::invalid_argument);
  EXPECT_THROW(
      svm_grid_search(train.x, 3, std::span<const int32_t>(train.y).first(10), {}, grid, {}),
      std::invalid_argument);
  EXPECT_THROW(svm_grid_search(train.x, 3, train.y, {}, SvmGrid{{}, {0}, 5}, {}),
               std::invalid_argument);
  EXPECT_THROW(svm_grid_search(train.x, 3, train.y, {}, SvmGrid{{0}, {0}, 1}, {}),
               std::invalid_argument);
  EXPECT_THROW(svm_grid_search(train.x, 3, train.y, std::vector<int32_t>(40, 2), grid, {}),
               std::invalid_argument);
}

TEST(PlattFit, RecoversAKnownSigmoid) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> f(-3, 3), u(0, 1);
  const double A = -2.0, B = 0.5;
  std::vector<double> dec;
  std::vector<uint8_t> pos;
  for (int i = 0; i < 20000; ++i) {
    double d = f(rng);
    dec.push_back(d);
    pos.push_back(u(rng) < platt_sigmoid(d, A, B));
  }
  double a = 0, b = 0;
  platt_fit(dec, pos, a, b);
  EXPECT_NEAR(a, A, 0.1);
  EXPECT_NEAR(b, B, 0.1);
  EXPECT_THROW(platt_fit(dec, std::span<const uint8_t>(pos).first(3), a, b), std::invalid_argument);
}

TEST(SvmFitGrouped, SigmoidsFromGroupFoldsAreLessConfidentOnCopiedRows) {
  // Overlapping classes; every row copied 4 times (one group). libsvm's random row folds hold
  // copies of each held-out row in training, so its sigmoids are steeper than the data allow.
  auto base = blobs(150, 3, {0, 1}, 0.9, 21);
  std::vector<float> x;
  std::vector<int32_t> y, groups;
  for (size_t i = 0; i < base.rows(); ++i)
    for (int c = 0; c < 4; ++c) {
      x.insert(x.end(), base.x.begin() + i * 3, base.x.begin() + (i + 1) * 3);
      y.push_back(base.y[i]);
      groups.push_back(int32_t(i));
    }
  SvmParams params{8.0, 1.0, 1};
  SvmModel row_folds = svm_fit(x, 3, y, params);
  SvmModel group_folds_model = svm_fit_grouped(x, 3, y, groups, params);
  EXPECT_EQ(group_folds_model.rho(), row_folds.rho());  // the same SVM, other sigmoids
  EXPECT_NE(group_folds_model.prob_a(), row_folds.prob_a());
  auto test = blobs(2000, 3, {0, 1}, 0.9, 22);
  auto loss = [&](const SvmModel& m, double& mean_max) {
    auto p = svm_predict_cpu(m, test.x);
    double l = 0;
    mean_max = 0;
    for (size_t i = 0; i < test.rows(); ++i) {
      const double* pr = &p.probabilities[i * 2];
      int k = m.labels()[0] == test.y[i] ? 0 : 1;
      l -= std::log(std::max(pr[k], 1e-12));
      mean_max += std::max(pr[0], pr[1]);
    }
    mean_max /= test.rows();
    return l / test.rows();
  };
  double max_rows = 0, max_groups = 0;
  double loss_rows = loss(row_folds, max_rows), loss_groups = loss(group_folds_model, max_groups);
  EXPECT_LT(max_groups, max_rows);                         // less confident
  EXPECT_LT(loss_groups, loss_rows);                       // and better calibrated on fresh data
  auto p = svm_predict_libsvm(group_folds_model, test.x);  // libsvm reads the new sigmoids too
  auto q = svm_predict_cpu(group_folds_model, test.x);
  for (size_t i = 0; i < p.probabilities.size(); ++i)
    EXPECT_NEAR(p.probabilities[i], q.probabilities[i], 1e-5);
}

}  // namespace
}  // namespace vkt::classify
