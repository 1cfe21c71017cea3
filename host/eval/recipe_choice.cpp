// SPDX-License-Identifier: Apache-2.0
#include "host/eval/recipe_choice.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "host/grid/cell_feature_table.h"
#include "host/grid/cell_features.h"
#include "host/grid/point_filter.h"
#include "host/mrf/terrain_classifier.h"

namespace vkt::eval {
namespace {

Evaluation pooled(const std::vector<Evaluation>& folds) {
  std::array<std::array<uint64_t, 4>, 4> confusion{};
  uint64_t ignored = 0;
  for (const auto& f : folds) {
    for (size_t t = 0; t < 4; ++t)
      for (size_t p = 0; p < 4; ++p) confusion[t][p] += f.confusion[t][p];
    ignored += f.ignored_cells;
  }
  return evaluation_from_confusion(confusion, ignored);
}

bool needs_remission(const grid::TrainRecipe& r) {
  for (const auto& name : r.features) {
    const grid::CellFeatureInfo* f = grid::find_cell_feature(name);
    if (f && f->needs_remission) return true;
  }
  return false;
}

}  // namespace

std::vector<RecipeTrial> try_recipes(const std::vector<grid::NamedRecipe>& candidates_in,
                                     const std::vector<io::PointCloud>& clouds,
                                     const std::vector<std::vector<uint8_t>>& truths,
                                     const grid::GridSpec& grid, const sensors::SensorSetup& sensor,
                                     bool ground_frame) {
  if (clouds.empty() || clouds.size() != truths.size())
    throw std::invalid_argument("try_recipes: needs one truth for each of one or more scans");
  const size_t cells = size_t(grid.cells_per_side()) * size_t(grid.cells_per_side());
  for (const auto& t : truths)
    if (t.size() != cells)
      throw std::invalid_argument("try_recipes: a truth is not the grid's size");
  // Each scan in the ground frame the recipes train in, as the classifier will see it (or as
  // read, with heights in the sensor frame).
  std::vector<sensors::FramedScan> framed;
  double heights = 0;
  for (const auto& cloud : clouds) {
    framed.push_back(sensors::frame_scan(cloud, {}, sensor, grid));
    heights += framed.back().frame.height_m;
    if (!ground_frame) framed.back().points = cloud;
  }
  // In the sensor frame a point filter above the ground (the level recipe's 2 m) sits at the
  // scans' mean sensor height found.
  std::vector<grid::NamedRecipe> recipes = candidates_in;
  if (!ground_frame)
    for (auto& c : recipes)
      if (std::isfinite(c.recipe.max_z)) c.recipe.max_z -= float(heights / double(clouds.size()));
  const std::vector<grid::NamedRecipe>& candidates = recipes;
  // Features depend on the point filters only: computed once per scan and (max_z, cap).
  using Filters = std::pair<float, float>;
  std::map<Filters, std::vector<grid::CellFeatures>> features;
  for (const auto& c : candidates) {
    auto& f = features[{c.recipe.max_z, c.recipe.height_cap_m}];
    if (!f.empty()) continue;
    io::PointCloud kept;
    grid::GridSpec g = grid;
    g.height_cap_m = c.recipe.height_cap_m;
    for (const auto& s : framed) {
      grid::keep_points_below(s.points, c.recipe.max_z, kept);
      f.push_back(grid::compute_cell_features_cpu(kept, g, s.count_scale));
    }
  }
  bool any_remission = false;
  for (const auto& cloud : clouds) any_remission = any_remission || grid::has_remission(cloud);
  std::vector<RecipeTrial> trials;
  for (const auto& c : candidates) {
    if (!any_remission && needs_remission(c.recipe)) {
      trials.push_back({c.name, {}, "its features need remission, which none of the scans has"});
      continue;
    }
    const auto& f = features[{c.recipe.max_z, c.recipe.height_cap_m}];
    std::vector<Evaluation> folds;
    for (size_t out = 0; out < clouds.size(); ++out) {
      std::vector<grid::CellFeatures> train_f;
      std::vector<std::vector<uint8_t>> train_t;
      for (size_t k = 0; k < clouds.size(); ++k) {
        if (k == out && clouds.size() > 1) continue;
        train_f.push_back(f[k]);
        train_t.push_back(truths[k]);
      }
      grid::TrainRecipe recipe = c.recipe;
      recipe.ground_frame = ground_frame;
      grid::ClassModel m = grid::train_with_recipe(train_f, train_t, recipe);
      mrf::ClassifierOptions o;
      o.grid = grid;
      o.max_points = std::max<size_t>(clouds[out].size(), 1);
      o.sensor = sensor;
      mrf::use_model_sweeps(o, m);
      mrf::TerrainClassifier classifier(nullptr, m, o);
      folds.push_back(evaluate_labels(truths[out], classifier.classify(clouds[out]).labels));
    }
    trials.push_back({c.name, pooled(folds), {}});
  }
  return trials;
}

size_t best_trial(const std::vector<RecipeTrial>& trials) {
  size_t best = 0;
  for (size_t k = 1; k < trials.size(); ++k)
    if (trials[k].score() > trials[best].score() || std::isnan(trials[best].score())) best = k;
  return best;
}

}  // namespace vkt::eval
