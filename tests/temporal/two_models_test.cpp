// SPDX-License-Identifier: Apache-2.0
// Two class models in the temporal classifier (host/temporal/README.md "Two class models"): the
// energy step's per-cell model choice on the CPU (each cell's energies are its model's) and in
// the energy shader (bit-identical to the CPU on fresh random inputs, validation layer on), and
// the classifier's choice from the scan's own returns: one model when none qualifies, the CPU
// and Vulkan labels the same over a fused drive, and the faults.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>
#include <random>

#include "host/grid/class_model.h"
#include "host/mrf/energy.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "host/temporal/temporal_fusion.h"
#include "tests/mrf/field_support.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

using mrf::CellModelChoice;
using mrf::EnergyField;

std::string thrown(auto&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A second model unlike the first: other means, mixture components in two count bands, a class
// offset, the minimum-count rule and the obstacle lock (every branch of the shader).
mrf::EnergyModel other_model(uint32_t seed) {
  auto f = mrf::test::random_field(2, 2, seed ^ 0x9e3779b9u);
  mrf::EnergyModel m = f.model;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (int x = 0; x < 12; ++x) {
    mrf::EnergyModel::Extra e;
    e.cls = int(rng() % 3);
    e.count_from = x % 2 ? 0.0f : 4.0f;
    e.count_to = x % 2 ? 4.0f : INFINITY;
    e.weight_energy = uni(rng);
    for (int k = 0; k < 3; ++k) {
      e.mean.push_back(float(e.cls) * 1.5f + 2.0f * uni(rng) - 1.0f);
      e.stddev.push_back(0.3f + uni(rng));
    }
    m.extra.push_back(e);
  }
  m.offset = {0.0f, 0.25f, -0.5f};
  m.min_count = {1, 2, 3};
  m.obstacle_lock = 2.0f;
  m.prepare(4);
  return m;
}

std::vector<uint8_t> random_choice(size_t cells, std::mt19937& rng) {
  std::vector<uint8_t> choice(cells);
  for (auto& c : choice) c = uint8_t(rng() % 2);
  return choice;
}

TEST(TwoModels, EachCellTakesItsModelsEnergies) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  auto f = mrf::test::random_field(29, 31, seed);
  auto own = mrf::test::random_field(29, 31, seed + 1);  // the own points' features
  const mrf::EnergyModel second = other_model(seed);
  const auto choice = random_choice(f.rows * size_t(f.cols), rng);
  const mrf::FeatureGrid own_grid = own.grid();
  for (const mrf::FeatureGrid* features :
       {static_cast<const mrf::FeatureGrid*>(nullptr), &own_grid}) {
    const CellModelChoice pick{choice, &second, features};
    EnergyField field;
    mrf::feature_energy_cpu(f.grid(), f.model, field, nullptr, &pick);
    const EnergyField a = mrf::feature_energy_cpu(f.grid(), f.model);
    const EnergyField b = mrf::feature_energy_cpu(features ? own.grid() : f.grid(), second);
    size_t seconds = 0;
    for (size_t cell = 0; cell < choice.size(); ++cell) {
      const EnergyField& want = choice[cell] ? b : a;
      seconds += choice[cell];
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(std::bit_cast<uint32_t>(field.ef[cell * 4 + c]),
                  std::bit_cast<uint32_t>(want.ef[cell * 4 + c]))
            << "cell " << cell;
      ASSERT_EQ(field.initial[cell], want.initial[cell]) << "cell " << cell;
    }
    EXPECT_GT(seconds, 0u);
  }
}

TEST(TwoModels, BadChoicesAreRefused) {
  auto f = mrf::test::random_field(5, 6, 3);
  const mrf::EnergyModel second = other_model(3);
  std::vector<uint8_t> short_choice(29);
  EnergyField field;
  CellModelChoice pick{short_choice, &second, nullptr};
  EXPECT_EQ(thrown([&] { mrf::feature_energy_cpu(f.grid(), f.model, field, nullptr, &pick); }),
            "feature_energy: 29 model choices for 30 cells");
  std::vector<uint8_t> choice(30);
  pick = {choice, nullptr, nullptr};
  EXPECT_EQ(thrown([&] { mrf::feature_energy_cpu(f.grid(), f.model, field, nullptr, &pick); }),
            "feature_energy: the second model is missing");
  auto other = mrf::test::random_field(6, 5, 4);
  const mrf::FeatureGrid g = other.grid();
  pick = {choice, &second, &g};
  EXPECT_EQ(thrown([&] { mrf::feature_energy_cpu(f.grid(), f.model, field, nullptr, &pick); }),
            "feature_energy: the second model's features differ in shape");
}

class TwoModelsVulkan : public test::VulkanTest {};

