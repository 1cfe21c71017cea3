// SPDX-License-Identifier: Apache-2.0
// gibbs_tiled (several Gibbs sweeps per dispatch over tiles with halos; host/mrf/gibbs.h) against
// the CPU reference and gibbs_chromatic: identical labels, sweep counts and per-sweep changes on
// fresh random fields, for grids that are not a multiple of the tile, 1 x N and N x 1, tiny
// grids, 8- and 4-neighbourhoods, several tiles and sweeps per dispatch, with and without the
// early stop (Schedule::stop_every = k on both sides), and the dispatch counts it records.
// ctest runs these cases with validation on, and again under VKTERRAIN_PATHS=gpu
// (gpu_paths.mrf), where GibbsKernel::Auto resolves to the tiled kernel.
// Shaders exercised against their CPU reference here: gibbs_tiled, gibbs_tiled_final.
#include <tuple>

#include "host/mrf/gibbs.h"
#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

MrfOptions options(Neighbourhood n, int sweeps, double stop, int stop_every, uint32_t seed) {
  MrfOptions o;
  o.neighbourhood = n;
  o.schedule.max_sweeps = sweeps;
  o.schedule.stop_fraction = stop;
  o.schedule.stop_every = stop_every;
  o.seed = seed;
  return o;
}

TEST(GibbsStopEvery, TestsOnlyAfterEveryMthSweep) {
  auto f = test::random_field(33, 27, 5, 1.5f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  // A threshold that the first sweeps already meet: with stop_every 1 the schedule ends at
  // once, with 3 it ends after sweep 3, 6, ... whichever first changes too little.
  MrfOptions o = options(Neighbourhood::Eight, 60, 0.5, 1, 3);
  auto a = field.initial;
  auto sa = gibbs_cpu(field, a, o);
  EXPECT_EQ(sa.sweeps, 1);
  o.schedule.stop_every = 3;
  auto b = field.initial;
  auto sb = gibbs_cpu(field, b, o);
  EXPECT_EQ(sb.sweeps, 3);
  ASSERT_EQ(sb.changes.size(), 3u);
  EXPECT_EQ(sb.changes[0], sa.changes[0]);
  // Multicore follows the same rule.
  auto c = field.initial;
  auto sc = gibbs_cpu(field, c, o, CpuAlgorithm::Multicore, 3);
  EXPECT_EQ(c, b);
  EXPECT_EQ(sc.changes, sb.changes);
  o.schedule.stop_every = 0;
  EXPECT_THROW(o.schedule.check(), std::invalid_argument);
}

TEST(GibbsTiledShape, HaloSharedMemoryAndTheEarlyStopRule) {
  MrfOptions o;
  TiledShape t = tiled_shape(o, {16, 2}, 32768);
  EXPECT_EQ(t.halo_y, 8);
  EXPECT_EQ(t.halo_x, 8);
  EXPECT_EQ(t.width, 32);
  EXPECT_EQ(t.height, 32);
  EXPECT_EQ(t.shared_bytes, 32u * 32u * 16u + 8u);
  EXPECT_TRUE(t.fits);
  EXPECT_FALSE(tiled_shape(o, {16, 2}, 16384).fits);  // the Vulkan minimum: falls back
  o.neighbourhood = Neighbourhood::Four;
  t = tiled_shape(o, {16, 3}, 32768);
  EXPECT_EQ(t.halo_y, 6);
  EXPECT_EQ(t.halo_x, 8);
  // With the early stop, k divides stop_every.
  o.schedule.stop_fraction = 0.01;
  EXPECT_EQ(tiled_shape(o, {16, 4}, 1u << 20).sweeps, 1);
  o.schedule.stop_every = 6;
  EXPECT_EQ(tiled_shape(o, {16, 4}, 1u << 20).sweeps, 3);
  o.update = Update::Synchronous;
  EXPECT_FALSE(tiled_shape(o, {16, 2}, 1u << 20).fits);
  EXPECT_THROW(tiled_shape(o, {12, 2}, 1u << 20), std::invalid_argument);
  EXPECT_THROW(tiled_shape(o, {16, 0}, 1u << 20), std::invalid_argument);
}

class GibbsTiledDeviceTest : public vkt::test::VulkanTest {};

TEST_F(GibbsTiledDeviceTest, AutoIsTiledOnGpuPathsAndDispatchesAreCounted) {
  MrfOptions o = options(Neighbourhood::Eight, 100, 0.0, 1, 1);
  o.schedule.tmin = 0.0f;
  GibbsPass automatic(ctx(), 40, 40, o, GibbsKernel::Auto);
  const bool fits = tiled_shape(o, {}, ctx().info().shared_memory_bytes).fits;
  EXPECT_EQ(automatic.kernel(),
            ctx().info().cpu_paths() || !fits ? GibbsKernel::Fast : GibbsKernel::Tiled);
  if (!fits) GTEST_SKIP() << "gibbs_tiled does not fit this device's shared memory";
  Buffer<float> ef(ctx(), size_t(40 * 40 * 4));
  Buffer<uint32_t> labels(ctx(), size_t(40 * 40));
  auto count = [&](const MrfOptions& opt, GibbsTiling tiling) {
    GibbsPass pass(ctx(), 40, 40, opt, GibbsKernel::Tiled, tiling);
    EXPECT_EQ(pass.kernel(), GibbsKernel::Tiled);
    CommandList list(ctx());
    list.begin();
    pass.record(list, ef, labels);
    list.end();
    return list.dispatch_count();
  };
  EXPECT_EQ(count(o, {16, 2}), 50u);  // 100 sweeps, 2 per dispatch
  EXPECT_EQ(count(o, {8, 3}), 34u);   // 33 dispatches of 3 + 1 of 1, then the copy back (not one)
  o.schedule.stop_fraction = 0.01;    // stop_every 1: one sweep per dispatch
  EXPECT_EQ(count(o, {16, 2}), 100u + 99u + 1u);
  o.schedule.stop_every = 2;  // 50 sweep dispatches, 49 stop tests, the final copy
  EXPECT_EQ(count(o, {16, 2}), 50u + 49u + 1u);
}

// size, neighbourhood, tile, sweeps per dispatch, stop fraction
using Case = std::tuple<std::pair<int, int>, Neighbourhood, int, int, double>;
class GibbsTiledTest : public vkt::test::VulkanTest, public ::testing::WithParamInterface<Case> {};

TEST_P(GibbsTiledTest, IdenticalToCpuAndChromatic) {
  auto [size, n, tile, k, stop] = GetParam();
  auto [rows, cols] = size;
  const GibbsTiling tiling{tile, k};
  MrfOptions probe = options(n, 30, stop, stop > 0 ? k : 1, 1);
  if (!tiled_shape(probe, tiling, ctx().info().shared_memory_bytes).fits)
    GTEST_SKIP() << "tile " << tile << " x " << k << " sweeps does not fit the shared memory";
  for (uint32_t seed : {3u, 77u}) {
    auto f = test::random_field(rows, cols, seed * 7919 + uint32_t(rows * 131 + cols), 1.5f);
    EnergyField field = feature_energy_cpu(f.grid(), f.model);
    // 30 sweeps, hot start: plenty of changes for the tiles' halos to carry.
    MrfOptions o = options(n, 30, stop, stop > 0 ? k : 1, seed);
    o.schedule.t0 = 4.0f;
    o.schedule.rate = 0.9f;
    auto cpu = field.initial, tiled = field.initial, chromatic = field.initial;
    auto scpu = gibbs_cpu(field, cpu, o);
    auto stiled = gibbs_vulkan(ctx(), field, tiled, o, nullptr, GibbsKernel::Tiled, tiling);
    auto schrom = gibbs_vulkan(ctx(), field, chromatic, o, nullptr, GibbsKernel::Fast);
    size_t differ = 0, differ_chromatic = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
      differ += cpu[i] != tiled[i];
      differ_chromatic += chromatic[i] != tiled[i];
    }
    ASSERT_EQ(differ, 0u) << "cells differing from the CPU, seed " << seed;
    ASSERT_EQ(differ_chromatic, 0u) << "cells differing from gibbs_chromatic, seed " << seed;
    EXPECT_EQ(stiled.sweeps, scpu.sweeps);
    EXPECT_EQ(schrom.sweeps, scpu.sweeps);
    if (stop > 0) {
      EXPECT_EQ(stiled.changes, scpu.changes);
      EXPECT_EQ(schrom.changes, scpu.changes);
    }
  }
}

