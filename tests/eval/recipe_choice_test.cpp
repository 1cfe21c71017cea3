// SPDX-License-Identifier: Apache-2.0
// The training recipe's leave-one-scan-out choice (host/eval/recipe_choice.h): each trial is
// exactly "train on the other scans, classify the one left out, pool the confusion", and the
// best trial wins.
#include "host/eval/recipe_choice.h"

#include <gtest/gtest.h>

#include <cmath>

#include "host/grid/cell_features.h"
#include "host/grid/point_filter.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sensors/scan_frame.h"
#include "host/sim/scan_sim.h"

namespace vkt::eval {
namespace {

constexpr float kSize = 30.0f;

sim::SimulatedScan small_scan(const std::string& scene, uint64_t seed) {
  sim::ScanSimOptions o;
  o.scene = scene;
  o.seed = seed;
  o.grid.size_m = kSize;
  return sim::simulate_scan(o);
}

// The held-out labels of `scans[out]` by hand: train on the others (levelled to their ground
// planes), classify it.
Evaluation held_out_by_hand(const grid::TrainRecipe& recipe,
                            const std::vector<sim::SimulatedScan>& scans, size_t out,
                            const grid::GridSpec& g) {
  std::vector<grid::CellFeatures> f;
  std::vector<std::vector<uint8_t>> t;
  io::PointCloud kept;
  grid::GridSpec capped = g;  // the recipe's height cap shapes the features it trains on
  capped.height_cap_m = recipe.height_cap_m;
  for (size_t k = 0; k < scans.size(); ++k) {
    if (k == out) continue;
    // In the ground frame, as try_recipes and the classifier of the model level each scan.
    sensors::FramedScan framed = sensors::frame_scan(scans[k].points, {}, {}, g);
    grid::keep_points_below(framed.points, recipe.max_z, kept);
    f.push_back(grid::compute_cell_features_cpu(kept, capped, framed.count_scale));
    t.push_back(scans[k].truth);
  }
  grid::ClassModel m = grid::train_with_recipe(f, t, recipe);
  mrf::ClassifierOptions o;
  o.grid = g;
  o.max_points = scans[out].points.size();
  mrf::use_model_sweeps(o, m);
  mrf::TerrainClassifier c(nullptr, m, o);
  return evaluate_labels(scans[out].truth, c.classify(scans[out].points).labels);
}

TEST(RecipeChoice, EachTrialIsTheLeaveOneScanOutScore) {
  std::vector<sim::SimulatedScan> scans = {small_scan("rural", 3101), small_scan("urban", 3102),
                                           small_scan("forest", 3103)};
  grid::GridSpec g;
  g.size_m = kSize;
  std::vector<io::PointCloud> clouds;
  std::vector<std::vector<uint8_t>> truths;
  for (const auto& s : scans) clouds.push_back(s.points), truths.push_back(s.truth);
  const auto candidates = grid::candidate_recipes();
  ASSERT_EQ(candidates.size(), 3u);  // level, terrain, relative
  const auto trials = try_recipes(candidates, clouds, truths, g);
  ASSERT_EQ(trials.size(), candidates.size());
  for (size_t r = 0; r < candidates.size(); ++r) {
    EXPECT_EQ(trials[r].recipe, candidates[r].name);
    std::array<std::array<uint64_t, 4>, 4> sum{};
    for (size_t out = 0; out < scans.size(); ++out) {
      const Evaluation e = held_out_by_hand(candidates[r].recipe, scans, out, g);
      for (size_t t = 0; t < 4; ++t)
        for (size_t p = 0; p < 4; ++p) sum[t][p] += e.confusion[t][p];
    }
    EXPECT_EQ(trials[r].held_out.confusion, sum) << candidates[r].name;
    const Evaluation pooled = evaluation_from_confusion(sum);
    EXPECT_EQ(trials[r].score(), 0.5 * (pooled.obstacle_recall + pooled.drivable_recall));
    EXPECT_GT(trials[r].score(), 0.5);  // a model learned from two other scenes beats chance
  }
  const size_t best = best_trial(trials);
  for (const auto& t : trials) EXPECT_GE(trials[best].score(), t.score());
}

TEST(RecipeChoice, BestTrialSkipsNanAndKeepsTheFirstOfEqualScores) {
  auto trial = [](const char* name, double obstacle, double drivable) {
    RecipeTrial t{name, {}};
    t.held_out.obstacle_recall = obstacle;
    t.held_out.drivable_recall = drivable;
    return t;
  };
  EXPECT_EQ(best_trial({trial("a", NAN, 0.9), trial("b", 0.5, 0.5)}), 1u);
  EXPECT_EQ(best_trial({trial("a", 0.8, 0.9), trial("b", 0.9, 0.8)}), 0u);
  EXPECT_EQ(best_trial({trial("a", 0.8, 0.9), trial("b", 0.95, 0.9)}), 1u);
}

TEST(RecipeChoice, BadInputThrows) {
  grid::GridSpec g;
  g.size_m = kSize;
  EXPECT_THROW(try_recipes(grid::candidate_recipes(), {}, {}, g), std::invalid_argument);
  io::PointCloud one(1, io::Point{1, 1, -1.7f, 0});
  EXPECT_THROW(try_recipes(grid::candidate_recipes(), {one}, {std::vector<uint8_t>(5, 0)}, g),
               std::invalid_argument);
}

}  // namespace
}  // namespace vkt::eval
