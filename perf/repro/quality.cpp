// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/quality.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "host/grid/cell_features.h"
#include "host/mrf/gibbs_math.h"
#include "perf/repro/report_writer.h"

namespace vkt::mrf {
namespace {

constexpr std::array<int, 5> kCountEdges = {1, 2, 4, 10, 30};  // buckets 1, 2-3, 4-9, 10-29, 30+

std::vector<QualityBucket> count_buckets() {
  return {{"1 point"}, {"2-3 points"}, {"4-9 points"}, {"10-29 points"}, {"30+ points"}};
}

size_t count_bucket(uint32_t count) {
  size_t b = 0;
  while (b + 1 < kCountEdges.size() && int(count) >= kCountEdges[b + 1]) ++b;
  return b;
}

std::vector<QualityBucket> height_buckets() {
  return {{"below 0.25 m (steep or a face)"},
          {"0.25-0.4 m"},
          {"0.4-0.7 m"},
          {"0.7-1.5 m"},
          {"1.5 m and more"}};
}

size_t height_bucket(float h) {
  return h < 0.25f ? 0 : h < 0.4f ? 1 : h < 0.7f ? 2 : h < 1.5f ? 3 : 4;
}

bool drivable(uint8_t l) { return l == kRoadLabel || l == kRoughLabel; }

std::vector<QualityBucket> visibility_buckets() {
  return {{"visible: a return on it >= 0.25 m above the ground"},
          {"returns on it only below 0.25 m"},
          {"no return on it (obstacle by area)"}};
}

size_t visibility_bucket(const sim::SimulatedScan& s, size_t i) {
  return s.visible_obstacle_returns[i] > 0 ? 0 : s.obstacle_returns[i] > 0 ? 1 : 2;
}

}  // namespace

void apply_component_offsets(grid::ClassModel& m,
                             const std::array<std::vector<float>, 3>& offsets) {
  for (int c = 0; c < 3; ++c)
    if (!offsets[size_t(c)].empty()) grid::apply_band_offsets(m, c, offsets[size_t(c)]);
}

std::vector<grid::ComponentSplit> mrf_model_splits() {
  std::vector<grid::ComponentSplit> s;
  for (const char* spec : {"road:count:4,30", "rough:count:4,30", "obstacle:count:4,30",
                           "obstacle:height_above_ground:1"})
    s.push_back(grid::parse_component_split(spec));
  return s;
}

std::array<std::vector<float>, 3> mrf_band_offsets() { return {{{}, {}, {-1.5f, 0.0f, 0.0f}}}; }

std::vector<std::string> mrf_model_features() {
  auto f = grid::default_model_features();
  for (const char* name : {"height_above_ground", "height_above_neighbours"})
    if (std::find(f.begin(), f.end(), name) == f.end()) f.push_back(name);
  return f;
}

sim::ScanSimOptions quality_scan_options(const std::string& scene, uint64_t seed,
                                         const grid::GridSpec& grid, float range_noise_m) {
  sim::ScanSimOptions o;
  o.scene = scene;
  o.seed = seed;
  o.grid = grid;
  o.range_noise_m = range_noise_m;
  return o;
}

grid::ClassModel train_on_simulated(const std::vector<std::string>& scenes,
                                    const std::vector<uint64_t>& seeds, const grid::GridSpec& grid,
                                    float range_noise_m,
                                    const std::vector<std::string>& feature_names,
                                    const std::vector<grid::ComponentSplit>& splits) {
  std::vector<grid::CellFeatures> features;
  std::vector<std::vector<uint8_t>> truths;
  for (const auto& scene : scenes) {
    for (uint64_t seed : seeds) {
      sim::SimulatedScan s =
          sim::simulate_scan(quality_scan_options(scene, seed, grid, range_noise_m));
      features.push_back(grid::compute_cell_features_cpu(s.points, grid));
      truths.push_back(std::move(s.truth));
    }
  }
  return grid::train_class_model(features, truths, feature_names, splits);
}

void accumulate_quality(SceneQuality& q, const sim::SimulatedScan& scan, const ScanResult& r,
                        const grid::GridSpec& spec) {
  const size_t cells = size_t(r.rows) * size_t(r.cols);
  if (scan.truth.size() != cells || r.labels.size() != cells || r.ml_labels.size() != cells) {
    throw std::invalid_argument(
        "quality: truth, labels and per-cell labels must all be rows x cols");
  }
  if (q.obstacle_by_source.empty()) {
    for (const auto& name : sim::truth_source_names()) q.obstacle_by_source.push_back({name});
    q.obstacle_by_count = count_buckets();
    q.obstacle_by_height = height_buckets();
    q.drivable_by_count = count_buckets();
    q.obstacle_by_visibility = visibility_buckets();
  }
  std::vector<uint32_t> counts(cells, 0);  // points per cell, binned as the feature pass bins
  for (const auto& p : scan.points) {
    int64_t c = grid::cell_index(spec, p.x, p.y);
    if (c >= 0) ++counts[size_t(c)];
  }
  for (size_t i = 0; i < cells; ++i) {
    uint8_t t = scan.truth[i];
    if (t == kObstacleLabel) {
      bool ml = r.ml_labels[i] == kObstacleLabel, mrf = r.labels[i] == kObstacleLabel;
      for (auto* b : {&q.obstacle_by_source[scan.truth_source[i]],
                      &q.obstacle_by_count[count_bucket(counts[i])],
                      &q.obstacle_by_height[height_bucket(scan.object_height[i])],
                      &q.obstacle_by_visibility[visibility_bucket(scan, i)]}) {
        ++b->cells;
        b->ml_right += ml;
        b->mrf_right += mrf;
      }
    } else if (drivable(t)) {
      QualityBucket& b = q.drivable_by_count[count_bucket(counts[i])];
      ++b.cells;
      b.ml_right += drivable(r.ml_labels[i]);
      b.mrf_right += drivable(r.labels[i]);
    }
  }
  // Isolated obstacles: a truth obstacle cell none of whose 8 neighbours is a truth obstacle (a
  // pole, a thin trunk) that the per-cell classifier labels obstacle; kept if the sweeps do too.
  for (int y = 1; y + 1 < r.rows; ++y) {
    for (int x = 1; x + 1 < r.cols; ++x) {
      size_t i = size_t(y) * r.cols + x;
      if (scan.truth[i] != kObstacleLabel || r.ml_labels[i] != kObstacleLabel) continue;
      bool alone = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if ((dx || dy) && scan.truth[i + dy * r.cols + dx] == kObstacleLabel) alone = false;
      if (!alone) continue;
      ++q.isolated;
      q.isolated_kept += r.labels[i] == kObstacleLabel;
    }
  }
  q.truth.insert(q.truth.end(), scan.truth.begin(), scan.truth.end());
  q.mrf_labels.insert(q.mrf_labels.end(), r.labels.begin(), r.labels.end());
  q.ml_labels.insert(q.ml_labels.end(), r.ml_labels.begin(), r.ml_labels.end());
}

double SceneQuality::visible_obstacle_recall(bool mrf_labels) const {
  if (obstacle_by_visibility.empty() || obstacle_by_visibility[0].cells == 0) return 1.0;
  const QualityBucket& b = obstacle_by_visibility[0];
  return double(mrf_labels ? b.mrf_right : b.ml_right) / double(b.cells);
}

void SceneQuality::finish() {
  mrf = eval::evaluate_labels(truth, mrf_labels);
  ml = eval::evaluate_labels(truth, ml_labels);
}

std::vector<SceneQuality> run_quality(const QualityOptions& o, Context* ctx,
                                      const grid::ClassModel* model) {
  ClassifierOptions co = o.classifier;
  co.keep_ml_labels = true;
  co.max_points = std::max<size_t>(co.max_points, 200000);
  grid::ClassModel shared;
  if (!model && !o.model_per_scene)
    shared =
        train_on_simulated(o.scenes, o.train_seeds, co.grid, o.range_noise_m, o.features, o.splits);
  if (!model && !o.model_per_scene) {
    apply_component_offsets(shared, o.component_offsets);
    if (o.drivable_prior) grid::apply_drivable_prior(shared);
  }
  grid::ClassModel given;
  if (model && o.class_offset) {
    given = *model;
    given.version = grid::kClassModelVersion;
    model = &given;
  }
  std::vector<SceneQuality> out;
  for (const auto& scene : o.scenes) {
    grid::ClassModel own;
    const grid::ClassModel* m = model ? model : (o.model_per_scene ? nullptr : &shared);
    if (!m) {
      own = train_on_simulated({scene}, o.train_seeds, co.grid, o.range_noise_m, o.features,
                               o.splits);
      apply_component_offsets(own, o.component_offsets);
      if (o.drivable_prior) grid::apply_drivable_prior(own);
      m = &own;
    }
    grid::ClassModel with_offset;
    if (o.class_offset) {
      with_offset = *m;
      with_offset.version = grid::kClassModelVersion;
      with_offset.class_offset = *o.class_offset;
      m = &with_offset;
    }
    TerrainClassifier classifier(ctx, *m, co);
    SceneQuality q;
    q.scene = scene;
    for (uint64_t seed : o.seeds) {
      sim::SimulatedScan s =
          sim::simulate_scan(quality_scan_options(scene, seed, co.grid, o.range_noise_m));
      accumulate_quality(q, s, classifier.classify(s.points), co.grid);
    }
    q.finish();
    out.push_back(std::move(q));
  }
  return out;
}

std::string quality_markdown(const std::vector<SceneQuality>& rows, bool breakdown) {
  using experiments::format;
  auto pct = [](double fraction, const char* f = "%.1f %%") { return format(f, 100 * fraction); };
  experiments::MarkdownTable t({"scene", "cells", "drivable recall MRF", "drivable recall ML",
                                "obstacle recall MRF", "obstacle recall ML",
                                "visible obstacle recall MRF", "ML", "accuracy MRF", "accuracy ML",
                                "isolated obstacles kept"});
  for (const auto& q : rows) {
    t.row({q.scene, format("%llu", (unsigned long long)q.mrf.cells), pct(q.mrf.drivable_recall),
           pct(q.ml.drivable_recall), pct(q.mrf.obstacle_recall), pct(q.ml.obstacle_recall),
           pct(q.visible_obstacle_recall(true)), pct(q.visible_obstacle_recall(false)),
           pct(q.mrf.accuracy, "%.2f %%"), pct(q.ml.accuracy, "%.2f %%"),
           format("%llu / %llu (%.1f %%)", (unsigned long long)q.isolated_kept,
                  (unsigned long long)q.isolated, 100 * q.isolated_kept_fraction())});
  }
  std::string s = t.str();
  if (!breakdown) return s;
  auto table = [&](const char* title, const SceneQuality& q, const std::vector<QualityBucket>& bs) {
    experiments::MarkdownTable b({"bucket", "cells", "MRF", "ML"});
    for (const auto& k : bs) {
      if (!k.cells) continue;
      b.row({k.name, format("%llu", (unsigned long long)k.cells),
             format("%.1f %%", 100.0 * double(k.mrf_right) / double(k.cells)),
             format("%.1f %%", 100.0 * double(k.ml_right) / double(k.cells))});
    }
    s += "\n" + q.scene + ", " + title + " (cells; fraction right: MRF, per-cell ML)\n\n" + b.str();
  };
  for (const auto& q : rows) {
    table("truth obstacles by visibility", q, q.obstacle_by_visibility);
    table("truth obstacles by source", q, q.obstacle_by_source);
    table("truth obstacles by point count", q, q.obstacle_by_count);
    table("truth obstacles by object height", q, q.obstacle_by_height);
    table("truth drivable by point count", q, q.drivable_by_count);
  }
  return s;
}

nlohmann::json quality_json(const std::vector<SceneQuality>& rows) {
  auto buckets = [](const std::vector<QualityBucket>& bs) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& b : bs)
      j.push_back({{"bucket", b.name},
                   {"cells", b.cells},
                   {"mrf_right", b.mrf_right},
                   {"ml_right", b.ml_right}});
    return j;
  };
  nlohmann::json j = nlohmann::json::array();
  for (const auto& q : rows) {
    j.push_back({{"scene", q.scene},
                 {"mrf", q.mrf.to_json()},
                 {"per_cell_ml", q.ml.to_json()},
                 {"isolated_obstacles", q.isolated},
                 {"isolated_obstacles_kept", q.isolated_kept},
                 {"visible_obstacle_recall", q.visible_obstacle_recall(true)},
                 {"visible_obstacle_recall_ml", q.visible_obstacle_recall(false)},
                 {"obstacle_by_visibility", buckets(q.obstacle_by_visibility)},
                 {"obstacle_by_source", buckets(q.obstacle_by_source)},
                 {"obstacle_by_count", buckets(q.obstacle_by_count)},
                 {"obstacle_by_height", buckets(q.obstacle_by_height)},
                 {"drivable_by_count", buckets(q.drivable_by_count)}});
  }
  return j;
}

}  // namespace vkt::mrf
