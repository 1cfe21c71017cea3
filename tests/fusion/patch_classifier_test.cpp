// SPDX-License-Identifier: Apache-2.0
// Pipeline B on both backends: the fused labels of run_fusion on the CPU reference and on
// Vulkan, and the resident per-patch path (PatchClassifier) on the device against its CPU
// reference, on a small simulated drive; and the per-patch path's bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "host/sim/drive_sim.h"
#include "host/fusion/patch_classifier.h"
#include "host/fusion/pipeline.h"
#include "tests/support/vk_test.h"

namespace vkt::fusion {
namespace {

struct SmallDrive {
  DriveLog log;
  FuseConfig config;
  FuseResult cpu;
};
const SmallDrive& small_drive() {
  static SmallDrive d = [] {
    SmallDrive d;
    sim::DriveSimConfig c;
    c.seed = 3;
    c.minutes = 0.45;
    d.log = sim::simulate_drive(c);
    d.config.train_fraction = 0.3;
    d.cpu = run_fusion(d.log, d.config, nullptr);
    return d;
  }();
  return d;
}

// Labels of two backends agree, except on near-ties: where they differ, neither backend was sure.
void expect_same_labels(const PatchLabels& a, const PatchLabels& b, const char* what,
                        size_t& differing) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t j = 0; j < a.size(); ++j) {
    if (a.label[j] == b.label[j]) continue;
    ++differing;
    EXPECT_LT(std::max(a.confidence[j], b.confidence[j]), 0.75f)
        << what << " patch " << j << ": " << a.label[j] << " vs " << b.label[j]
        << " with a clear margin";
  }
}

class FusionBackends : public test::VulkanTest {};

TEST_F(FusionBackends, FusedLabelsOfCpuAndVulkanAgree) {
  const SmallDrive& d = small_drive();
  FuseResult gpu = run_fusion(d.log, d.config, &ctx());
  ASSERT_EQ(gpu.patches, d.cpu.patches);
  ASSERT_GT(gpu.patches, 30u);
  size_t differing = 0;
  for (int s = 0; s < kSensorCount; ++s)
    expect_same_labels(d.cpu.sensor[s].patches, gpu.sensor[s].patches, sensor_key(s), differing);
  EXPECT_LE(differing, gpu.patches / 20) << "sensor labels differ on more than 5 % of the patches";
  size_t fused_differ = 0;
  for (size_t j = 0; j < gpu.patches; ++j) fused_differ += gpu.mrf.labels[j] != d.cpu.mrf.labels[j];
  if (differing == 0) {
    EXPECT_EQ(fused_differ, 0u) << "same sensor labels, different fused labels";
  }
  EXPECT_LE(fused_differ, gpu.patches / 20);
  EXPECT_NEAR(gpu.fused.average, d.cpu.fused.average, 0.05);
}

// Patch j's raw data: frames and scans whose footprint lies on the patch; a synthetic road profile
// (the quarter-car inverse runs on the host before the per-patch path).
PatchInput patch_input(const DriveLog& log, size_t j) {
  PatchInput p;
  std::vector<double> x = odometry(log);
  auto in_patch = [&](double t, double footprint) {
    size_t i = std::min(x.size() - 1, size_t(std::lround(t * log.accel_hz)));
    return std::floor((x[i] + footprint) / kPatchLength) == double(j);
  };
  for (size_t f = 0; f < log.camera_t.size(); ++f)
    if (in_patch(log.camera_t[f], log.camera_footprint_m))
      p.frames.insert(p.frames.end(), log.camera.begin() + f * 64 * 64,
                      log.camera.begin() + (f + 1) * 64 * 64);
  for (size_t k = 0; k < log.lrf_down_t.size(); ++k)
    if (in_patch(log.lrf_down_t[k], log.down_geo.footprint_m))
      p.lrf_down.insert(p.lrf_down.end(), log.lrf_down.begin() + k * 541,
                        log.lrf_down.begin() + (k + 1) * 541);
  for (size_t k = 0; k < log.lrf_fwd_t.size(); ++k)
    if (in_patch(log.lrf_fwd_t[k], log.fwd_geo.footprint_m))
      p.lrf_fwd.insert(p.lrf_fwd.end(), log.lrf_fwd.begin() + k * 201,
                       log.lrf_fwd.begin() + (k + 1) * 201);
  p.road.resize(FeatureConfig{}.profile_samples);
  for (size_t m = 0; m < p.road.size(); ++m)
    p.road[m] = float(1e-3 * std::sin(0.01 * double(m * (j + 1))));
  return p;
}

