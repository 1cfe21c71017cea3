// SPDX-License-Identifier: Apache-2.0
// CommandList: dependent dispatches, resubmission, interface checks.
#include "runtime/command_list.h"

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

struct NPush {
  uint32_t n;
};
static_assert(sizeof(NPush) == 4);

class CommandListTest : public test::VulkanTest {};

// dst[i] = src[(i + 1) % n] + 1, ping-ponged `steps` times.
std::vector<uint32_t> shift_increment_cpu(std::vector<uint32_t> v, int steps) {
  size_t n = v.size();
  std::vector<uint32_t> next(n);
  for (int s = 0; s < steps; ++s) {
    for (size_t i = 0; i < n; ++i) next[i] = v[(i + 1) % n] + 1;
    v.swap(next);
  }
  return v;
}

TEST_F(CommandListTest, CountsDispatchesAndBarriers) {
  const uint32_t n = 64;
  Buffer<uint32_t> a(ctx(), n), b(ctx(), n), c(ctx(), n);
  a.fill_bytes(0);
  Kernel k(ctx(), "shift_increment", {64, 1, 1});
  CommandList list(ctx());
  list.begin();
  list.dispatch(k, {&a, &b}, NPush{n}, {n});  // first: no barrier
  list.dispatch(k, {&b, &c}, NPush{n}, {n});  // reads b: barrier
  list.concurrent();
  list.dispatch(k, {&b, &a}, NPush{n}, {n});  // independent of the one before: none
  list.barrier();                             // explicit
  list.dispatch(k, {&a, &b}, NPush{n}, {n});  // nothing pending: none
  list.end();
  EXPECT_EQ(list.dispatch_count(), 4u);
  EXPECT_EQ(list.barrier_count(), 2u);
  list.run();
  list.begin();  // a new recording starts from zero
  list.end();
  EXPECT_EQ(list.dispatch_count(), 0u);
  EXPECT_EQ(list.barrier_count(), 0u);
}

TEST_F(CommandListTest, ThousandDependentDispatchesGiveTheExactResult) {
  const uint32_t n = 1031;
  const int steps = 1000;
  auto init = test::random_uints(n, 7, 1u << 20);
  Buffer<uint32_t> a(ctx(), std::span<const uint32_t>(init)), b(ctx(), n);
  b.fill_bytes(0xAB);
  Kernel k(ctx(), "shift_increment", {64, 1, 1});
  CommandList list(ctx());
  list.begin();
  for (int s = 0; s < steps; ++s) {
    if (s % 2 == 0)
      list.dispatch(k, {&a, &b}, NPush{n}, {n});
    else
      list.dispatch(k, {&b, &a}, NPush{n}, {n});
  }
  list.end();
  EXPECT_EQ(list.dispatch_count(), uint32_t(steps));
  EXPECT_EQ(list.barrier_count(), uint32_t(steps - 1)) << "one before every dependent dispatch";
  list.run();
  EXPECT_EQ(a.download(), shift_increment_cpu(init, steps));

  // Resubmitting the recorded list continues from where the first run left off.
  list.run();
  EXPECT_EQ(a.download(), shift_increment_cpu(init, 2 * steps));
}

TEST_F(CommandListTest, RejectsWrongPushConstantSize) {
  Buffer<uint32_t> a(ctx(), 4), b(ctx(), 4);
  Kernel k(ctx(), "shift_increment");
  CommandList list(ctx());
  list.begin();
  struct TooBig {
    uint32_t n, extra;
  };
  EXPECT_THROW(list.dispatch(k, {&a, &b}, TooBig{4, 0}, {4}), VulkanError);
  EXPECT_THROW(list.dispatch(k, {&a}, NPush{4}, {4}), VulkanError);  // one binding missing
  list.end();
}

// A dispatch whose workgroup counts are read from a buffer when it runs: the counts are changed
// between two runs of the same recording, and a count of 0 does nothing.
TEST_F(CommandListTest, IndirectDispatchReadsItsCountsWhenItRuns) {
  struct SaxpyPush {
    uint32_t n;
    float a;
  };
  const uint32_t n = 1000;
  std::vector<float> x(n, 1.0f);
  Buffer<float> xb(ctx(), std::span<const float>(x)), yb(ctx(), n);
  Buffer<uint32_t> counts(ctx(), std::vector<uint32_t>{8, 1, 1, 0, 1, 1});  // 8 x 128 >= 1000; none
  Kernel k(ctx(), "saxpy", {128, 1, 1});
  CommandList list(ctx());
  list.begin();
  list.fill(yb, 0);
  list.dispatch_indirect(k, {&xb, &yb}, SaxpyPush{n, 2.0f}, counts, 0);   // y = 2
  list.dispatch_indirect(k, {&xb, &yb}, SaxpyPush{n, 5.0f}, counts, 12);  // 0 groups: y stays 2
  list.end();
  list.run();
  EXPECT_EQ(yb.download(), std::vector<float>(n, 2.0f));
  counts.upload(std::vector<uint32_t>{4, 1, 1, 8, 1, 1});  // the first half, then every element
  list.run();
  auto y = yb.download();
  EXPECT_EQ(y[0], 7.0f);
  EXPECT_EQ(y[511], 7.0f);
  EXPECT_EQ(y[512], 5.0f);
  EXPECT_EQ(y[n - 1], 5.0f);
  list.begin();
  EXPECT_THROW(list.dispatch_indirect(k, {&xb, &yb}, SaxpyPush{n, 1.0f}, counts, 16),
               VulkanError);  // past the end
  EXPECT_THROW(list.dispatch_indirect(k, {&xb, &yb}, SaxpyPush{n, 1.0f}, counts, 2),
               VulkanError);  // unaligned
  list.end();
}

