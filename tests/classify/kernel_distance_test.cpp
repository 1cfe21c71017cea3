// SPDX-License-Identifier: Apache-2.0
// kernel_distance.comp against its double-precision CPU reference: both modes, both distance
// forms, awkward sizes (queries not a multiple of 64, blocks not a multiple of the tile, D up to
// 512), poisoned outputs, and a far query whose kernel values all underflow in float.
#include "host/classify/kernel_distance.h"

#include <cmath>

#include "tests/support/vk_test.h"

namespace vkt::classify {
namespace {

struct Case {
  uint32_t queries, dims;
  std::vector<uint32_t> block_sizes;
  uint32_t weights;
};

KernelRefs make_refs(const Case& c, uint32_t seed) {
  KernelRefs refs;
  refs.dims = c.dims;
  refs.block_start = {0};
  for (uint32_t s : c.block_sizes) refs.block_start.push_back(refs.block_start.back() + s);
  refs.data = test::random_floats(size_t(refs.block_start.back()) * c.dims, seed);
  refs.weights = c.weights;
  refs.coef = test::random_floats(size_t(refs.block_start.back()) * c.weights, seed + 7, -2.f, 2.f);
  return refs;
}

std::vector<float> make_scale(uint32_t dims, float sigma) {
  // Two feature groups with different smoothing factors, as in seed 002 Eq. 15.
  std::vector<float> s(dims);
  for (uint32_t d = 0; d < dims; ++d)
    s[d] = 1.0f / (std::sqrt(2.0f) * (d < dims / 2 ? sigma : 1.7f * sigma));
  return s;
}

class KernelDistanceTest : public test::VulkanTest, public ::testing::WithParamInterface<Case> {};

void expect_close(const std::vector<float>& got, const std::vector<double>& ref, double tol_rel,
                  const char* what) {
  ASSERT_EQ(got.size(), ref.size());
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_FALSE(std::isnan(got[i])) << what << " element " << i;
    ASSERT_NEAR(got[i], ref[i], tol_rel * std::max(1.0, std::fabs(ref[i])))
        << what << " element " << i;
  }
}

TEST_P(KernelDistanceTest, LogSumMatchesCpu) {
  const Case& c = GetParam();
  KernelRefs refs = make_refs(c, 11 + c.dims);
  auto queries = test::random_floats(size_t(c.queries) * c.dims, 5 + c.queries);
  auto scale = make_scale(c.dims, 0.3f * std::sqrt(float(c.dims)));
  auto ref = kernel_distance_cpu(queries, refs, scale, KernelMode::LogSum);
  auto direct = kernel_distance_vulkan(ctx(), queries, refs, scale, KernelMode::LogSum);
  expect_close(direct, ref, 2e-6, "direct");
  auto expansion = kernel_distance_vulkan(ctx(), queries, refs, scale, KernelMode::LogSum,
                                          DistanceForm::Expansion);
  expect_close(expansion, ref, 1e-4, "expansion");
}

TEST_P(KernelDistanceTest, WeightedMatchesCpu) {
  const Case& c = GetParam();
  KernelRefs refs = make_refs(c, 21 + c.dims);
  auto queries = test::random_floats(size_t(c.queries) * c.dims, 9 + c.queries);
  std::vector<float> scale(c.dims, std::sqrt(1.0f / float(c.dims)));  // gamma = 1 / D
  auto ref = kernel_distance_cpu(queries, refs, scale, KernelMode::Weighted);
  auto got = kernel_distance_vulkan(ctx(), queries, refs, scale, KernelMode::Weighted);
  double scale_sum = 0;
  for (float v : refs.coef) scale_sum += std::fabs(v);
  expect_close(got, ref, 1e-6 * scale_sum / refs.weights, "weighted");
}

INSTANTIATE_TEST_SUITE_P(Shapes, KernelDistanceTest,
                         ::testing::Values(Case{1, 1, {1}, 1}, Case{65, 14, {40, 1, 77, 32}, 3},
                                           Case{130, 37, {100, 3}, 1},
                                           Case{70, 512, {33, 20}, 15}));

TEST_F(KernelDistanceTest, PoisonedOutputIsOverwritten) {
  Case c{100, 14, {50, 60, 10}, 2};
  KernelRefs refs = make_refs(c, 3);
  auto queries = test::random_floats(size_t(c.queries) * c.dims, 4);
  auto scale = make_scale(c.dims, 0.5f);
  for (KernelMode mode : {KernelMode::LogSum, KernelMode::Weighted}) {
    KernelDistancePass pass(ctx(), mode, refs);
    KernelRefsGpu gpu(ctx(), refs);
    Buffer<float> bq(ctx(), std::span<const float>(queries)),
        bs(ctx(), std::span<const float>(scale));
    Buffer<float> out(ctx(), size_t(c.queries) * 3 * pass.out_width(gpu));
    out.fill_bytes(0xff);  // NaN everywhere
    CommandList list(ctx());
    list.begin();
    pass.record(list, bq, c.queries, gpu, bs, out);
    list.end();
    list.run();
    auto got = out.download();
    auto ref = kernel_distance_cpu(queries, refs, scale, mode);
    expect_close(got, ref, 1e-5, "poisoned");
  }
}

TEST_F(KernelDistanceTest, FarQueryDoesNotUnderflow) {
  // Every kernel value is below float's smallest subnormal (distance^2 ~ 1e4), yet the log-sum
  // is finite and exact: the shift keeps it.
  KernelRefs refs = make_refs(Case{1, 4, {20, 20}, 1}, 8);
  std::vector<float> query = {30.f, -25.f, 40.f, 10.f};
  std::vector<float> scale(4, 1.0f);
  auto ref = kernel_distance_cpu(query, refs, scale, KernelMode::LogSum);
  auto got = kernel_distance_vulkan(ctx(), query, refs, scale, KernelMode::LogSum);
  ASSERT_LT(ref[0], -1000.0);
  expect_close(got, ref, 1e-6, "far");
}

TEST_F(KernelDistanceTest, RejectsBadShapes) {
  KernelRefs refs = make_refs(Case{1, 4, {3}, 1}, 1);
  std::vector<float> q(5), s(4, 1.f);
  EXPECT_THROW(kernel_distance_cpu(q, refs, s, KernelMode::LogSum), std::invalid_argument);
  refs.dims = 600;
  EXPECT_THROW(refs.check(), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::classify