// The shader's per-cell choice: two dispatches (each its model's cells) give the CPU's field bit
// for bit, on the same features and on a second feature buffer.
TEST_F(TwoModelsVulkan, EnergiesBitIdenticalToTheCpu) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  for (auto [rows, cols] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{200, 200}}) {
    auto f = mrf::test::random_field(rows, cols, seed + uint32_t(rows), 2.0f);
    auto own = mrf::test::random_field(rows, cols, seed + 7u * uint32_t(rows), 2.0f);
    const mrf::EnergyModel second = other_model(seed + uint32_t(cols));
    const auto choice = random_choice(size_t(rows) * size_t(cols), rng);
    const mrf::FeatureGrid own_grid = own.grid();
    for (const mrf::FeatureGrid* features :
         {static_cast<const mrf::FeatureGrid*>(nullptr), &own_grid}) {
      const CellModelChoice pick{choice, &second, features};
      EnergyField cpu;
      mrf::feature_energy_cpu(f.grid(), f.model, cpu, nullptr, &pick);
      const EnergyField gpu = mrf::feature_energy_vulkan(ctx(), f.grid(), f.model, pick);
      ASSERT_EQ(gpu.ef.size(), cpu.ef.size());
      for (size_t i = 0; i < cpu.ef.size(); ++i)
        ASSERT_EQ(std::bit_cast<uint32_t>(gpu.ef[i]), std::bit_cast<uint32_t>(cpu.ef[i]))
            << rows << " x " << cols << " value " << i;
      EXPECT_EQ(gpu.initial, cpu.initial) << rows << " x " << cols;
    }
  }
}

sim::DriveSimOptions small_drive(int frames, uint32_t seed) {
  sim::DriveSimOptions d;
  d.scan.scene = "urban";
  d.scan.azimuth_steps = 256;
  d.scan.seed = seed;
  d.frames = frames;
  d.speed_mps = 10.0f;
  return d;
}

// A second model that differs from the built-in: its obstacle energy offset.
std::shared_ptr<const grid::ClassModel> shifted_builtin(float obstacle_offset) {
  grid::ClassModel m = grid::ClassModel::builtin();
  m.class_offset[2] += obstacle_offset;
  return std::make_shared<const grid::ClassModel>(m);
}

// Classifies a fused simulated drive; each frame's labels.
std::vector<std::vector<uint8_t>> drive_labels(Context* ctx, const mrf::ClassifierOptions& o,
                                               uint32_t seed) {
  mrf::TerrainClassifier c(ctx, grid::ClassModel::builtin(), o);
  temporal::TemporalFusion fusion({}, o.grid);
  std::vector<std::vector<uint8_t>> out;
  sim::simulate_drive(small_drive(3, seed), [&](const sim::DriveFrame& f) {
    const auto points = fusion.fuse(f.points, io::Pose{f.pose});
    const auto l = c.classify(points, {}, f.points.size()).labels;
    out.emplace_back(l.begin(), l.end());
  });
  return out;
}

mrf::ClassifierOptions drive_options() {
  mrf::ClassifierOptions o;
  o.mrf.schedule.max_sweeps = 20;
  o.max_points = 1 << 17;
  return o;
}

TEST(TwoModelsClassifier, OneModelWhereNoCellQualifiesAndAChangeWhereSome) {
  mrf::ClassifierOptions o = drive_options();
  const auto one = drive_labels(nullptr, o, 5);
  o.own_cell_model = shifted_builtin(-3.0f);
  o.own_cell_min = 65535;  // no cell has that many own returns: the first model everywhere
  EXPECT_EQ(drive_labels(nullptr, o, 5), one);
  o.own_cell_min = 2;  // the small drive's cells hold few returns (256 shots a beam and turn)
  const auto two = drive_labels(nullptr, o, 5);
  size_t changed = 0;
  for (size_t k = 0; k < one.size(); ++k)
    for (size_t i = 0; i < one[k].size(); ++i) changed += one[k][i] != two[k][i];
  EXPECT_GT(changed, 0u);      // the shifted model's cheaper obstacle shows in the own cells
  o.own_cell_features = true;  // the CPU path's other source: still a change, still labels
  EXPECT_EQ(drive_labels(nullptr, o, 5).size(), one.size());
}

TEST(TwoModelsClassifier, FaultsAreNamed) {
  mrf::ClassifierOptions o = drive_options();
  grid::ClassModel m = grid::ClassModel::builtin();
  m.ground_frame = !m.ground_frame;
  o.own_cell_model = std::make_shared<const grid::ClassModel>(m);
  EXPECT_EQ(thrown([&] { mrf::TerrainClassifier(nullptr, grid::ClassModel::builtin(), o); }),
            "classifier: the own-cell model's grid (height cap, ground window, max_z, frame) "
            "differs from the model's");
  o.own_cell_model = shifted_builtin(1.0f);
  o.own_cell_min = 0;
  EXPECT_EQ(thrown([&] { mrf::TerrainClassifier(nullptr, grid::ClassModel::builtin(), o); }),
            "classifier: own-cell returns must be in [1, 65535], got 0");
  o.own_cell_min = 4;
  o.cpu_algorithm = mrf::CpuAlgorithm::Basic;
  EXPECT_EQ(thrown([&] { mrf::TerrainClassifier(nullptr, grid::ClassModel::builtin(), o); }),
            "classifier: two class models need the field's sweeps, not basic");
}

// The Vulkan path with two models: the CPU reference's labels, frame by frame, on a fused drive,
// on the fused and on the own points' features.
TEST_F(TwoModelsVulkan, FusedDriveLabelsBitIdenticalToTheCpu) {
  mrf::ClassifierOptions o = drive_options();
  o.own_cell_model = shifted_builtin(-1.5f);
  o.own_cell_min = 2;
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  EXPECT_EQ(drive_labels(&ctx(), o, seed), drive_labels(nullptr, o, seed));
  o.own_cell_features = true;  // the second model on the own points' features (a second pass)
  EXPECT_EQ(drive_labels(&ctx(), o, seed), drive_labels(nullptr, o, seed));
}

}  // namespace
}  // namespace vkt