TEST_F(CommandListTest, ReflectsTheShaderInterface) {
  Kernel k(ctx(), "saxpy", {128, 1, 1});
  EXPECT_EQ(k.buffer_count(), 2u);
  EXPECT_EQ(k.push_constant_bytes(), 8u);
  EXPECT_EQ(k.groups_for({1000}).x, 8u);
  EXPECT_EQ(k.groups_for({0}).x, 0u);
}

TEST_F(CommandListTest, ReflectsTheSubgroupOperationsAShaderNeeds) {
  EXPECT_EQ(reflect(shader_code("saxpy")).subgroup_operations, 0u);
  uint32_t needs = reflect(shader_code("glcm_features")).subgroup_operations;
  EXPECT_EQ(needs, uint32_t(VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT));
  EXPECT_EQ(subgroup_operation_names(needs), "basic, shuffle");
  // A device that has them builds the kernel; Kernel refuses one that lacks any (one line).
  if ((ctx().info().subgroup_operations & needs) == needs) {
    EXPECT_NO_THROW(Kernel(ctx(), "glcm_features", {32, 1, 1}));
  } else {
    EXPECT_THROW(Kernel(ctx(), "glcm_features", {32, 1, 1}), VulkanError);
  }
}

TEST_F(CommandListTest, ReflectsWhetherAShaderNeeds64BitTypes) {
  auto saxpy = reflect(shader_code("saxpy")), features = reflect(shader_code("cell_features"));
  EXPECT_FALSE(saxpy.int64 || saxpy.float64);
  EXPECT_TRUE(features.int64 && features.float64);
  // lavapipe has both, so the Context enabled them and the kernel builds (VKTERRAIN_NO_INT64=1
  // is tested through the CLI in tests/cli).
  if (ctx().info().int64_float64) {
    EXPECT_NO_THROW(Kernel(ctx(), "cell_features", {8, 8, 1}));
  } else {
    EXPECT_THROW(Kernel(ctx(), "cell_features", {8, 8, 1}), VulkanError);
  }
}

TEST_F(CommandListTest, SpecializationConstantsGivenMustBeDeclared) {
  // saxpy declares only the local size (0, 1, 2); cell_features_i32 also 3, 4, 5.
  EXPECT_EQ(reflect(shader_code("saxpy")).specialization_ids, 7u);
  EXPECT_EQ(reflect(shader_code("cell_features_i32")).specialization_ids, 63u);
  EXPECT_NO_THROW(Kernel(ctx(), "cell_features_i32", {64, 1, 1}, {8u, 0u, 0u}));
  EXPECT_THROW(Kernel(ctx(), "saxpy", {64, 1, 1}, {1u}), VulkanError);
  EXPECT_THROW(Kernel(ctx(), "cell_features_i32", {64, 1, 1}, {8u, 0u, 0u, 0u}), VulkanError);
}

TEST_F(CommandListTest, GroupCountsAreCheckedAgainstDeviceLimits) {
  Kernel k(ctx(), "saxpy", {1, 1, 1});
  uint32_t too_many = ctx().limits().maxComputeWorkGroupCount[1] + 1u;
  EXPECT_THROW(k.groups_for({1, too_many, 1}), VulkanError);
  EXPECT_THROW(Kernel(ctx(), "saxpy", {1u << 20, 1, 1}), VulkanError);
  EXPECT_THROW(Kernel(ctx(), "no_such_shader"), VulkanError);
}

TEST_F(CommandListTest, CopyAndFillAreOrderedWithDispatches) {
  const uint32_t n = 777;
  Buffer<uint32_t> a(ctx(), n), b(ctx(), n);
  Kernel k(ctx(), "shift_increment");
  CommandList list(ctx());
  list.begin();
  list.fill(a, 5);
  list.dispatch(k, {&a, &b}, NPush{n}, {n});  // b = 6
  list.copy(b, a);                            // a = 6
  list.dispatch(k, {&a, &b}, NPush{n}, {n});  // b = 7
  list.end();
  list.run();
  EXPECT_EQ(b.download(), std::vector<uint32_t>(n, 7u));
}

}  // namespace
}  // namespace vkt
