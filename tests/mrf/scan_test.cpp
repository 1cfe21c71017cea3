// SPDX-License-Identifier: Apache-2.0
// Simulated scans (host/sim): CPU == lavapipe on real feature fields, the onboard classifier
// on both backends, and the quality targets of issue 4 with models trained on other seeds.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "host/eval/evaluate.h"
#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/mrf/gibbs_math.h"
#include "perf/repro/quality.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

sim::SimulatedScan scan(const std::string& scene, uint64_t seed, float size_m = 60.0f,
                        float noise = 0.02f) {
  sim::ScanSimOptions o;
  o.scene = scene;
  o.seed = seed;
  o.grid.size_m = size_m;
  o.range_noise_m = noise;
  return sim::simulate_scan(o);
}

// A model trained on other seeds (1001, 1002) of `scene`, or of every scene when empty
// (cached: training is the slow part).
const grid::ClassModel& trained_model(const std::string& only_scene = "", float size_m = 60.0f) {
  static std::map<std::string, grid::ClassModel> cache;
  auto it = cache.find(only_scene);
  if (it != cache.end()) return it->second;
  std::vector<grid::CellFeatures> features;
  std::vector<std::vector<uint8_t>> truths;
  for (const std::string scene : {"urban", "rural", "forest"}) {
    if (!only_scene.empty() && scene != only_scene) continue;
    for (uint64_t seed : {1001, 1002}) {
      auto s = scan(scene, seed, size_m);
      grid::GridSpec g;
      g.size_m = size_m;
      features.push_back(grid::compute_cell_features_cpu(s.points, g));
      truths.push_back(s.truth);
    }
  }
  // The delivered model structure (count bands, obstacle mixture, sparse-band offset).
  grid::ClassModel m =
      grid::train_class_model(features, truths, mrf_model_features(), mrf_model_splits());
  apply_component_offsets(m, mrf_band_offsets());
  return cache[only_scene] = m;
}

ClassifierOptions classifier_options(float size_m, bool keep_ml = true) {
  ClassifierOptions o;
  o.grid.size_m = size_m;
  o.max_points = 200000;
  o.keep_ml_labels = keep_ml;
  return o;
}

class ScanTest : public vkt::test::VulkanTest {};

// Same features in (the CPU's), identical energies and labels out, 8 and 4 neighbourhoods.
TEST_F(ScanTest, LavapipeMatchesCpuOnSimulatedScans) {
  const auto& model = trained_model();
  EnergyModel em = energy_model_from(model);
  for (const std::string scene : {"rural", "urban"}) {
    auto s = scan(scene, 7);
    grid::GridSpec g;
    g.size_m = 60.0f;
    auto f = grid::compute_cell_features_cpu(s.points, g);
    FeatureGrid fg{f.rows, f.cols, f.features, f.values};
    EnergyField cpu = feature_energy_cpu(fg, em), gpu = feature_energy_vulkan(ctx(), fg, em);
    ASSERT_EQ(cpu.ef, gpu.ef);
    ASSERT_EQ(cpu.initial, gpu.initial);
    for (auto n : {Neighbourhood::Eight, Neighbourhood::Four}) {
      MrfOptions o;
      o.neighbourhood = n;
      o.seed = 42;
      auto a = cpu.initial, b = cpu.initial;
      gibbs_cpu(cpu, a, o);
      gibbs_vulkan(ctx(), cpu, b, o);
      ASSERT_EQ(a, b) << scene;
      EXPECT_NE(a, cpu.initial);
    }
  }
}

// Whole path on both backends: the GPU's cell features may differ in the last bits (float
// sums in another order), so the labels must agree on 99.5 % of the cells.
TEST_F(ScanTest, ClassifierAgreesAcrossBackendsAndReusesItsStorage) {
  const auto& model = trained_model();
  auto o = classifier_options(60.0f);
  TerrainClassifier gpu(&ctx(), model, o), cpu(nullptr, model, o);
  for (uint64_t seed : {11, 12}) {
    auto s = scan("forest", seed);
    const ScanResult& rg = gpu.classify(s.points);
    const uint8_t* storage = rg.labels.data();
    const ScanResult& rc = cpu.classify(s.points);
    ASSERT_EQ(rg.labels.size(), s.truth.size());
    size_t same = 0;
    for (size_t i = 0; i < rg.labels.size(); ++i) same += rg.labels[i] == rc.labels[i];
    EXPECT_GE(double(same) / double(rg.labels.size()), 0.995);
    EXPECT_EQ(rg.sweeps.sweeps, 100);
    EXPECT_EQ(rg.cells[0] + rg.cells[1] + rg.cells[2] + rg.cells[3], rg.labels.size());
    EXPECT_GT(rg.timings.sweeps_ms, 0.0);
    EXPECT_EQ(gpu.classify(s.points).labels.data(), storage) << "label storage must be reused";
  }
  std::vector<io::Point> too_many(o.max_points + 1, io::Point{1, 1, 0, 0});
  EXPECT_THROW(gpu.classify(too_many), std::invalid_argument);
}

