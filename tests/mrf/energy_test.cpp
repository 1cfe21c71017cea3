// SPDX-License-Identifier: Apache-2.0
// Feature energy (000 Eq. 4): CPU against a double-precision transcription of the equation,
// shader against CPU bit for bit, empty cells, bad models and bad features.
// Shaders exercised against their CPU reference here: feature_energy.
#include "host/mrf/energy.h"

#include <cmath>
#include <string>
#include <bit>
#include <random>

#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

// The shader's Ef and initial labels equal the CPU's bit for bit.
void expect_same_bits(const EnergyField& gpu, const EnergyField& cpu) {
  ASSERT_EQ(gpu.ef.size(), cpu.ef.size());
  for (size_t i = 0; i < cpu.ef.size(); ++i) ASSERT_EQ(gpu.ef[i], cpu.ef[i]) << "value " << i;
  EXPECT_EQ(gpu.initial, cpu.initial);
}

// A random Gaussian over 3 features for a mixture component of class e.cls: means about
// 1.5 * cls, deviations 0.3-1.3 (the classes overlap, so every component wins some cells).
void random_gaussian(EnergyModel::Extra& e, std::mt19937& rng) {
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (int k = 0; k < 3; ++k) {
    e.mean.push_back(float(e.cls) * 1.5f + 2.0f * uni(rng) - 1.0f);
    e.stddev.push_back(0.3f + uni(rng));
  }
}

double eq4(const float* f, const EnergyModel& m, int c) {
  double e = 0;
  for (size_t k = 0; k < m.feature_index.size(); ++k) {
    double d = double(f[m.feature_index[k]]) - m.mean[c][k], s = m.stddev[c][k];
    e += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
  }
  return e;
}

// The CPU path's grouped energies (components by count band, eight side by side) equal the
// one-component-at-a-time class_feature_energy bit for bit: many components a class and band
// (several groups of eight), overlapping and empty bands, one-sided terms, the minimum-count
// rule and NaN / Inf features, on a fresh random model each run.
TEST(FeatureEnergy, GroupedComponentsEqualTheScalarEnergyBitForBit) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  auto f = test::random_field(31, 17, seed);
  for (size_t i = 0; i < f.values.size(); i += 4) {
    f.values[i] = float(1 + rng() % 40);  // point counts across every band
    if (uni(rng) < 0.05f) f.values[i + 1 + rng() % 3] = uni(rng) < 0.5f ? NAN : -INFINITY;
  }
  f.model.min_count = {1, 2, 3};
  f.model.one_sided[2] = {1, 0, 1};
  f.model.count_from = {0.0f, 4.0f, 0.0f};
  f.model.count_to = {30.0f, INFINITY, 4.0f};
  const std::vector<std::pair<float, float>> bands = {
      {0.0f, 4.0f}, {4.0f, 30.0f}, {30.0f, INFINITY}, {2.0f, 12.0f}, {9.0f, 4.0f}};
  for (int x = 0; x < 90; ++x) {
    EnergyModel::Extra e;
    e.cls = int(rng() % 3);
    const auto& band = bands[rng() % bands.size()];
    e.count_from = band.first;
    e.count_to = band.second;
    e.weight_energy = 3.0f * uni(rng) - 1.0f;
    random_gaussian(e, rng);
    f.model.extra.push_back(e);
  }
  f.model.obstacle_lock = 1.0f;
  f.model.prepare(f.stride);
  ASSERT_GT(f.model.columns, 0u);
  for (size_t cell = 0; cell < f.values.size() / 4; ++cell) {
    const float* v = &f.values[cell * 4];
    float grouped[3], scalar[3];
    cell_feature_energies(v, f.model, grouped);
    for (int c = 0; c < 3; ++c) scalar[c] = class_feature_energy(v, f.model, c);
    if (scalar[2] + f.model.obstacle_lock < std::min(scalar[0], scalar[1]))
      for (int c = 0; c < 2; ++c)  // 1e30: energy.cpp's clamp
        scalar[c] = std::min(scalar[c] + kObstacleLockEnergy, 1e30f);
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(std::bit_cast<uint32_t>(grouped[c]), std::bit_cast<uint32_t>(scalar[c]))
          << "cell " << cell << " class " << c << " count " << v[0];
  }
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
        double d = double(v[f.model.feature_index[k]]) - f.model.mean[c][k],
               s = f.model.stddev[c][k];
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
  ASSERT_NO_FATAL_FAILURE(expect_same_bits(gpu, cpu));
}

