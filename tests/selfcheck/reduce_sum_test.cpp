// SPDX-License-Identifier: Apache-2.0
// reduce_sum (shaders/reduce_sum.comp) against a double-precision CPU sum.
#include "host/selfcheck/reduce_sum.h"

#include <cmath>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

class ReduceSumTest : public test::VulkanTest, public ::testing::WithParamInterface<size_t> {};

TEST_P(ReduceSumTest, MatchesDoubleReference) {
  size_t n = GetParam();
  // Positive values keep the relative error of a float tree sum well inside 1e-5.
  auto v = test::random_floats(n, 10 + uint32_t(n), 0.5f, 1.5f);
  double ref = selfcheck::reduce_sum_cpu(v);
  float got = selfcheck::reduce_sum_vulkan(ctx(), v);
  ASSERT_FALSE(std::isnan(got));
  EXPECT_LT(std::abs(double(got) - ref) / ref, 1e-5) << got << " vs " << ref;
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, ReduceSumTest, ::testing::Values(1, 7, 513, 1000003));

TEST_F(ReduceSumTest, EmptyInputIsZero) {
  EXPECT_EQ(selfcheck::reduce_sum_vulkan(ctx(), std::span<const float>()), 0.0f);
}

}  // namespace
}  // namespace vkt
