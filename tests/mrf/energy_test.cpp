// Feature energy (000 Eq. 4): CPU against a double-precision transcription of the equation,
// shader against CPU bit for bit, empty cells, bad models and bad features.
// Shaders exercised against their CPU reference here: feature_energy.
#include "host/mrf/energy.h"

#include <cmath>

#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

double eq4(const float* f, const EnergyModel& m, int c) {
  double e = 0;
  for (size_t k = 0; k < m.feature_index.size(); ++k) {
    double d = double(f[m.feature_index[k]]) - m.mean[c][k], s = m.stddev[c][k];
    e += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
  }
  return e;
}

TEST(FeatureEnergy, MatchesEquation4AndMarksEmptyCells) {
  auto f = test::random_field(17, 23, 5);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  ASSERT_EQ(field.ef.size(), size_t(17 * 23 * 4));
  size_t empty = 0;
  for (size_t i = 0; i < field.cells(); ++i) {
    const float* v = f.values.data() + i * 4;
    if (v[0] == 0) {
      ++empty;
      EXPECT_EQ(field.initial[i], kUnknownLabel);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(field.ef[i * 4 + c], 0.0f);
      continue;
    }
    double best = 1e300;
    int arg = -1;
    for (int c = 0; c < 3; ++c) {
      double ref = eq4(v, f.model, c);
      EXPECT_NEAR(field.ef[i * 4 + c], ref, 1e-5 * std::max(1.0, std::abs(ref))) << "cell " << i;
      if (ref < best) best = ref, arg = c;
    }
    EXPECT_EQ(field.initial[i], arg) << "cell " << i;
  }
  EXPECT_GT(empty, 0u);
}

// The minimum-count rule: a term whose min_count exceeds the cell's point count is left out
// (quadratic and log part) for every class; the shader agrees to the bit.
test::RandomField sparse_field(int rows, int cols, uint32_t seed) {
  auto f = test::random_field(rows, cols, seed);
  f.model.min_count = {1, 5, 20};  // counts are 1..50
  f.model.prepare(f.stride);
  return f;
}

TEST(FeatureEnergy, MinimumCountRuleLeavesOutTermsOfSparseCells) {
  auto f = sparse_field(19, 21, 3);
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  size_t partial = 0;
  for (size_t i = 0; i < field.cells(); ++i) {
    const float* v = f.values.data() + i * 4;
    if (v[0] == 0) continue;
    partial += v[0] < 20;
    for (int c = 0; c < 3; ++c) {
      double ref = 0;
      for (size_t k = 0; k < 3; ++k) {
        if (v[0] < float(f.model.min_count[k])) continue;
        double d = double(v[f.model.feature_index[k]]) - f.model.mean[c][k], s = f.model.stddev[c][k];
        ref += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
      }
      EXPECT_NEAR(field.ef[i * 4 + c], ref, 1e-5 * std::max(1.0, std::abs(ref))) << "cell " << i;
    }
  }
  EXPECT_GT(partial, 20u);
  EnergyModel m = f.model;
  m.min_count = {1, 2};
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  m.min_count = {1, 2, 70000};
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  EXPECT_EQ(feature_min_count("height_std"), 2u);
  EXPECT_EQ(feature_min_count("height_disturbance"), 3u);
  EXPECT_EQ(feature_min_count("max_step"), 1u);
}

TEST(FeatureEnergy, NonFiniteFeaturesAddNothing) {
  auto f = test::random_field(3, 3, 9, 1.0f, 0.0f);
  f.values[4 + 2] = NAN;
  f.values[8 + 3] = INFINITY;
  EnergyField field = feature_energy_cpu(f.grid(), f.model);
  for (float e : field.ef) EXPECT_TRUE(std::isfinite(e));
}

