// SPDX-License-Identifier: Apache-2.0
// RBF-SVM prediction on the GPU against libsvm itself: decision values, labels, probabilities;
// reproducible training; the libsvm model file round trip.
#include "host/classify/svm.h"

#include <libsvm/svm.h>

#include <cmath>

#include "tests/classify/blobs.h"
#include "tests/support/vk_test.h"

namespace vkt::classify {
namespace {

using test_data::blobs;

class SvmTest : public test::VulkanTest, public ::testing::WithParamInterface<int> {};

void expect_matches_libsvm(const SvmPrediction& got, const SvmPrediction& ref) {
  ASSERT_EQ(got.decision.size(), ref.decision.size());
  double dec_err = 0, prob_err = 0;
  for (size_t i = 0; i < ref.decision.size(); ++i)
    dec_err = std::max(dec_err, std::fabs(got.decision[i] - ref.decision[i]));
  for (size_t i = 0; i < ref.probabilities.size(); ++i)
    prob_err = std::max(prob_err, std::fabs(got.probabilities[i] - ref.probabilities[i]));
  EXPECT_LT(dec_err, 1e-4);
  EXPECT_LT(prob_err, 1e-4);
  size_t same_vote = 0, same_prob = 0, n = ref.vote_labels.size();
  for (size_t i = 0; i < n; ++i) {
    same_vote += got.vote_labels[i] == ref.vote_labels[i];
    same_prob += got.probability_labels[i] == ref.probability_labels[i];
  }
  EXPECT_GE(double(same_vote), 0.999 * n);
  EXPECT_GE(double(same_prob), 0.999 * n);
}

TEST_P(SvmTest, VulkanMatchesLibsvm) {
  int classes = GetParam();
  std::vector<int32_t> labels = {3, -1, 12, 40, 5};
  labels.resize(classes);
  auto train = blobs(400, 7, labels, 0.6, 10 + classes);
  auto test = blobs(500, 7, labels, 0.6, 20 + classes);
  SvmModel model = svm_fit(train.x, 7, train.y, SvmParams{2.0, 0.3, 1});
  ASSERT_EQ(model.classes(), uint32_t(classes));
  auto ref = svm_predict_libsvm(model, test.x);
  expect_matches_libsvm(svm_predict_vulkan(ctx(), model, test.x), ref);
  expect_matches_libsvm(svm_predict_cpu(model, test.x), ref);
}

INSTANTIATE_TEST_SUITE_P(Classes, SvmTest, ::testing::Values(2, 3, 5));

TEST_F(SvmTest, TrainingIsReproducibleAndTheModelFileRoundTrips) {
  auto train = blobs(200, 5, {1, 2, 3}, 0.7, 30);
  auto test = blobs(50, 5, {1, 2, 3}, 0.7, 31);
  SvmModel a = svm_fit(train.x, 5, train.y, SvmParams{1.0, 0.0, 7});
  std::rand();  // disturb the global rand() state: the seed must still fix the result
  SvmModel b = svm_fit(train.x, 5, train.y, SvmParams{1.0, 0.0, 7});
  EXPECT_EQ(a.prob_a(), b.prob_a());
  EXPECT_EQ(a.prob_b(), b.prob_b());
  EXPECT_EQ(a.rho(), b.rho());
  EXPECT_DOUBLE_EQ(a.gamma(), 1.0 / 5);
  std::string path = test::temp_dir("svm_roundtrip") + "/svm.model";
  a.save(path);
  SvmModel loaded = SvmModel::load(path);
  EXPECT_EQ(loaded.labels(), a.labels());
  EXPECT_EQ(loaded.support_vectors(), a.support_vectors());
  auto pa = svm_predict_libsvm(a, test.x), pl = svm_predict_vulkan(ctx(), loaded, test.x);
  for (size_t i = 0; i < pa.probabilities.size(); ++i)
    EXPECT_NEAR(pl.probabilities[i], pa.probabilities[i], 1e-4);
}

TEST_F(SvmTest, RejectsBadInput) {
  auto train = blobs(40, 3, {1, 2}, 0.5, 40);
  std::vector<int32_t> one_class(40, 1);
  EXPECT_THROW(svm_fit(train.x, 3, one_class, {}), std::invalid_argument);
  EXPECT_THROW(svm_fit(train.x, 3, std::span<const int32_t>(train.y).first(10), {}),
               std::invalid_argument);
  EXPECT_THROW(svm_fit(train.x, 3, train.y, SvmParams{-1.0}), std::invalid_argument);
  SvmModel m = svm_fit(train.x, 3, train.y, {});
  std::vector<float> bad(4);
  EXPECT_THROW(svm_predict_vulkan(ctx(), m, bad), std::invalid_argument);
  std::string path = test::temp_dir("svm_bad") + "/garbage.model";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("svm_type c_svc\nkernel_type rbf\nnr_class 2\ntotal_sv 9\nrho 0.1\nSV\n1:0.5\n", f);
  std::fclose(f);
  EXPECT_THROW(SvmModel::load(path), std::runtime_error);
  EXPECT_THROW(SvmModel::load(path + ".missing"), std::runtime_error);
}

}  // namespace
}  // namespace vkt::classify