TEST_F(FusionBackends, ResidentPatchPathMatchesItsCpuReference) {
  const SmallDrive& d = small_drive();
  FeatureConfig fc;
  PatchClassifier gpu(&ctx(), *d.cpu.models, fc, d.log);
  PatchClassifier cpu(nullptr, *d.cpu.models, fc, d.log);
  size_t differing = 0, checked = 0;
  for (size_t j : {3u, 11u, 19u, 27u}) {
    PatchInput p = patch_input(d.log, j);
    ASSERT_FALSE(p.frames.empty()) << j;
    auto fg = gpu.features(p), fr = cpu.features(p);
    for (int s = 0; s < kSensorCount; ++s) {
      ASSERT_EQ(fg[s].size(), fr[s].size()) << sensor_key(s);
      EXPECT_LT(test::normwise_relative_error(fg[s], fr[s]), 1e-4)
          << sensor_key(s) << " patch " << j;
    }
    PatchOutput a = gpu.classify(p), b = cpu.classify(p);
    for (int s = 0; s < kSensorCount; ++s) {
      ++checked;
      EXPECT_NEAR(a.confidence[s], b.confidence[s], 0.01) << sensor_key(s) << " patch " << j;
      if (a.label[s] != b.label[s]) {
        ++differing;
        EXPECT_LT(std::max(a.confidence[s], b.confidence[s]), 0.75f)
            << sensor_key(s) << " patch " << j;
      }
    }
    EXPECT_EQ(a.fused, b.fused) << "patch " << j;
    EXPECT_GT(gpu.last_ms().total, 0.0);
  }
  EXPECT_LE(differing, checked / 8);
}

TEST(PatchClassifierInput, FusesWithTheSensorWeightsOfRunFusion) {
  // run_fusion's weights (the CV's choice; w_s is each sensor's reliability factor) are kept in
  // the models; the per-patch path's fused label is ICM on its window with the same factors.
  const SmallDrive& d = small_drive();
  bool any_not_one = false;
  for (int s = 0; s < kSensorCount; ++s) {
    for (int l = 0; l < kTerrainCount; ++l)
      EXPECT_EQ((*d.cpu.models)[s].weight[l], d.cpu.sensor[s].label_weight[l]) << sensor_key(s);
    EXPECT_EQ((*d.cpu.models)[s].cost, d.cpu.sensor[s].cost) << sensor_key(s);
    EXPECT_NEAR(d.cpu.sensor[s].weight, reliability_weight(d.cpu.sensor[s].cv_score), 1e-12)
        << sensor_key(s);
    any_not_one |=
        std::abs(d.cpu.sensor[s].label_weight[0] - 1.0) > 1e-3 || !d.cpu.sensor[s].cost.empty();
  }
  EXPECT_TRUE(any_not_one);
  PatchClassifier cpu(nullptr, *d.cpu.models, FeatureConfig{}, d.log);
  std::array<PatchLabels, kSensorCount> seq;
  for (size_t j = 4; j < 10; ++j) {
    PatchOutput o = cpu.classify(patch_input(d.log, j));
    for (int s = 0; s < kSensorCount; ++s) {
      seq[s].label.push_back(o.label[s]);
      seq[s].confidence.push_back(o.confidence[s]);
    }
    ChainWeights w;
    ChainCosts cost;
    for (int s = 0; s < kSensorCount; ++s) {
      w[s] = d.cpu.sensor[s].label_weight;
      cost[s] = d.cpu.sensor[s].cost;
      EXPECT_EQ((*d.cpu.models)[s].icm_start, d.config.icm_start);
    }
    EXPECT_EQ(o.fused, chain_mrf_icm(sensor_chain(seq, w, cost, d.config.icm_start)).labels.back())
        << "patch " << j;
  }
}

