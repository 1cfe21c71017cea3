// SPDX-License-Identifier: Apache-2.0
// Kernel's descriptor-set cache: a recorded CommandList stays valid however many buffer
// combinations the kernel sees afterwards (the cache trims itself past 256 sets).
#include "runtime/command_list.h"

#include "runtime/buffer.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

struct SaxpyPush {
  uint32_t n;
  float a;
};

class DescriptorSetsTest : public test::VulkanTest {};

constexpr uint32_t kN = 64;

// xs.size() * ys.size() combinations, each y[j] += a * x[i] in order, on the CPU.
std::vector<std::vector<float>> saxpy_grid_cpu(const std::vector<std::vector<float>>& xs,
                                               std::vector<std::vector<float>> ys, float a) {
  for (const auto& x : xs)
    for (auto& y : ys)
      for (uint32_t e = 0; e < kN; ++e) y[e] = a * x[e] + y[e];
  return ys;
}

struct Grid {
  std::vector<std::vector<float>> x0, y0;
  std::vector<Buffer<float>> x, y;
  Grid(Context& ctx, size_t nx, size_t ny, uint32_t seed) {
    for (size_t i = 0; i < nx; ++i) x0.push_back(test::random_floats(kN, seed + uint32_t(i)));
    for (size_t j = 0; j < ny; ++j)
      y0.push_back(test::random_floats(kN, seed + 1000 + uint32_t(j)));
    for (auto& v : x0) x.emplace_back(ctx, std::span<const float>(v));
    for (auto& v : y0) y.emplace_back(ctx, std::span<const float>(v));
  }
  void reset() {
    for (size_t j = 0; j < y.size(); ++j) y[j].upload(y0[j]);
  }
  void record(CommandList& list, Kernel& k, float a) {
    list.begin();
    for (auto& xb : x)
      for (auto& yb : y) list.dispatch(k, {&xb, &yb}, SaxpyPush{kN, a}, {kN});
    list.end();
  }
  std::vector<std::vector<float>> result() {
    std::vector<std::vector<float>> out;
    for (auto& yb : y) out.push_back(yb.download());
    return out;
  }
};

TEST_F(DescriptorSetsTest, ARecordedListSurvivesMoreThan256OtherCombinations) {
  Kernel k(ctx(), "saxpy", {64, 1, 1});
  Grid first(ctx(), 20, 15, 11), second(ctx(), 20, 15, 12);  // 300 combinations each
  CommandList a(ctx()), b(ctx());
  first.record(a, k, 0.5f);
  a.run();
  auto expect_first = saxpy_grid_cpu(first.x0, first.y0, 0.5f);
  EXPECT_EQ(first.result(), expect_first);

  // 300 more combinations through the same kernel: past the cache's trim point, with every
  // set of `a` still held by `a`.
  second.record(b, k, -2.0f);
  b.run();
  EXPECT_EQ(second.result(), saxpy_grid_cpu(second.x0, second.y0, -2.0f));
  EXPECT_GE(k.cached_descriptor_sets(), 600u);

  // The first recording, resubmitted, still binds its own buffers (validation stays silent).
  first.reset();
  a.run();
  EXPECT_EQ(first.result(), expect_first);
}

TEST_F(DescriptorSetsTest, SetsNoListHoldsAreFreedPastTheTrimPoint) {
  Kernel k(ctx(), "saxpy", {64, 1, 1});
  {
    Grid grid(ctx(), 20, 15, 13);
    CommandList list(ctx());
    grid.record(list, k, 1.0f);
    list.run();
    EXPECT_EQ(k.cached_descriptor_sets(), 300u);
    list.begin();  // a new recording lets go of the old one's sets
    list.end();
  }
  Buffer<float> x(ctx(), kN), y(ctx(), kN);
  CommandList list(ctx());
  list.begin();
  list.dispatch(k, {&x, &y}, SaxpyPush{kN, 1.0f}, {kN});
  list.end();
  EXPECT_EQ(k.cached_descriptor_sets(), 1u);  // the 300 unheld ones went when it was added
}

}  // namespace
}  // namespace vkt
