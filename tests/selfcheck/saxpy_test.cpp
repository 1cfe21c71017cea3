// SPDX-License-Identifier: Apache-2.0
// saxpy (shaders/saxpy.comp) against its CPU reference on awkward sizes.
#include "host/selfcheck/saxpy.h"

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

class SaxpyTest : public test::VulkanTest, public ::testing::WithParamInterface<size_t> {};

TEST_P(SaxpyTest, MatchesCpuExactly) {
  size_t n = GetParam();
  auto x = test::random_floats(n, 1 + uint32_t(n));
  auto y = test::random_floats(n, 2 + uint32_t(n));
  auto expect = y;
  selfcheck::saxpy_cpu(-0.75f, x, expect);
  auto got = y;
  selfcheck::saxpy_vulkan(ctx(), -0.75f, x, got);
  ASSERT_EQ(got.size(), n);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], expect[i]) << "element " << i;
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, SaxpyTest, ::testing::Values(1, 7, 1000003));

TEST_F(SaxpyTest, StagingPathMatchesToo) {
  // Discrete GPUs upload through a staging buffer; force that path on lavapipe.
  ContextOptions o;
  o.force_staging = true;
  o.pipeline_cache = false;
  Context staged(o);
  ASSERT_TRUE(staged.use_staging());
  auto x = test::random_floats(4099, 3), y = test::random_floats(4099, 4);
  auto expect = y;
  selfcheck::saxpy_cpu(2.0f, x, expect);
  selfcheck::saxpy_vulkan(staged, 2.0f, x, y);
  EXPECT_EQ(y, expect);
}

}  // namespace
}  // namespace vkt