TEST(FusionChoice, FusedIsAtLeastTheBestSingleSensorOnASmallDrive) {
  const SmallDrive& d = small_drive();
  const FuseResult& r = d.cpu;
  // The weights chosen by held-out accuracy on the training patches (FuseConfig::Guarded): on
  // a drive this short (the warning's condition) the best sensor alone unless the best fusion
  // candidate beats it by more than a standard error, so never below a sensor alone there.
  ASSERT_FALSE(r.fusion_cv.empty());
  EXPECT_TRUE(r.fusion_uncertain);
  double chosen = -1, best_alone = -1, best_fusion = -1;
  bool alone = false;
  for (const FusionCandidate& c : r.fusion_cv) {
    const std::string& name = c.name;
    const double a = c.cv_accuracy;
    bool is_sensor = false;
    for (int s = 0; s < kSensorCount; ++s) is_sensor |= name == sensor_key(s);
    if (name == r.fusion_choice) chosen = a, alone = is_sensor;
    (is_sensor ? best_alone : best_fusion) = std::max(is_sensor ? best_alone : best_fusion, a);
  }
  ASSERT_GE(chosen, 0.0) << r.fusion_choice;
  EXPECT_GE(chosen, best_alone);
  EXPECT_EQ(chosen, alone ? best_alone : best_fusion);
  EXPECT_NEAR(r.fusion_margin, best_fusion - best_alone, 1e-12);
  if (!alone) {
    EXPECT_GT(r.fusion_margin, r.fusion_margin_se);
  }
  // On the drive's test patches too, against every sensor.
  for (int s = 0; s < kSensorCount; ++s)
    EXPECT_GE(r.fused.average, r.sensor[s].accuracy.average) << sensor_key(s);
  // Held-out labels exist for training patches only.
  for (int s = 0; s < kSensorCount; ++s) {
    ASSERT_EQ(r.sensor[s].cv_patches.size(), r.patches);
    size_t labelled = 0;
    for (size_t j = 0; j < r.patches; ++j) {
      if (r.test_mask[j]) {
        EXPECT_EQ(r.sensor[s].cv_patches.label[j], -1) << j;
      }
      labelled += r.sensor[s].cv_patches.label[j] >= 0;
    }
    EXPECT_GT(labelled, 0u) << sensor_key(s);
  }
  // A drive this short has too few training patches of some terrain: one warning line.
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].rfind("few training patches (", 0), 0u) << r.warnings[0];
}

TEST(PatchClassifierInput, BadShapesAreRejected) {
  const SmallDrive& d = small_drive();
  PatchClassifier cpu(nullptr, *d.cpu.models, FeatureConfig{}, d.log);
  PatchInput p = patch_input(d.log, 5);
  PatchInput bad = p;
  bad.road.resize(100);
  EXPECT_THROW(cpu.classify(bad), std::invalid_argument);
  bad = p;
  bad.lrf_fwd.push_back(1.0f);
  EXPECT_THROW(cpu.classify(bad), std::invalid_argument);
  bad = p;
  bad.frames.resize(bad.frames.size() - 7);
  EXPECT_THROW(cpu.classify(bad), std::invalid_argument);
  // A patch without scans or frames still classifies what it has.
  bad = p;
  bad.lrf_down.clear();
  PatchOutput o = cpu.classify(bad);
  EXPECT_EQ(o.label[kLrfDown], -1);
  EXPECT_GE(o.label[kCamera], 0);
}

}  // namespace
}  // namespace vkt::fusion
