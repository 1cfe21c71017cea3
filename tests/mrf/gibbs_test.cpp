// SPDX-License-Identifier: Apache-2.0
// Gibbs sweeps: CPU Basic == Feature == Multicore; lavapipe == CPU (identical labels, energy
// within 1e-5) for 8 and 4 neighbourhoods, chromatic and synchronous, the fast and the naive
// shader, with and without the early stop, on odd sizes; unknown cells stay unknown, cells
// with returns never become unknown; annealing lowers the energy.
// Shaders exercised against their CPU reference here: gibbs_chromatic, gibbs_naive,
// gibbs_synchronous, gibbs_pack, gibbs_unpack, gibbs_rng_check.
#include "host/mrf/gibbs.h"

#include <cmath>
#include <random>
#include <string>
#include <tuple>

#include "host/common/worker_pool.h"
#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

MrfOptions options(Neighbourhood n, Update u, int sweeps, double stop = 0.0, uint32_t seed = 7) {
  MrfOptions o;
  o.neighbourhood = n;
  o.update = u;
  o.schedule.max_sweeps = sweeps;
  o.schedule.stop_fraction = stop;
  o.seed = seed;
  return o;
}

TEST(Schedule, GeometricUntilTmin) {
  Schedule s;
  s.t0 = 2.0f;
  s.rate = 0.5f;
  s.tmin = 0.3f;
  s.max_sweeps = 100;
  EXPECT_EQ(s.temperatures(), (std::vector<float>{2.0f, 1.0f, 0.5f}));
  s.max_sweeps = 2;
  EXPECT_EQ(s.temperatures().size(), 2u);
  s.rate = 1.5f;
  EXPECT_THROW(s.temperatures(), std::invalid_argument);
  s.rate = 0.5f;
  s.t0 = NAN;
  EXPECT_THROW(s.check(), std::invalid_argument);
  s.t0 = 1.0f;
  s.stop_fraction = 0.001;
  EXPECT_EQ(s.stop_threshold(40000), 40u);
  EXPECT_EQ(s.stop_threshold(10), 1u);
}

TEST(GibbsCpu, BasicFeatureAndMulticoreAgree) {
  auto f = test::random_field(41, 29, 3, 1.5f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  for (auto n : {Neighbourhood::Eight, Neighbourhood::Four}) {
    for (auto u : {Update::Chromatic, Update::Synchronous}) {
      MrfOptions o = options(n, u, 40, 0.002);
      auto a = field.initial, b = field.initial, c = field.initial;
      auto sa = gibbs_cpu(field, a, o, CpuAlgorithm::Feature);
      auto grid = f.grid();
      auto sb = gibbs_cpu(field, b, o, CpuAlgorithm::Basic, 0, &grid, &f.model);
      auto sc = gibbs_cpu(field, c, o, CpuAlgorithm::Multicore, 3);
      EXPECT_EQ(a, b);
      EXPECT_EQ(a, c);
      EXPECT_EQ(sa.changes, sb.changes);
      EXPECT_EQ(sa.changes, sc.changes);
      EXPECT_EQ(sa.sweeps, sc.sweeps);
      EXPECT_NE(a, field.initial) << "the sweeps changed nothing";
    }
  }
}

// The classifier's pooled sweeps (a phase a pool job) and the pooled energies equal the
// single-threaded Feature path for any pool size, both updates, with and without the early stop.
TEST(GibbsCpu, APoolOfAnySizeGivesTheFeatureLabels) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  auto f = test::random_field(37, 23, seed, 1.5f);
  const EnergyField field = feature_energy_cpu(f.grid(), f.model);
  for (int threads : {1, 2, 3, 5}) {
    WorkerPool pool(threads);
    EnergyField pooled;
    feature_energy_cpu(f.grid(), f.model, pooled, &pool);
    EXPECT_EQ(pooled.ef, field.ef);
    EXPECT_EQ(pooled.initial, field.initial);
    for (auto u : {Update::Chromatic, Update::Synchronous}) {
      for (double stop : {0.0, 0.002}) {
        MrfOptions o = options(Neighbourhood::Eight, u, 30, stop, seed);
        auto a = field.initial, b = field.initial;
        auto sa = gibbs_cpu(field, a, o, CpuAlgorithm::Feature);
        auto sb = gibbs_cpu(field, b, o, pool);
        EXPECT_EQ(a, b) << threads << " threads";
        EXPECT_EQ(sa.changes, sb.changes);
        EXPECT_EQ(sa.sweeps, sb.sweeps);
      }
    }
  }
}

