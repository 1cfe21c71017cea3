// SPDX-License-Identifier: Apache-2.0
// The recipes class models are trained with. `vkterrain train` with no options tries the
// candidates by leave-one-scan-out on the user's own scans and keeps the better one
// (host/eval/recipe_choice.h), so a user retraining on their own data gets the good recipe
// without knowing its flags:
// - "relative" (builtin_recipe(), both built-in models'): heights relative to the local ground
//   (window minimum, low cells and the sloped ground of opposite cells), remission of the cell
//   and of its 3 x 3 block, range; road and rough mixtures over level / above a step times
//   four range bands, obstacle low / tall times near / far; the height cap 2 m above each
//   cell's lowest point, an obstacle offset -0.5, the obstacle lock 8 and a short schedule;
// - "level": for a level sensor over streets; the relative features without max_step, plus
//   mean_height, road and rough mixtures split at height_above_ground 0.15 m, the point filter
//   max_z = 0.27 m (the truth rule v1's) and the short schedule (t0 1, rate 0.85, early stop
//   below 0.1 % changed cells);
// - "terrain": the five default features + height_above_neighbours, every point kept, the MRF's
//   default schedule.
// All give every class one Gaussian per point-count band 1-3, 4-29, 30+, split the obstacle
// class into a mixture at height_above_ground 1 m and add the road/rough prior
// (apply_drivable_prior). host/mrf/README.md "Class model" and host/grid/README.md "Recipes"
// say why each part is there.
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "host/grid/class_model.h"

namespace vkt::grid {

struct TrainRecipe {
  std::vector<std::string> features;
  std::vector<ComponentSplit> splits;
  std::array<std::vector<float>, 3> band_offsets;  // per class, per point-count band
  bool drivable_prior = true;
  float max_z = INFINITY;  // the model's point filter (ClassModel::max_z); the caller filters
  float height_cap_m = INFINITY;   // the features' overhead cut (GridSpec::height_cap_m)
  bool robust = false;             // median / MAD Gaussians (train_class_model)
  ClassModel::Sweeps sweeps;       // the model's annealing schedule (unset: the MRF's defaults)
  float obstacle_lock = INFINITY;  // the model's obstacle lock margin (ClassModel::obstacle_lock)
  // The features come from scans levelled to their ground plane (ClassModel::ground_frame; the
  // caller levels them: host/sensors scan_frame.h level_to_ground).
  bool ground_frame = true;
};

TrainRecipe level_road_recipe();
TrainRecipe terrain_recipe();
TrainRecipe relative_recipe();
TrainRecipe builtin_recipe();  // relative_recipe(): both built-in models'

struct NamedRecipe {
  std::string name;
  TrainRecipe recipe;
};
std::vector<NamedRecipe> candidate_recipes();  // level, terrain, relative
// 000 Eq. 4 as is: default_model_features(), one Gaussian per class, no offsets, no prior.
TrainRecipe plain_recipe();

// train_class_model with the recipe's features and splits, then its offsets and prior.
// Throws std::invalid_argument as train_class_model does, or when the offsets do not fit.
ClassModel train_with_recipe(const std::vector<CellFeatures>& features,
                             const std::vector<std::vector<uint8_t>>& truths,
                             const TrainRecipe& recipe);

}  // namespace vkt::grid
