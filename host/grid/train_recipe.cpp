// SPDX-License-Identifier: Apache-2.0
#include "host/grid/train_recipe.h"

namespace vkt::grid {

namespace {

// The highest obstacle the truth counts above the road: the default of host/eval/label_truth.h's
// TruthRule, repeated here because the onboard libraries do not use the evaluation area.
constexpr float kObstacleMaxHeight = 2.0f;

// What both recipes share: one Gaussian per point-count band 1-3, 4-29, 30+ for every class, the
// obstacle mixture split at height_above_ground 1 m, the obstacle offset -1.5 in the sparse band
// and the road/rough prior (host/mrf/README.md "Class model").
TrainRecipe banded_recipe(std::vector<std::string> features) {
  TrainRecipe r;
  r.features = std::move(features);
  for (const char* spec : {"road:count:4,30", "rough:count:4,30", "obstacle:count:4,30",
                           "obstacle:height_above_ground:1"})
    r.splits.push_back(parse_component_split(spec));
  r.band_offsets[kObstacle] = {-1.5f, 0.0f, 0.0f};
  r.drivable_prior = true;
  return r;
}

}  // namespace

TrainRecipe level_road_recipe() {
  // max_step is left out: it is symmetric, so the ground cell at the foot of a wall or a car
  // has the wall's step (median 0.88 m in the dev scans' false obstacle cells);
  // height_above_neighbours is its one-sided form. mean_height, the height in the sensor
  // frame, is the height above the road for a level sensor: it finds the flat tops of hedges,
  // walls and bonnets that every relative feature sees as ground.
  TrainRecipe r = banded_recipe({"height_std", "height_range", "height_disturbance",
                                 "height_above_ground", "height_above_neighbours", "mean_height"});
  // Road and rough get a mixture too, split at height_above_ground 0.15 m: ground level with
  // the lowest ground of its 3.5 m window (open road, open terrain), or above a step (sidewalks
  // and verges beside a curb). One Gaussian over both was so wide that low obstacle cells (0.3-
  // 0.4 m above the window's lowest cell) fitted it: cross-validated obstacle recall 0.926 /
  // 0.884 -> 0.953 / 0.933, ground F1 0.932 / 0.931 -> 0.936 / 0.940 (host/grid/README.md).
  for (const char* spec : {"road:height_above_ground:0.15", "rough:height_above_ground:0.15"})
    r.splits.push_back(parse_component_split(spec));
  // Obstacle points count up to 2.0 m above the road (the truth rule's): points above are left
  // out (ClassModel::max_z), in the ground frame every recipe trains in (the scan levelled to the
  // ground plane found per scan: host/sensors scan_frame.h), so for any sensor height.
  r.max_z = kObstacleMaxHeight;
  // Starting cold from the per-cell ML labels: the dev scans' labels and scores were those of
  // the 100-sweep default with 10-12 sweeps (host/mrf/README.md "Schedule").
  r.sweeps = {true, 1.0f, 0.85f, 0.05f, 0.001};
  return r;
}

TrainRecipe terrain_recipe() {
  // How the simulator's built-in model was made: heights relative to the cells around, every
  // point kept, the MRF's default schedule; sensor height and hills do not enter.
  std::vector<std::string> f = default_model_features();
  f.push_back("height_above_neighbours");
  return banded_recipe(std::move(f));
}

TrainRecipe relative_recipe() {
  // Heights relative to the local ground only (no sensor-frame height and no max_z, so hills
  // above the sensor's level stay ground), the overhead cut 2 m above each cell's lowest point
  // (the truth rule's 2 m), the remission of the cell and of its 3 x 3 block, and the range.
  // Measured by leaving one sequence out over the 24 labelled SemanticKITTI scans
  // (perf/results/real-terrain.md; host/grid/README.md "Recipes" gives every step).
  TrainRecipe r;
  r.features = {"height_std",
                "height_range",
                "height_disturbance",
                "height_above_ground",
                "height_above_neighbours",
                "height_above_local_ground",
                "height_above_sloped_ground",
                "remission_mean",
                "remission_neighbourhood",
                "range"};
  // Every class: one Gaussian per point-count band. Road and rough: a mixture over the product
  // of level / above a step (height_above_ground 0.15 m, as the level recipe) and four range
  // bands: remission falls with the incidence angle (asphalt beyond 30 m returns almost none,
  // grass keeps some), so one Gaussian over all ranges called far grass road. Obstacle: low /
  // tall (height_above_ground 1 m) times near / far (25 m).
  for (const char* spec :
       {"road:count:4,30", "rough:count:4,30", "obstacle:count:4,30",
        "road:height_above_ground:0.15", "rough:height_above_ground:0.15", "road:range:15,25,35",
        "rough:range:15,25,35", "obstacle:height_above_ground:1", "obstacle:range:25"})
    r.splits.push_back(parse_component_split(spec));
  // A mild cost for a missed obstacle in every band (the level recipe's -1.5 in the sparse
  // band made far ground cells with 1-3 returns obstacles: obstacle precision 0.72 -> 0.83).
  r.band_offsets[kObstacle] = {-0.5f, -0.5f, -0.5f};
  r.drivable_prior = true;
  r.height_cap_m = kObstacleMaxHeight;  // the truth rule's 2 m
  r.sweeps = {true, 1.0f, 0.85f, 0.05f, 0.001};
  // A cell whose obstacle energy is 8 below both drivable ones stays obstacle through the
  // sweeps (seed 000's single obstacle cells; host/grid/README.md "Recipes" has the effect).
  r.obstacle_lock = 8.0f;
  return r;
}

TrainRecipe builtin_recipe() { return relative_recipe(); }

std::vector<NamedRecipe> candidate_recipes() {
  return {{"level", level_road_recipe()},
          {"terrain", terrain_recipe()},
          {"relative", relative_recipe()}};
}

TrainRecipe plain_recipe() {
  TrainRecipe r;
  r.features = default_model_features();
  r.drivable_prior = false;
  return r;
}

ClassModel train_with_recipe(const std::vector<CellFeatures>& features,
                             const std::vector<std::vector<uint8_t>>& truths,
                             const TrainRecipe& recipe) {
  ClassModel m = train_class_model(features, truths, recipe.features, recipe.splits, recipe.robust);
  for (int c = 0; c < 3; ++c)
    if (!recipe.band_offsets[size_t(c)].empty())
      apply_band_offsets(m, c, recipe.band_offsets[size_t(c)]);
  if (recipe.drivable_prior) apply_drivable_prior(m);
  if (std::isfinite(recipe.max_z) || std::isfinite(recipe.height_cap_m) || recipe.sweeps.set ||
      std::isfinite(recipe.obstacle_lock))
    m.version = kClassModelVersion;
  if (recipe.ground_frame) m.version = kClassModelVersion;
  m.ground_frame = recipe.ground_frame;
  m.max_z = recipe.max_z;
  m.height_cap_m = recipe.height_cap_m;
  m.sweeps = recipe.sweeps;
  m.obstacle_lock = recipe.obstacle_lock;
  return m;
}

}  // namespace vkt::grid