TEST(GibbsCpu, UnknownStaysUnknownAndReturnsNeverBecomeUnknown) {
  // Half the grid without returns: the cells with returns are surrounded by unknowns.
  auto f = test::random_field(30, 30, 11, 1.0f, 0.5f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  auto labels = field.initial;
  MrfOptions o = options(Neighbourhood::Eight, Update::Chromatic, 60);
  o.schedule.t0 = 20.0f;  // hot: every label is drawn often
  gibbs_cpu(field, labels, o);
  for (size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(labels[i] == kUnknownLabel, field.initial[i] == kUnknownLabel) << "cell " << i;
  }
}

TEST(GibbsCpu, AnnealingLowersEnergyAndSmoothsNoise) {
  auto f = test::random_field(60, 60, 21, 2.5f, 0.0f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  auto labels = field.initial;
  gibbs_cpu(field, labels, options(Neighbourhood::Eight, Update::Chromatic, 100));
  EXPECT_LT(total_energy(field, labels, 0.8f, true),
            total_energy(field, field.initial, 0.8f, true));
  size_t ml_right = 0, mrf_right = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    ml_right += field.initial[i] == f.truth[i];
    mrf_right += labels[i] == f.truth[i];
  }
  EXPECT_GT(mrf_right, ml_right) << "MRF " << mrf_right << " vs per-cell ML " << ml_right;
}

TEST(GibbsCpu, RejectsBadInput) {
  auto f = test::random_field(5, 5, 1);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  std::vector<uint8_t> wrong(7);
  EXPECT_THROW(gibbs_cpu(field, wrong, MrfOptions{}), std::invalid_argument);
  auto labels = field.initial;
  EXPECT_THROW(gibbs_cpu(field, labels, MrfOptions{}, CpuAlgorithm::Basic), std::invalid_argument);
  MrfOptions o;
  o.schedule.rate = 0.0f;
  EXPECT_THROW(gibbs_cpu(field, labels, o), std::invalid_argument);
}

// gibbs_stop_args against the rule it implements (the CPU schedule's early stop): sweep s's
// dispatches get their full workgroup counts while counts[s - 1] >= the threshold, else 0 in x.
class GibbsStopArgsTest : public vkt::test::VulkanTest {};

TEST_F(GibbsStopArgsTest, WritesFullCountsUntilTheStopThenZero) {
  const std::vector<uint32_t> changes = {500, 120, 99, 0, 300};  // cells changed per sweep
  const uint32_t threshold = 100;
  Buffer<uint32_t> counts(ctx(), changes), args(ctx(), changes.size() * 12);
  args.fill_bytes(0xff);
  Kernel k(ctx(), "gibbs_stop_args", {1, 1, 1});
  GibbsStopArgsPush push{0, threshold, 3, 0, {7, 8, 9, 0}, {2, 3, 4, 0}};
  CommandList list(ctx());
  list.begin();
  for (uint32_t s = 1; s < changes.size(); ++s) {
    push.sweep = s;
    list.dispatch(k, {&counts, &args}, push, {1});
  }
  list.end();
  list.run();
  auto got = args.download();
  for (uint32_t s = 1; s < changes.size(); ++s) {
    const bool stopped = changes[s - 1] < threshold;
    for (uint32_t d = 0; d < 4; ++d) {
      const size_t at = (s * 4 + d) * 3;
      if (d == 3) {  // not one of the sweep's 3 dispatches: left alone
        EXPECT_EQ(got[at], 0xffffffffu) << s;
        continue;
      }
      EXPECT_EQ(got[at], stopped ? 0u : push.groups_x[d]) << "sweep " << s << " dispatch " << d;
      EXPECT_EQ(got[at + 1], push.groups_y[d]);
      EXPECT_EQ(got[at + 2], 1u);
    }
  }
}

using Case = std::tuple<std::pair<int, int>, Neighbourhood, Update, GibbsKernel, double>;
class GibbsVulkanTest : public vkt::test::VulkanTest, public ::testing::WithParamInterface<Case> {};

TEST_P(GibbsVulkanTest, IdenticalToCpu) {
  auto [size, n, u, kernel, stop] = GetParam();
  auto [rows, cols] = size;
  for (uint32_t seed : {1u, 99u}) {
    auto f = test::random_field(rows, cols, seed * 1000 + uint32_t(rows * cols), 1.5f);
    EnergyField field = feature_energy_cpu(f.grid(), f.model);
    MrfOptions o = options(n, u, 100, stop, seed);
    auto cpu = field.initial, gpu = field.initial;
    auto scpu = gibbs_cpu(field, cpu, o);
    auto sgpu = gibbs_vulkan(ctx(), field, gpu, o, nullptr, kernel);
    size_t differ = 0;
    for (size_t i = 0; i < cpu.size(); ++i) differ += cpu[i] != gpu[i];
    ASSERT_EQ(differ, 0u) << "cells differing, seed " << seed;
    EXPECT_EQ(sgpu.sweeps, scpu.sweeps);
    if (stop > 0) {
      EXPECT_EQ(sgpu.changes, scpu.changes);
    }
    bool eight = n == Neighbourhood::Eight;
    double ec = total_energy(field, cpu, o.alpha, eight),
           eg = total_energy(field, gpu, o.alpha, eight);
    EXPECT_LE(std::abs(eg - ec), 1e-5 * std::max(1.0, std::abs(ec)));
  }
}

// Every size x neighbourhood x stop; chromatic with the fast and the naive shader, synchronous
// (one shader).
std::vector<Case> cases() {
  std::vector<Case> out;
  for (auto size : {std::pair{1, 1}, std::pair{2, 3}, std::pair{37, 23}, std::pair{64, 81}}) {
    for (auto n : {Neighbourhood::Eight, Neighbourhood::Four}) {
      for (double stop : {0.0, 0.01}) {
        out.emplace_back(size, n, Update::Chromatic, GibbsKernel::Fast, stop);
        out.emplace_back(size, n, Update::Chromatic, GibbsKernel::Naive, stop);
        out.emplace_back(size, n, Update::Synchronous, GibbsKernel::Fast, stop);
      }
    }
  }
  return out;
}
INSTANTIATE_TEST_SUITE_P(Fields, GibbsVulkanTest, ::testing::ValuesIn(cases()));

}  // namespace
}  // namespace vkt::mrf
