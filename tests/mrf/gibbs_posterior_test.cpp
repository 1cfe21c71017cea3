// SPDX-License-Identifier: Apache-2.0
// The posterior counts (gibbs.h): lavapipe's gibbs_posterior == posterior_counts_cpu bit for
// bit on fresh random fields (8 and 4 neighbourhoods, odd sizes, the schedule chromatic or
// synchronous); the counts of a sampled cell sum to the sweeps, an unknown cell's are 0 and
// its posterior NaN; the schedule's labels are not changed; a hot chain spreads its counts, a
// cold one keeps them on the schedule's labels; bad input throws.
#include <cmath>
#include <numeric>
#include <random>
#include <tuple>

#include "host/mrf/gibbs.h"
#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

MrfOptions options(Neighbourhood n, Update u, uint32_t seed, int sweeps = 30) {
  MrfOptions o;
  o.neighbourhood = n;
  o.update = u;
  o.seed = seed;
  o.schedule.max_sweeps = sweeps;
  return o;
}

TEST(GibbsPosteriorCpu, CountsSumToTheSweepsAndUnknownIsNaN) {
  auto f = test::random_field(23, 31, 5, 1.5f, 0.2f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  MrfOptions o = options(Neighbourhood::Eight, Update::Chromatic, 3);
  auto labels = field.initial;
  gibbs_cpu(field, labels, o);
  const auto before = labels;
  const int k = 12;
  auto counts = posterior_counts_cpu(field, labels, o, k);
  EXPECT_EQ(labels, before);
  std::vector<float> p(counts.size());
  posterior_from_counts(counts, labels, k, p);
  size_t unknown = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const uint32_t sum = counts[3 * i] + counts[3 * i + 1] + counts[3 * i + 2];
    if (labels[i] == kUnknownLabel) {
      ++unknown;
      EXPECT_EQ(sum, 0u) << i;
      EXPECT_TRUE(std::isnan(p[3 * i])) << i;
    } else {
      EXPECT_EQ(sum, uint32_t(k)) << i;
      EXPECT_FLOAT_EQ(p[3 * i] + p[3 * i + 1] + p[3 * i + 2], 1.0f) << i;
    }
  }
  EXPECT_GT(unknown, 0u) << "the field has no unknown cell: the NaN case is untested";
}

TEST(GibbsPosteriorCpu, HotChainsSpreadColdChainsStay) {
  auto f = test::random_field(30, 30, 8, 1.5f, 0.0f);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  MrfOptions o = options(Neighbourhood::Eight, Update::Chromatic, 1, 100);
  auto labels = field.initial;
  gibbs_cpu(field, labels, o);
  auto mixed = [&](const MrfOptions& m) {
    auto c = posterior_counts_cpu(field, labels, m, 20);
    size_t n = 0, agree = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      n += c[3 * i + labels[i]] != 20u;
      agree += c[3 * i + labels[i]];
    }
    return std::pair{n, double(agree) / (20.0 * double(labels.size()))};
  };
  auto mixed_at = [&](float temperature) {
    auto c = posterior_counts_cpu(field, labels, o, 20, temperature);
    size_t n = 0, agree = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      n += c[3 * i + labels[i]] != 20u;
      agree += c[3 * i + labels[i]];
    }
    return std::pair{n, double(agree) / (20.0 * double(labels.size()))};
  };
  MrfOptions cold = o, hot = o;
  cold.schedule.tmin = 0.05f;  // the last temperature about 0.05
  hot.schedule.t0 = 50.0f;
  hot.schedule.rate = 1.0f;
  hot.schedule.tmin = 50.0f;
  auto [cold_mixed, cold_agree] = mixed(cold);
  auto [hot_mixed, hot_agree] = mixed(hot);
  // The same hot chain by the temperature argument instead of the schedule.
  EXPECT_EQ(posterior_counts_cpu(field, labels, o, 20, 50.0f),
            posterior_counts_cpu(field, labels, hot, 20));
  auto [warm_mixed, warm_agree] = mixed_at(1.0f);
  EXPECT_GT(warm_mixed, cold_mixed);
  EXPECT_LT(warm_mixed, hot_mixed);
  EXPECT_GT(cold_agree, 0.95) << "a cold chain should keep the schedule's labels";
  EXPECT_LT(hot_agree, 0.6) << "a chain at T = 50 should draw nearly uniformly";
  EXPECT_GT(hot_mixed, cold_mixed);
}

TEST(GibbsPosteriorCpu, RejectsBadInput) {
  auto f = test::random_field(5, 5, 1);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  MrfOptions o;
  std::vector<uint8_t> wrong(7, 0);
  EXPECT_THROW(posterior_counts_cpu(field, wrong, o, 4), std::invalid_argument);
  EXPECT_THROW(posterior_counts_cpu(field, field.initial, o, 0), std::invalid_argument);
  EXPECT_THROW(posterior_counts_cpu(field, field.initial, o, 10001), std::invalid_argument);
  EXPECT_THROW(posterior_counts_cpu(field, field.initial, o, 4, -1.0f), std::invalid_argument);
  EXPECT_THROW(posterior_counts_cpu(field, field.initial, o, 4, NAN), std::invalid_argument);
  o.schedule.max_sweeps = 0;
  EXPECT_THROW(posterior_counts_cpu(field, field.initial, o, 4), std::invalid_argument);
  std::vector<uint32_t> counts(5, 0);
  std::vector<float> out(5);
  EXPECT_THROW(posterior_from_counts(counts, field.initial, 4, out), std::invalid_argument);
}

using Case = std::tuple<std::pair<int, int>, Neighbourhood, Update>;
class GibbsPosteriorVulkanTest : public vkt::test::VulkanTest,
                                 public ::testing::WithParamInterface<Case> {};

TEST_P(GibbsPosteriorVulkanTest, IdenticalToCpu) {
  auto [size, n, u] = GetParam();
  auto [rows, cols] = size;
  std::random_device rd;  // fresh fields each run; the seed is printed on failure
  for (int run = 0; run < 2; ++run) {
    const uint32_t seed = rd();
    auto f = test::random_field(rows, cols, seed, 1.5f);
    EnergyField field = feature_energy_cpu(f.grid(), f.model);
    MrfOptions o = options(n, u, seed, 20);
    o.schedule.tmin = 0.5f;  // a warm final temperature: the chain moves
    auto labels = field.initial;
    gibbs_cpu(field, labels, o);
    // The schedule's final temperature (about 1.4 here) and a given one.
    for (float temperature : {0.0f, 0.7f}) {
      auto cpu = posterior_counts_cpu(field, labels, o, 9, temperature);
      auto gpu = posterior_counts_vulkan(ctx(), field, labels, o, 9, temperature);
      ASSERT_EQ(gpu.size(), cpu.size());
      size_t differ = 0;
      for (size_t i = 0; i < cpu.size(); ++i) differ += cpu[i] != gpu[i];
      EXPECT_EQ(differ, 0u) << "counts differing, seed " << seed << ", T " << temperature;
    }
  }
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (auto size : {std::pair{1, 1}, std::pair{2, 3}, std::pair{37, 23}, std::pair{64, 81}})
    for (auto n : {Neighbourhood::Eight, Neighbourhood::Four})
      for (auto u : {Update::Chromatic, Update::Synchronous}) out.emplace_back(size, n, u);
  return out;
}
INSTANTIATE_TEST_SUITE_P(Fields, GibbsPosteriorVulkanTest, ::testing::ValuesIn(cases()));

}  // namespace
}  // namespace vkt::mrf
