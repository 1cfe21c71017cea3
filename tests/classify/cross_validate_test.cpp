// SPDX-License-Identifier: Apache-2.0
#include "host/classify/cross_validate.h"

#include <gtest/gtest.h>

#include <map>

#include "tests/classify/blobs.h"

namespace vkt::classify {
namespace {

CvOptions small_svm(uint32_t folds) {
  CvOptions o;
  o.folds = folds;
  o.seed = 5;
  o.grid.log2_C = {-1, 3, 7};
  o.grid.log2_gamma = {1, -3};
  o.grid.folds = 3;
  return o;
}

TEST(CrossValidate, FoldsAreStratifiedAndDisjoint) {
  auto d = test_data::blobs(143, 3, {-4, 9, 70}, 0.2, 11);
  CvResult r = cross_validate(nullptr, d.x, d.dims, d.y, small_svm(7));
  ASSERT_EQ(r.folds, 7u);
  std::map<int32_t, std::vector<int>> per_class;  // label -> rows per fold
  for (size_t i = 0; i < d.rows(); ++i) {
    auto& v = per_class[d.y[i]];
    v.resize(7);
    ++v[r.fold[i]];
  }
  for (auto& [label, counts] : per_class)
    EXPECT_LE(*std::max_element(counts.begin(), counts.end()) -
                  *std::min_element(counts.begin(), counts.end()),
              1)
        << "class " << label;
  for (const CvFold& f : r.fold_detail) EXPECT_EQ(f.train_rows + f.test_rows, d.rows());
  EXPECT_GT(r.accuracy, 0.95);
  uint32_t total = 0;
  for (auto& row : r.confusion)
    for (uint32_t v : row) total += v;
  EXPECT_EQ(total, d.rows());
}

// No leakage: each fold's normaliser is exactly the one fitted on its training rows, and the
// held-out rows (here given outliers in column 0) would have moved it.
TEST(CrossValidate, NormalisationIsFittedOnTrainingFoldsOnly) {
  auto d = test_data::blobs(90, 2, {0, 1}, 0.3, 4);
  for (size_t i = 0; i < d.rows(); i += 9) d.x[i * d.dims] += 40.0f;  // outliers in some folds
  for (const std::string model : {"svm", "pnn"}) {
    CvOptions o = small_svm(5);
    o.model = model;
    CvResult r = cross_validate(nullptr, d.x, d.dims, d.y, o);
    Preprocessor all = fit_preprocessor(d.x, d.dims, {}, o.normalisation, o.pca);
    for (uint32_t f = 0; f < r.folds; ++f) {
      std::vector<float> xtr;
      for (size_t i = 0; i < d.rows(); ++i)
        if (r.fold[i] != f) xtr.insert(xtr.end(), &d.x[i * d.dims], &d.x[(i + 1) * d.dims]);
      Preprocessor train = fit_preprocessor(xtr, d.dims, {}, o.normalisation, o.pca);
      const Preprocessor& used = r.fold_detail[f].pre;
      EXPECT_EQ(used.offset, train.offset) << model << " fold " << f;
      EXPECT_EQ(used.scale, train.scale) << model << " fold " << f;
      EXPECT_NE(used.offset, all.offset) << model << " fold " << f;
    }
  }
}

TEST(CrossValidate, PcaIsFittedInsideEachFold) {
  auto d = test_data::blobs(80, 6, {1, 2}, 0.3, 8);
  CvOptions o = small_svm(4);
  o.pca.count = 2;
  CvResult r = cross_validate(nullptr, d.x, d.dims, d.y, o);
  for (uint32_t f = 0; f < r.folds; ++f) {
    std::vector<float> xtr;
    for (size_t i = 0; i < d.rows(); ++i)
      if (r.fold[i] != f) xtr.insert(xtr.end(), &d.x[i * d.dims], &d.x[(i + 1) * d.dims]);
    Preprocessor train = fit_preprocessor(xtr, d.dims, {}, o.normalisation, o.pca);
    EXPECT_EQ(r.fold_detail[f].pre.components, train.components) << "fold " << f;
  }
}

TEST(CrossValidate, RejectsTooFewRowsPerClass) {
  auto d = test_data::blobs(30, 2, {0, 1}, 0.3, 2);
  d.y[0] = 7;  // a class of one row
  EXPECT_THROW(cross_validate(nullptr, d.x, d.dims, d.y, small_svm(5)), std::invalid_argument);
  CvOptions bad = small_svm(5);
  bad.model = "tree";
  EXPECT_THROW(cross_validate(nullptr, d.x, d.dims, d.y, bad), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::classify
