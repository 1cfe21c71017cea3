// SPDX-License-Identifier: Apache-2.0
// The built-in recipe, the class model's point filter and sweeps in JSON, the named models.
#include "host/grid/train_recipe.h"

#include <gtest/gtest.h>

#include "host/grid/point_filter.h"

namespace vkt::grid {
namespace {

TEST(TrainRecipe, ModelsCarryThePointFilterAndSweepsThroughJson) {
  ClassModel m = ClassModel::builtin();
  EXPECT_FALSE(std::isfinite(m.max_z));  // the simulator's model: no sensor-frame filter,
  EXPECT_EQ(m.height_cap_m, 2.0f);       // the relative recipe's height cap
  EXPECT_FALSE(m.sweeps.set);            // and the MRF's default schedule (--no-schedule)
  m.max_z = 0.27f;
  m.height_cap_m = 1.5f;
  m.sweeps = {true, 1.0f, 0.85f, 0.05f, 0.001};
  ClassModel r = ClassModel::from_json(m.to_json(), "round trip");
  EXPECT_EQ(r.max_z, 0.27f);
  EXPECT_EQ(r.height_cap_m, 1.5f);
  EXPECT_TRUE(r.sweeps.set);
  EXPECT_EQ(r.sweeps.t0, 1.0f);
  EXPECT_EQ(r.sweeps.rate, 0.85f);
  EXPECT_EQ(r.sweeps.tmin, 0.05f);
  EXPECT_EQ(r.sweeps.stop_fraction, 0.001);
  std::string bad = m.to_json();
  bad.replace(bad.find("\"rate\": 0.85"), 12, "\"rate\": 1.50");
  EXPECT_THROW(ClassModel::from_json(bad, "bad"), std::runtime_error);
  bad = m.to_json();
  bad.replace(bad.find("\"height_cap_m\": 1.5"), 19, "\"height_cap_m\": -1.");
  EXPECT_THROW(ClassModel::from_json(bad, "bad cap"), std::runtime_error);
}

TEST(TrainRecipe, NamedModels) {
  ClassModel real = ClassModel::named("real");
  const TrainRecipe recipe = builtin_recipe();
  EXPECT_EQ(real.features, recipe.features);
  EXPECT_EQ(real.max_z, recipe.max_z);
  EXPECT_EQ(real.height_cap_m, recipe.height_cap_m);
  EXPECT_TRUE(real.sweeps.set);
  EXPECT_GT(real.training_scans, 0u);
  EXPECT_EQ(ClassModel::named("sim").to_json(), ClassModel::builtin().to_json());
  EXPECT_THROW(ClassModel::named("/no/such/model.json"), std::runtime_error);
  EXPECT_TRUE(plain_recipe().splits.empty());
}

TEST(TrainRecipe, PointFilterKeepsLowAndNanPoints) {
  std::vector<io::Point> in = {{0, 0, -1.7f, 0}, {0, 0, 0.5f, 0}, {0, 0, NAN, 0}, {0, 0, 0.27f, 0}};
  std::vector<io::Point> out;
  keep_points_below(in, 0.27f, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].z, -1.7f);
  EXPECT_TRUE(std::isnan(out[1].z));
  EXPECT_EQ(out[2].z, 0.27f);
  keep_points_below(in, INFINITY, out);
  EXPECT_EQ(out.size(), 4u);
}

}  // namespace
}  // namespace vkt::grid