// The CPU path with a pool of threads: the labels, ML labels and sweeps of the single-threaded
// path on simulated scans, a warm pool reused over scans; a bad thread count is refused.
TEST_F(ScanTest, CpuThreadsGiveTheSingleThreadedLabels) {
  const auto& model = trained_model();
  auto o = classifier_options(60.0f);
  o.keep_ml_labels = true;
  o.cpu_threads = 1;
  auto threaded = o;
  threaded.cpu_threads = 3;
  TerrainClassifier one(nullptr, model, o), three(nullptr, model, threaded);
  for (uint64_t seed : {21, 22}) {
    auto s = scan("rural", seed);
    const ScanResult& a = one.classify(s.points);
    const std::vector<uint8_t> labels(a.labels.begin(), a.labels.end()),
        ml(a.ml_labels.begin(), a.ml_labels.end());
    const int sweeps = a.sweeps.sweeps;
    const ScanResult& b = three.classify(s.points);
    EXPECT_EQ(std::vector<uint8_t>(b.labels.begin(), b.labels.end()), labels);
    EXPECT_EQ(std::vector<uint8_t>(b.ml_labels.begin(), b.ml_labels.end()), ml);
    EXPECT_EQ(b.sweeps.sweeps, sweeps);
  }
  auto bad = o;
  bad.cpu_threads = -1;
  EXPECT_THROW(TerrainClassifier(nullptr, model, bad), std::invalid_argument);
  bad.cpu_threads = 17;
  EXPECT_THROW(TerrainClassifier(nullptr, model, bad), std::invalid_argument);
}

// The posterior counts inside the classifier (lavapipe and CPU): the labels are those of a
// classifier without them; the posterior is a fraction of the 8 sweeps, adds to 1 in sampled
// cells, is NaN in unknown ones, and at the final (cold) temperature mostly agrees with the label.
TEST_F(ScanTest, PosteriorLeavesTheLabelsAndAgreesWithThem) {
  const auto& model = trained_model();
  auto o = classifier_options(60.0f);
  auto with = o;
  with.posterior_sweeps = 8;
  auto s = scan("forest", 13);
  for (Context* c : {&ctx(), static_cast<Context*>(nullptr)}) {
    TerrainClassifier plain(c, model, o), post(c, model, with);
    const std::vector<uint8_t> want(plain.classify(s.points).labels.begin(),
                                    plain.classify(s.points).labels.end());
    EXPECT_TRUE(plain.classify(s.points).posterior.empty());
    const ScanResult& r = post.classify(s.points);
    ASSERT_EQ(std::vector<uint8_t>(r.labels.begin(), r.labels.end()), want);
    ASSERT_EQ(r.posterior.size(), want.size() * 3);
    size_t sampled = 0, agree = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      const float* p = r.posterior.data() + 3 * i;
      if (want[i] == kUnknownLabel) {
        EXPECT_TRUE(std::isnan(p[0]));
        continue;
      }
      ++sampled;
      EXPECT_FLOAT_EQ(p[0] + p[1] + p[2], 1.0f);
      EXPECT_EQ(p[0] * 8.0f, std::round(p[0] * 8.0f));
      agree += p[want[i]] >= 0.5f;
    }
    EXPECT_GE(double(agree), 0.95 * double(sampled)) << (c ? "lavapipe" : "cpu");
  }
}

// One seed (1) of `scene` at 60 m, model trained on seeds 1001-1002 of the same scene, on
// lavapipe (the full matrix, 3 scenes x 3 seeds at 100 m: `vkterrain bench quality`).
SceneQuality scene_quality(Context& ctx, const std::string& scene) {
  TerrainClassifier classifier(&ctx, trained_model(scene), classifier_options(60.0f));
  SceneQuality q;
  q.scene = scene;
  auto s = scan(scene, 1);
  grid::GridSpec g;
  g.size_m = 60.0f;
  accumulate_quality(q, s, classifier.classify(s.points), g);
  q.finish();
  std::printf("%s", quality_markdown({q}, false).c_str());
  return q;
}

// Issue 4 quality targets on every scene: obstacle and drivable recall >= 90 %, isolated truth
// obstacles that per-cell ML finds (poles, thin trunks) kept by the sweeps >= 95 %, with the
// delivered model structure (count bands, obstacle mixture, sparse-band offset; trained on
// seeds 1001-1002, chosen on validation seeds 2001-2003, host/mrf/README.md "Class model").
TEST_F(ScanTest, QualityTargetsOnUrbanRuralAndForestScans) {
  uint64_t isolated = 0;
  for (const std::string scene : {"urban", "rural", "forest"}) {
    SceneQuality q = scene_quality(ctx(), scene);
    EXPECT_GE(q.mrf.drivable_recall, 0.90) << scene;
    EXPECT_GE(q.mrf.obstacle_recall, 0.90) << scene;
    EXPECT_GE(q.isolated_kept_fraction(), 0.95) << scene;
    EXPECT_GE(q.mrf.obstacle_recall, q.ml.obstacle_recall) << scene;
    isolated += q.isolated;
  }
  EXPECT_GT(isolated, 0u) << "the scans must contain isolated obstacles";
}

// On noisy scans (10 cm range noise) the neighbourhood must pay off against per-cell ML.
TEST_F(ScanTest, MrfBeatsPerCellMaximumLikelihoodOnNoisyScans) {
  const auto& model = trained_model();
  TerrainClassifier classifier(&ctx(), model, classifier_options(60.0f));
  for (const std::string scene : {"rural", "forest"}) {
    auto s = scan(scene, 5, 60.0f, 0.10f);
    const ScanResult& r = classifier.classify(s.points);
    eval::Evaluation em = eval::evaluate_labels(s.truth, r.labels),
                     eml = eval::evaluate_labels(s.truth, r.ml_labels);
    std::printf("%s noisy: accuracy MRF %.4f vs per-cell ML %.4f\n", scene.c_str(), em.accuracy,
                eml.accuracy);
    EXPECT_GT(em.accuracy, eml.accuracy) << scene;
  }
}

}  // namespace
}  // namespace vkt::mrf
