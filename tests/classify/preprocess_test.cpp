// SPDX-License-Identifier: Apache-2.0
// Normalisation and PCA (Eigen) on the host, the projection on the GPU against the CPU.
// Shaders exercised against their CPU reference here: preprocess_pca.
#include "host/classify/preprocess.h"

#include <cmath>
#include <numeric>

#include "tests/support/vk_test.h"

namespace vkt::classify {
namespace {

class PreprocessTest : public test::VulkanTest {};

TEST_F(PreprocessTest, MinMaxMapsTrainingToUnitRangeAndZScoreStandardises) {
  auto x = test::random_floats(300 * 4, 1, -3.f, 8.f);
  for (size_t i = 0; i < 300; ++i) x[i * 4 + 3] = 2.5f;  // a constant column
  auto mm = fit_preprocessor(x, 4, {}, Normalisation::MinMax, {}).apply_cpu(x);
  auto zs = fit_preprocessor(x, 4, {}, Normalisation::ZScore, {}).apply_cpu(x);
  for (int d = 0; d < 3; ++d) {
    float lo = 1, hi = 0;
    double mean = 0, ss = 0;
    for (size_t i = 0; i < 300; ++i) {
      lo = std::min(lo, mm[i * 4 + d]);
      hi = std::max(hi, mm[i * 4 + d]);
      mean += zs[i * 4 + d];
    }
    mean /= 300;
    for (size_t i = 0; i < 300; ++i) ss += std::pow(zs[i * 4 + d] - mean, 2);
    EXPECT_FLOAT_EQ(lo, 0.f);
    EXPECT_FLOAT_EQ(hi, 1.f);
    EXPECT_NEAR(mean, 0.0, 1e-6);
    EXPECT_NEAR(std::sqrt(ss / 300), 1.0, 1e-5);
  }
  for (size_t i = 0; i < 300; ++i) EXPECT_EQ(mm[i * 4 + 3], 0.f);  // constant column -> 0
}

TEST_F(PreprocessTest, PcaFindsTheDominantDirectionAndHonoursTheVarianceFraction) {
  // Points near the line t (1, 2, 2)/3 plus small noise: one component holds almost all variance.
  auto t = test::random_floats(500, 2, -5.f, 5.f), e = test::random_floats(1500, 3, -0.05f, 0.05f);
  std::vector<float> x(1500);
  for (size_t i = 0; i < 500; ++i)
    for (int d = 0; d < 3; ++d) x[i * 3 + d] = t[i] * (d == 0 ? 1.f : 2.f) / 3.f + e[i * 3 + d];
  Preprocessor p = fit_preprocessor(x, 3, {}, Normalisation::None, PcaChoice{0, 0.9});
  ASSERT_EQ(p.out_dims, 1u);
  EXPECT_GT(p.explained_variance_ratio[0], 0.99);
  EXPECT_NEAR(p.components[0], 1.0 / 3, 1e-3);
  EXPECT_NEAR(p.components[1], 2.0 / 3, 1e-3);
  Preprocessor all = fit_preprocessor(x, 3, {}, Normalisation::None, PcaChoice{3, 0});
  ASSERT_EQ(all.out_dims, 3u);
  EXPECT_NEAR(std::accumulate(all.explained_variance_ratio.begin(),
                              all.explained_variance_ratio.end(), 0.0),
              1.0, 1e-12);
  EXPECT_GE(all.explained_variance[0], all.explained_variance[1]);
  EXPECT_GE(all.explained_variance[1], all.explained_variance[2]);
}

TEST_F(PreprocessTest, PerGroupPcaIsBlockDiagonal) {
  auto x = test::random_floats(200 * 7, 3);
  Preprocessor p = fit_preprocessor(x, 7, {5, 2}, Normalisation::MinMax, PcaChoice{3, 0});
  EXPECT_EQ(p.groups_out, (std::vector<uint32_t>{3, 2}));
  ASSERT_EQ(p.out_dims, 5u);
  for (uint32_t d = 0; d < 7; ++d)
    for (uint32_t k = 0; k < 5; ++k)
      if ((d < 5) != (k < 3)) {
        EXPECT_EQ(p.components[d * 5 + k], 0.0);
      }
}

TEST_F(PreprocessTest, GpuProjectionMatchesCpu) {
  auto train = test::random_floats(400 * 37, 4, -2.f, 3.f);
  auto x = test::random_floats(1003 * 37, 5, -2.f, 3.f);
  for (PcaChoice choice : {PcaChoice{}, PcaChoice{0, 0.9}, PcaChoice{6, 0}}) {
    Preprocessor p = fit_preprocessor(train, 37, {30, 7}, Normalisation::ZScore, choice);
    auto cpu = p.apply_cpu(x);
    PreprocessPass pass(ctx(), p);
    Buffer<float> bx(ctx(), std::span<const float>(x)), by(ctx(), 1003 * p.out_dims);
    by.fill_bytes(0xff);
    CommandList list(ctx());
    list.begin();
    pass.record(list, bx, 1003, by);
    list.end();
    list.run();
    auto gpu = by.download();
    EXPECT_LT(test::normwise_relative_error(gpu, cpu), 1e-6) << p.out_dims;
    // The JSON round trip keeps every parameter.
    auto back = Preprocessor::from_json(p.to_json()).apply_cpu(x);
    EXPECT_EQ(back, cpu);
  }
}

TEST_F(PreprocessTest, RejectsBadInput) {
  std::vector<float> x = {1, 2, NAN, 4};
  EXPECT_THROW(fit_preprocessor(x, 2, {}, Normalisation::MinMax, {}), std::invalid_argument);
  std::vector<float> ok = {1, 2, 3, 4, 5, 6};
  EXPECT_THROW(fit_preprocessor(ok, 4, {}, Normalisation::MinMax, {}), std::invalid_argument);
  EXPECT_THROW(fit_preprocessor(ok, 2, {1, 2}, Normalisation::MinMax, {}), std::invalid_argument);
  EXPECT_THROW(fit_preprocessor({}, 2, {}, Normalisation::MinMax, {}), std::invalid_argument);
  EXPECT_THROW(fit_preprocessor(ok, 2, {}, Normalisation::MinMax, PcaChoice{0, 1.5}),
               std::invalid_argument);
  EXPECT_THROW(parse_normalisation("l2"), std::invalid_argument);
  Preprocessor p = fit_preprocessor(ok, 2, {}, Normalisation::MinMax, {});
  std::vector<float> three = {1, 2, 3};
  EXPECT_THROW(p.apply_cpu(three), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::classify
