// SPDX-License-Identifier: Apache-2.0
// Which training recipe fits the user's scans (`vkterrain train` with no recipe options):
// every candidate (grid::candidate_recipes(): level, terrain) is trained on all scans but one
// and scored on the one left out, for each scan in turn, on the CPU reference; the recipe with
// the larger mean of pooled obstacle and drivable recall wins (the two recalls 000 reports).
// With one scan there is nothing to leave out: it is scored in-sample, and the caller says so.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "host/eval/evaluate.h"
#include "host/grid/grid_spec.h"
#include "host/grid/train_recipe.h"
#include "host/io/point_cloud.h"
#include "host/sensors/scan_frame.h"

namespace vkt::eval {

struct RecipeTrial {
  std::string recipe;
  Evaluation held_out;  // pooled over the scans left out (confusion summed, recalls from it)
  // Why the candidate was not tried (empty: it was): a recipe with remission features on scans
  // none of which has remission (grid::has_remission).
  std::string skipped;
  double score() const {
    return skipped.empty() ? 0.5 * (held_out.obstacle_recall + held_out.drivable_recall) : NAN;
  }
};

// One trial per candidate, in the candidates' order. Truths are rows x cols of `grid`
// (255 = ignored). Throws std::invalid_argument for no scans or mismatched sizes, and what
// grid::train_with_recipe throws (e.g. a class without training cells).
std::vector<RecipeTrial> try_recipes(const std::vector<grid::NamedRecipe>& candidates,
                                     const std::vector<io::PointCloud>& clouds,
                                     const std::vector<std::vector<uint8_t>>& truths,
                                     const grid::GridSpec& grid,
                                     const sensors::SensorSetup& sensor = {},
                                     bool ground_frame = true);

// The index of the best trial (the first of equal scores; a NaN score never wins).
size_t best_trial(const std::vector<RecipeTrial>& trials);

}  // namespace vkt::eval
