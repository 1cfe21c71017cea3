#include "host/grid/train_recipe.h"

#include "host/grid/label_truth.h"

namespace vkt::grid {

TrainRecipe builtin_recipe() {
  TrainRecipe r;
  r.features = default_model_features();
  r.features.push_back("height_above_neighbours");
  for (const char* spec : {"road:count:4,30", "rough:count:4,30", "obstacle:count:4,30",
                           "obstacle:height_above_ground:1"})
    r.splits.push_back(parse_component_split(spec));
  r.band_offsets[kObstacle] = {-1.5f, 0.0f, 0.0f};
  r.drivable_prior = true;
  // Obstacle points count up to 2.0 m above the road (the truth rule, label_truth.h), i.e.
  // z <= 0.27 m for KITTI's sensor 1.73 m up: points above are left out (ClassModel::max_z).
  r.max_z = TruthRule{}.obstacle_max_z();
  // Starting cold from the per-cell ML labels: the dev scans' labels and scores were those of
  // the 100-sweep default with 10-12 sweeps (host/mrf/README.md "Schedule").
  r.sweeps = {true, 1.0f, 0.85f, 0.05f, 0.001};
  return r;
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
  ClassModel m = train_class_model(features, truths, recipe.features, recipe.splits);
  for (int c = 0; c < 3; ++c)
    if (!recipe.band_offsets[size_t(c)].empty())
      apply_band_offsets(m, c, recipe.band_offsets[size_t(c)]);
  if (recipe.drivable_prior) apply_drivable_prior(m);
  if (std::isfinite(recipe.max_z) || recipe.sweeps.set) m.version = kClassModelVersion;
  m.max_z = recipe.max_z;
  m.sweeps = recipe.sweeps;
  return m;
}

}  // namespace vkt::grid
