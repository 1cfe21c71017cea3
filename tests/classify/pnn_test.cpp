// SPDX-License-Identifier: Apache-2.0
// PNN (seed 002 Eq. 11, 14-15): GPU posteriors against the CPU reference and against the
// formula written out naively; priors; labels unchanged; the GPU sigma sweep.
#include "host/classify/pnn.h"

#include <cmath>

#include "tests/classify/blobs.h"
#include "tests/support/vk_test.h"

namespace vkt::classify {
namespace {

using test_data::blobs;

class PnnTest : public test::VulkanTest {};

const std::vector<int32_t> kLabels = {-5, 7, 100000};

TEST_F(PnnTest, VulkanPosteriorsMatchCpuWithinTolerance) {
  auto train = blobs(900, 14, kLabels, 0.5, 1);
  auto test = blobs(333, 14, kLabels, 0.5, 2);
  PnnModel m = pnn_fit(train.x, 14, train.y, {10, 4}, {0.35, 0.6});
  auto cpu = pnn_predict_cpu(m, test.x);
  auto gpu = pnn_predict_vulkan(ctx(), m, test.x);
  ASSERT_EQ(gpu.posteriors.size(), test.rows() * 3);
  double max_err = 0;
  for (size_t i = 0; i < cpu.posteriors.size(); ++i) {
    ASSERT_FALSE(std::isnan(gpu.posteriors[i]));
    max_err = std::max(max_err, double(std::fabs(gpu.posteriors[i] - cpu.posteriors[i])));
  }
  EXPECT_LT(max_err, 1e-5);
  EXPECT_EQ(gpu.labels, cpu.labels);
  size_t correct = 0;
  for (size_t i = 0; i < test.rows(); ++i) correct += gpu.labels[i] == test.y[i];
  EXPECT_GT(double(correct) / test.rows(), 0.9);  // the blobs are separable: a sanity check
  for (int32_t l : gpu.labels) EXPECT_TRUE(l == -5 || l == 7 || l == 100000);
}

// Eq. 14 written out: P(C_i|x) proportional to prior_i / m_i * sum_j exp(-a - b).
std::vector<double> naive_posteriors(const test_data::Labelled& train, const std::vector<float>& x,
                                     double sf, double st, std::vector<double> priors) {
  std::vector<double> p(3, 0.0), count(3, 0.0);
  for (size_t j = 0; j < train.rows(); ++j) {
    size_t c = std::find(kLabels.begin(), kLabels.end(), train.y[j]) - kLabels.begin();
    double a = 0, b = 0;
    for (int d = 0; d < 3; ++d) a += std::pow(x[d] - train.x[j * 5 + d], 2);
    for (int d = 3; d < 5; ++d) b += std::pow(x[d] - train.x[j * 5 + d], 2);
    p[c] += std::exp(-a / (2 * sf * sf) - b / (2 * st * st));
    count[c] += 1;
  }
  double z = 0;
  for (int c = 0; c < 3; ++c) {
    p[c] *= priors.empty() ? 1.0 : priors[c] / count[c];
    z += p[c];
  }
  for (auto& v : p) v /= z;
  return p;
}

TEST_F(PnnTest, MatchesEquation14AndPriors) {
  auto train = blobs(120, 5, kLabels, 0.6, 3);
  auto test = blobs(20, 5, kLabels, 0.6, 4);
  for (std::vector<double> priors : {std::vector<double>{}, std::vector<double>{0.2, 0.3, 0.5}}) {
    PnnModel m = pnn_fit(train.x, 5, train.y, {3, 2}, {0.5, 0.8}, priors);
    auto gpu = pnn_predict_vulkan(ctx(), m, test.x);
    for (size_t i = 0; i < test.rows(); ++i) {
      std::vector<float> x(test.x.begin() + i * 5, test.x.begin() + i * 5 + 5);
      auto expect = naive_posteriors(train, x, 0.5, 0.8, priors);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(gpu.posteriors[i * 3 + c], expect[c], 1e-5) << i;
    }
  }
}

TEST_F(PnnTest, FarQueriesStillGetPosteriors) {
  // Distances of hundreds of sigmas: every exp() underflows, the log-sum-exp shift does not.
  auto train = blobs(60, 3, {0, 1}, 0.3, 5);
  PnnModel m = pnn_fit(train.x, 3, train.y, {}, {0.05});
  std::vector<float> far = {40.f, 40.f, 40.f, -40.f, -40.f, -40.f};
  auto cpu = pnn_predict_cpu(m, far);
  auto gpu = pnn_predict_vulkan(ctx(), m, far);
  for (size_t i = 0; i < cpu.posteriors.size(); ++i) {
    ASSERT_TRUE(std::isfinite(gpu.posteriors[i]));
    EXPECT_NEAR(gpu.posteriors[i], cpu.posteriors[i], 1e-5);
  }
  EXPECT_NEAR(gpu.posteriors[0] + gpu.posteriors[1], 1.0, 1e-6);
}

TEST_F(PnnTest, GpuSweepChoosesTheSameSigmaAsCpu) {
  auto train = blobs(300, 6, kLabels, 0.5, 6);
  auto valid = blobs(150, 6, kLabels, 0.5, 7);
  PnnModel gpu_model = pnn_fit(train.x, 6, train.y, {4, 2}, {1.0, 1.0});
  PnnModel cpu_model = gpu_model;
  auto g = pnn_select_sigma(&ctx(), gpu_model, valid.x, valid.y);
  auto c = pnn_select_sigma(nullptr, cpu_model, valid.x, valid.y);
  ASSERT_EQ(g.sigma.size(), 2u);
  EXPECT_EQ(g.evaluations, 16u + 2 * 2 * 16u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(g.sigma[i], c.sigma[i], 1e-9 * c.sigma[i]);
  EXPECT_EQ(g.accuracy, c.accuracy);
  EXPECT_GT(g.accuracy, 0.9);
  EXPECT_EQ(gpu_model.sigma, g.sigma);
}

TEST_F(PnnTest, RejectsBadInput) {
  auto train = blobs(30, 4, kLabels, 0.5, 8);
  EXPECT_THROW(pnn_fit(train.x, 4, std::span<const int32_t>(train.y).first(29), {}, {1.0}),
               std::invalid_argument);
  EXPECT_THROW(pnn_fit(train.x, 4, train.y, {2, 2}, {1.0}), std::invalid_argument);
  EXPECT_THROW(pnn_fit(train.x, 4, train.y, {3, 2}, {1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(pnn_fit(train.x, 4, train.y, {}, {-1.0}), std::invalid_argument);
  EXPECT_THROW(pnn_fit(train.x, 4, train.y, {}, {1.0}, {0.5, 0.5}), std::invalid_argument);
  PnnModel m = pnn_fit(train.x, 4, train.y, {}, {1.0});
  std::vector<float> bad(7);
  EXPECT_THROW(pnn_predict_vulkan(ctx(), m, bad), std::invalid_argument);
  std::vector<int32_t> unknown(30, 42);
  EXPECT_THROW(pnn_select_sigma(&ctx(), m, train.x, unknown), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::classify