TEST_F(FeatureEnergyRuleTest, ShaderAppliesTheMinimumCountRuleBitForBit) {
  auto f = sparse_field(37, 23, 9);
  EnergyField cpu = feature_energy_cpu(f.grid(), f.model),
              gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  ASSERT_NO_FATAL_FAILURE(expect_same_bits(gpu, cpu));
}

// The obstacle lock: a cell whose obstacle energy is below both drivable energies by more than
// the margin gets kObstacleLockEnergy on both (the definition, on fresh random fields), the
// shader to the bit; off (+inf) changes nothing; NaN is refused.
TEST_F(FeatureEnergyRuleTest, ObstacleLockRaisesTheDrivableEnergiesOfStrongObstacleCells) {
  auto f = test::random_field(41, 29, 20261222u, 2.0f);
  const EnergyField open = feature_energy_cpu(f.grid(), f.model);
  f.model.obstacle_lock = 0.5f;
  f.model.prepare(f.stride);
  const EnergyField cpu = feature_energy_cpu(f.grid(), f.model);
  size_t locked = 0, free_cells = 0;
  for (size_t i = 0; i < cpu.cells(); ++i) {
    const float* e = &open.ef[i * 4];
    const bool lock = f.values[i * size_t(f.stride)] > 0 && e[2] + 0.5f < std::min(e[0], e[1]);
    for (int c = 0; c < 2; ++c)
      ASSERT_EQ(cpu.ef[i * 4 + c], lock ? std::min(e[c] + kObstacleLockEnergy, 1e30f) : e[c]);
    ASSERT_EQ(cpu.ef[i * 4 + 2], e[2]);
    locked += lock;
    free_cells += !lock;
  }
  EXPECT_GT(locked, 20u);  // the field has both kinds of cell
  EXPECT_GT(free_cells, 20u);
  const EnergyField gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  ASSERT_NO_FATAL_FAILURE(expect_same_bits(gpu, cpu));
  f.model.obstacle_lock = NAN;
  EXPECT_THROW(f.model.prepare(f.stride), std::invalid_argument);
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
        double d = double(v[f.model.feature_index[k]]) - f.model.mean[c][k],
               s = f.model.stddev[c][k];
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

// Many components over several count bands, as the built-in real model (3 classes x count bands
// x further splits; the shader groups them by band on the host): disjoint bands, a band that
// overlaps two others, a band no cell reaches and an empty band (from > to), on fresh random
// fields with non-finite features. CPU against the definition (min over the components whose
// band holds the cell, double), the shader to the bit.
TEST_F(FeatureEnergyRuleTest, ManyComponentsInSeveralCountBandsMatchBitForBit) {
  for (uint32_t seed : {20261222u, 7u}) {
    auto f = sparse_field(53, 47, seed);
    std::mt19937 rng(seed + 1);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (size_t i = 0; i < f.values.size(); i += 4) {
      if (uni(rng) < 0.03f) f.values[i + 1 + rng() % 3] = uni(rng) < 0.5f ? NAN : INFINITY;
    }
    f.model.count_to = {3.0f, 8.0f, INFINITY};
    f.model.weight_energy = {0.1f, 0.4f, 0.9f};
    f.model.obstacle_lock = 0.8f;
    const std::vector<std::pair<float, float>> bands = {
        {0.0f, 3.0f},  {3.0f, 8.0f},     {8.0f, 20.0f}, {20.0f, INFINITY},
        {5.0f, 30.0f}, {100.0f, 200.0f}, {9.0f, 4.0f}};
    for (int x = 0; x < 66; ++x) {
      EnergyModel::Extra e;
      e.cls = x % 3;  // with x % 7 bands: every class in every band
      const auto& band = bands[size_t(x) % bands.size()];
      e.count_from = band.first;
      e.count_to = band.second;
      e.weight_energy = 2.0f * uni(rng);
      random_gaussian(e, rng);
      f.model.extra.push_back(e);
    }
    f.model.prepare(f.stride);
    auto gauss = [&](const float* v, const std::vector<float>& mean, const std::vector<float>& sd) {
      double e = 0;
      for (size_t k = 0; k < 3; ++k) {
        double value = v[f.model.feature_index[k]];
        if (v[0] < float(f.model.min_count[k]) || !std::isfinite(value)) continue;
        double d = value - mean[k], s = sd[k];
        e += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
      }
      return e;
    };
    const EnergyField open = [&] {
      EnergyModel m = f.model;
      m.obstacle_lock = INFINITY;
      m.prepare(f.stride);
      return feature_energy_cpu(f.grid(), m);
    }();
    std::array<size_t, 5> cells_in_band{};  // cells in [0,3), [3,5), [5,8), [8,20), [20,30)
    for (size_t i = 0; i < open.cells(); ++i) {
      const float* v = f.values.data() + i * 4;
      if (v[0] == 0) continue;
      const float n = v[0];
      cells_in_band[n < 3 ? 0 : n < 5 ? 1 : n < 8 ? 2 : n < 20 ? 3 : 4] += n < 30;
      for (int c = 0; c < 3; ++c) {
        double best = INFINITY;
        if (n >= f.model.count_from[c] && n < f.model.count_to[c])
          best = gauss(v, f.model.mean[c], f.model.stddev[c]) + f.model.weight_energy[c];
        for (const auto& e : f.model.extra) {
          if (e.cls == c && n >= e.count_from && n < e.count_to)
            best = std::min(best, gauss(v, e.mean, e.stddev) + e.weight_energy);
        }
        ASSERT_FALSE(std::isinf(best)) << "cell " << i;  // every count has a component
        EXPECT_NEAR(open.ef[i * 4 + c], best, 1e-4 * std::max(1.0, std::abs(best)))
            << "cell " << i << " class " << c;
      }
    }
    for (size_t b : cells_in_band) EXPECT_GT(b, 20u);
    for (bool lock : {false, true}) {
      EnergyModel m = f.model;
      if (!lock) m.obstacle_lock = INFINITY;
      m.prepare(f.stride);
      const EnergyField cpu = lock ? feature_energy_cpu(f.grid(), m) : open;
      const EnergyField gpu = feature_energy_vulkan(ctx(), f.grid(), m);
      ASSERT_NO_FATAL_FAILURE(expect_same_bits(gpu, cpu));
    }
  }
}

// Mixture components, point-count gates and class offsets (host/mrf/README.md "Class model"):
// Ef(c) = min over the class's components whose count band holds the cell of (Eq. 4 + weight
// energy), + offset[c]; 1e30 when no component applies. CPU against a double reference, the
// shader to the bit (fresh random components on a random field).
TEST_F(FeatureEnergyRuleTest, MixturesGatesAndOffsetsMatchTheirDefinitionBitForBit) {
  for (uint32_t seed : {3u, 11u}) {
    auto f = sparse_field(41, 29, seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    f.model.weight_energy = {0.3f, 0.0f, 1.1f};
    f.model.count_from = {0.0f, 0.0f, 10.0f};        // obstacle's first component: 10+ points only
    f.model.count_to = {INFINITY, 25.0f, INFINITY};  // rough's: below 25
    f.model.offset = {0.0f, -0.7f, -2.5f};
    for (int x = 0; x < 4; ++x) {
      EnergyModel::Extra e;
      e.cls = x % 2 ? 2 : 0;
      e.weight_energy = 0.2f + uni(rng);
      e.count_from = x == 3 ? 1.0f : 0.0f;
      e.count_to = x == 3 ? 10.0f : INFINITY;
      random_gaussian(e, rng);
      f.model.extra.push_back(e);
    }
    f.model.prepare(f.stride);
    auto gauss = [&](const float* v, const std::vector<float>& mean, const std::vector<float>& sd) {
      double e = 0;
      for (size_t k = 0; k < 3; ++k) {
        if (v[0] < float(f.model.min_count[k])) continue;
        double d = double(v[f.model.feature_index[k]]) - mean[k], s = sd[k];
        e += d * d / (2 * s * s) + std::log(std::sqrt(2 * M_PI) * s);
      }
      return e;
    };
    EnergyField cpu = feature_energy_cpu(f.grid(), f.model);
    size_t from_extra = 0, none = 0;
    for (size_t i = 0; i < cpu.cells(); ++i) {
      const float* v = f.values.data() + i * 4;
      if (v[0] == 0) continue;
      for (int c = 0; c < 3; ++c) {
        double best = INFINITY;
        bool extra_won = false;
        if (v[0] >= f.model.count_from[c] && v[0] < f.model.count_to[c])
          best = gauss(v, f.model.mean[c], f.model.stddev[c]) + f.model.weight_energy[c];
        for (const auto& e : f.model.extra) {
          if (e.cls != c || !(v[0] >= e.count_from && v[0] < e.count_to)) continue;
          double g = gauss(v, e.mean, e.stddev) + e.weight_energy;
          if (g < best) best = g, extra_won = true;
        }
        if (std::isinf(best)) {
          ++none;
          EXPECT_EQ(cpu.ef[i * 4 + c], 1e30f) << "cell " << i;  // no component for this count
          continue;
        }
        from_extra += extra_won;
        double ref = best + f.model.offset[c];
        EXPECT_NEAR(cpu.ef[i * 4 + c], ref, 1e-5 * std::max(1.0, std::abs(ref)))
            << "cell " << i << " class " << c;
      }
    }
    EXPECT_GT(from_extra, 50u);
    EXPECT_GT(none,
              50u);  // rough from 25 points: no component (obstacle below 10: the gated extra)
    EnergyField gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
    ASSERT_NO_FATAL_FAILURE(expect_same_bits(gpu, cpu));
  }
  // A class left without any component for some counts gets 1e30 on both backends.
  auto f = sparse_field(9, 7, 2);
  f.model.count_from[2] = 1e6f;
  f.model.prepare(f.stride);
  EnergyField cpu = feature_energy_cpu(f.grid(), f.model),
              gpu = feature_energy_vulkan(ctx(), f.grid(), f.model);
  for (size_t i = 0; i < cpu.cells(); ++i) {
    if (f.values[i * 4] > 0) {
      EXPECT_EQ(cpu.ef[i * 4 + 2], 1e30f);
    }
    for (int c = 0; c < 4; ++c) ASSERT_EQ(gpu.ef[i * 4 + c], cpu.ef[i * 4 + c]);
  }
  EnergyModel bad = f.model;
  bad.extra.push_back({5, 0.0f, 0.0f, INFINITY, {0, 0, 0}, {1, 1, 1}, {}, {}});
  EXPECT_THROW(bad.prepare(f.stride), std::invalid_argument);
  bad = f.model;
  bad.extra.push_back({1, 0.0f, 0.0f, INFINITY, {0, 0}, {1, 1}, {}, {}});
  EXPECT_THROW(bad.prepare(f.stride), std::invalid_argument);
  bad = f.model;
  bad.offset[1] = NAN;
  EXPECT_THROW(bad.prepare(f.stride), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(OddSizes, FeatureEnergyVulkanTest,
                         ::testing::Values(std::pair{1, 1}, std::pair{7, 13}, std::pair{200, 200}));

}  // namespace
}  // namespace vkt::mrf
