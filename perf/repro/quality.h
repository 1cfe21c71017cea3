// SPDX-License-Identifier: Apache-2.0
// Quality of pipeline A on simulated scans (issue 4 "Quality"; tests/mrf, `vkterrain bench
// quality`).
//
// For each scene and seed: simulate a scan (host/sim), classify it with a TerrainClassifier (MRF)
// and keep the per-cell maximum-likelihood labels (the initial labels, no MRF) for comparison;
// the class model is trained on OTHER seeds (train_seeds) of the same scene (or of all scenes).
// Reported per scene (all seeds pooled): the Evaluation of both, isolated obstacles (a truth
// obstacle cell with no truth-obstacle 8-neighbour, e.g. a pole, that per-cell ML labels
// obstacle; interior cells) and how many of them the sweeps keep,
// and the truth-obstacle and truth-drivable cells broken down by the simulator's truth source
// (rock, bush, wall, tree, post, car, steep), by the cell's point count and (obstacles) by the
// height of the tallest surface in the cell above the ground under it, with the fraction
// each labelling gets right.
// Visible obstacles: truth obstacle cells with at least one return on the object at least the
// clearance (0.25 m) above the ground under it (SimulatedScan::visible_obstacle_returns);
// cells whose obstacle returns all lie lower (a grazing ray meeting a rock's foot, a steep
// slope) or that are obstacle by area with no return on the object look like the ground
// around them to any classifier. Recall is reported on all truth obstacles and on the
// visible ones (obstacle_by_visibility, visible_obstacle_recall()); the truth is unchanged.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/eval/evaluate.h"
#include "host/grid/class_model.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "runtime/vkt.h"

namespace vkt::mrf {

// The features pipeline A's models use: the grid's default model features plus
// height_above_ground (what makes sparse returns on rocks, bushes and car roofs stand out) and
// height_above_neighbours.
std::vector<std::string> mrf_model_features();
// The model structure chosen on validation seeds 2001-2003 (host/mrf/README.md "Class model"):
// every class in point-count bands 1-3, 4-29, 30+ points; the obstacle class of each band a
// mixture split at height_above_ground 1 m; obstacle offset -1.5 in the 1-3 point band.
std::vector<grid::ComponentSplit> mrf_model_splits();
std::array<std::vector<float>, 3> mrf_band_offsets();

struct QualityOptions {
  std::vector<std::string> scenes = {"urban", "rural", "forest"};
  std::vector<uint64_t> seeds = {1, 2, 3};
  std::vector<uint64_t> train_seeds = {1001, 1002};
  bool model_per_scene = true;  // else one model trained on train_seeds of every scene
  std::vector<std::string> features = mrf_model_features();  // of the trained models
  float range_noise_m = 0.02f;
  // When set: the class offsets (ClassModel::class_offset) of every model used, trained or given.
  std::optional<std::array<float, 3>> class_offset;
  // Trained models get the road/rough prior (grid::apply_drivable_prior: MAP between the two
  // drivable classes from their training frequencies; host/mrf/README.md "Road/rough prior").
  bool drivable_prior = true;
  std::vector<grid::ComponentSplit> splits =
      mrf_model_splits();  // components of the trained models
  // Per class (road, rough, obstacle): one offset per point-count band of its components
  // (ClassModel::Component::offset) for the trained models; empty: 0.
  std::array<std::vector<float>, 3> component_offsets = mrf_band_offsets();
  ClassifierOptions classifier;  // grid, MRF options (keep_ml_labels is forced on)
};

struct QualityBucket {
  std::string name;
  uint64_t cells = 0, ml_right = 0, mrf_right = 0;
};

struct SceneQuality {
  std::string scene;
  eval::Evaluation mrf, ml;
  uint64_t isolated = 0, isolated_kept = 0;
  std::vector<QualityBucket> obstacle_by_source, obstacle_by_count, obstacle_by_height,
      drivable_by_count;
  std::vector<QualityBucket>
      obstacle_by_visibility;  // [0]: visible, [1]: hit only below 0.25 m, [2]: no return on it
  double visible_obstacle_recall(bool mrf_labels = true) const;
  double isolated_kept_fraction() const {
    return isolated ? double(isolated_kept) / double(isolated) : 1.0;
  }
  std::vector<uint8_t> truth, mrf_labels, ml_labels;  // pooled over the scans (accumulate_quality)
  void finish();                                      // mrf, ml from the pooled labels
};

// Sets the offsets of the model's components of each class per count band (throws when the numbers
// differ).
void apply_component_offsets(grid::ClassModel& m, const std::array<std::vector<float>, 3>& offsets);

// Simulation options of one quality scan (the grid of `classifier`).
sim::ScanSimOptions quality_scan_options(const std::string& scene, uint64_t seed,
                                         const grid::GridSpec& grid, float range_noise_m);

// Trains a model (default features) on the CPU features of the given scenes x seeds.
grid::ClassModel train_on_simulated(const std::vector<std::string>& scenes,
                                    const std::vector<uint64_t>& seeds, const grid::GridSpec& grid,
                                    float range_noise_m = 0.02f,
                                    const std::vector<std::string>& features = mrf_model_features(),
                                    const std::vector<grid::ComponentSplit>& splits = {});

// Adds one classified scan to q (labels and ml_labels of r, rows x cols like scan.truth);
// call q.finish() after the last one.
void accumulate_quality(SceneQuality& q, const sim::SimulatedScan& scan, const ScanResult& r,
                        const grid::GridSpec& grid);

// ctx == nullptr: the CPU path. model == nullptr: train per QualityOptions.
std::vector<SceneQuality> run_quality(const QualityOptions& o, Context* ctx,
                                      const grid::ClassModel* model = nullptr);

std::string quality_markdown(const std::vector<SceneQuality>& rows, bool breakdown);
nlohmann::json quality_json(const std::vector<SceneQuality>& rows);

}  // namespace vkt::mrf