std::vector<Case> cases() {
  std::vector<Case> out;
  const std::pair<int, int> sizes[] = {{1, 1},   {1, 37},  {29, 1},  {2, 3},
                                       {16, 16}, {17, 33}, {37, 23}, {64, 81}};
  const std::pair<int, int> tilings[] = {{16, 2}, {8, 1}, {8, 3}, {32, 1}};
  for (auto size : sizes) {
    for (auto n : {Neighbourhood::Eight, Neighbourhood::Four}) {
      for (auto [tile, k] : tilings) {
        for (double stop : {0.0, 0.02}) out.emplace_back(size, n, tile, k, stop);
      }
    }
  }
  return out;
}
INSTANTIATE_TEST_SUITE_P(Fields, GibbsTiledTest, ::testing::ValuesIn(cases()));

// A stop that is reached: the early stop's sweep counts and the copy back of the last output
// (an odd and an even number of dispatches run).
TEST_F(GibbsTiledDeviceTest, EarlyStopReachedIdenticalToCpu) {
  if (!tiled_shape(MrfOptions{}, {16, 2}, ctx().info().shared_memory_bytes).fits)
    GTEST_SKIP() << "gibbs_tiled does not fit this device's shared memory";
  auto f = test::random_field(45, 52, 1234, 1.0f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  std::vector<int> seen;
  for (double stop : {0.2, 0.05, 0.01, 0.002}) {
    for (int k : {1, 2, 3}) {
      MrfOptions o = options(Neighbourhood::Eight, 100, stop, k, 11);
      auto cpu = field.initial, gpu = field.initial;
      auto scpu = gibbs_cpu(field, cpu, o);
      auto sgpu = gibbs_vulkan(ctx(), field, gpu, o, nullptr, GibbsKernel::Tiled, {16, k});
      ASSERT_EQ(cpu, gpu) << "stop " << stop << ", k " << k;
      EXPECT_EQ(sgpu.sweeps, scpu.sweeps);
      EXPECT_EQ(sgpu.changes, scpu.changes);
      EXPECT_EQ(scpu.sweeps % k == 0 || scpu.sweeps == 100, true);
      seen.push_back(scpu.sweeps / k);
    }
  }
  bool odd = false, even = false;
  for (int d : seen) (d & 1 ? odd : even) = true;
  EXPECT_TRUE(odd && even) << "both parities of the dispatches run";
}

}  // namespace
}  // namespace vkt::mrf