TEST(FeatureEnergy, RejectsBadModelsAndGrids) {
  auto f = test::random_field(4, 4, 1);
  EnergyModel m = f.model;
  m.stddev[1][0] = 0.0f;
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  m = f.model;
  m.feature_index[0] = 7;
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  m = f.model;
  m.mean[2].pop_back();
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  m = f.model;
  m.mean[0][1] = NAN;
  EXPECT_THROW(m.prepare(4), std::invalid_argument);
  FeatureGrid g = f.grid();
  g.values = g.values.subspan(1);
  EXPECT_THROW(feature_energy_cpu(g, f.model), std::invalid_argument);
  g = f.grid();
  g.rows = 0;
  EXPECT_THROW(feature_energy_cpu(g, f.model), std::invalid_argument);
}

class FeatureEnergyRuleTest : public vkt::test::VulkanTest {};

class FeatureEnergyVulkanTest : public vkt::test::VulkanTest,
                                public ::testing::WithParamInterface<std::pair<int, int>> {};

TEST_P(FeatureEnergyVulkanTest, ShaderMatchesCpuBitForBit) {
  auto [rows, cols] = GetParam();
  auto f = test::random_field(rows, cols, uint32_t(rows * 131 + cols), 2.0f);
  if (rows * cols > 3) f.values[4 * 2 + 1] = NAN;  // a non-finite feature in a cell with returns
  EnergyField cpu = feature_energy_cpu(f.grid(), f.model);
  EnergyField gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  ASSERT_EQ(gpu.ef.size(), cpu.ef.size());
  for (size_t i = 0; i < cpu.ef.size(); ++i) ASSERT_EQ(gpu.ef[i], cpu.ef[i]) << "value " << i;
  EXPECT_EQ(gpu.initial, cpu.initial);
}

TEST_F(FeatureEnergyRuleTest, ShaderAppliesTheMinimumCountRuleBitForBit) {
  auto f = sparse_field(37, 23, 9);
  EnergyField cpu = feature_energy_cpu(f.grid(), f.model), gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  ASSERT_EQ(gpu.ef.size(), cpu.ef.size());
  for (size_t i = 0; i < cpu.ef.size(); ++i) ASSERT_EQ(gpu.ef[i], cpu.ef[i]) << "value " << i;
  EXPECT_EQ(gpu.initial, cpu.initial);
}

// One-sided terms (the obstacle class's option): d = 0 above the mean, the Gaussian below it;
// the log part stays. CPU against a double reference, the shader to the bit.
TEST_F(FeatureEnergyRuleTest, OneSidedTermsPenaliseOnlyValuesBelowTheMean) {
  auto f = sparse_field(23, 19, 5);
  f.model.one_sided[2] = {1, 0, 1};
  f.model.prepare(f.stride);
  EnergyField cpu = feature_energy_cpu(f.grid(), f.model);
  size_t above = 0;
  for (size_t i = 0; i < cpu.cells(); ++i) {
    const float* v = f.values.data() + i * 4;
    if (v[0] == 0) continue;
    for (int c = 0; c < 3; ++c) {
      double ref = 0;
      for (size_t k = 0; k < 3; ++k) {
        if (v[0] < float(f.model.min_count[k])) continue;
        double d = double(v[f.model.feature_index[k]]) - f.model.mean[c][k], s = f.model.stddev[c][k];
        if (f.model.one_sided[c][k] && d > 0) d = 0, above += c == 2;
        ref += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
      }
      EXPECT_NEAR(cpu.ef[i * 4 + c], ref, 1e-5 * std::max(1.0, std::abs(ref))) << "cell " << i;
    }
  }
  EXPECT_GT(above, 20u);
  EnergyField gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  for (size_t i = 0; i < cpu.ef.size(); ++i) ASSERT_EQ(gpu.ef[i], cpu.ef[i]) << "value " << i;
  EXPECT_EQ(gpu.initial, cpu.initial);
  EnergyModel m = f.model;
  m.one_sided[1] = {1};
  EXPECT_THROW(m.prepare(f.stride), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(OddSizes, FeatureEnergyVulkanTest,
                         ::testing::Values(std::pair{1, 1}, std::pair{7, 13}, std::pair{200, 200}));

}  // namespace
}  // namespace vkt::mrf
