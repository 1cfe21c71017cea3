// SPDX-License-Identifier: Apache-2.0
// Pipeline B per road patch on the device, everything resident (issue 8, "Speed"): what a
// vehicle runs every 4 m. Built once from the trained per-sensor models (pipeline.h); per patch,
// for each sensor of kSensors (sensors.h):
//   features       its per-patch stage (patch_stage): accelerometer, the patch's road profile
//                  (the quarter-car inverse runs on the host before) -> PSD on 0:150:0.5
//                  (host/spectral SpectrumPlan); lrf1, lrf2, the patch's raw scans -> lateral
//                  profiles (host) -> one PSD per scan on 0:35:0.1 (SpectrumPlan) -> their mean;
//                  camera, the patch's frames -> 16 grey levels -> GLCM features (GlcmVulkan)
//   classification [0,1] normalisation and PCA (classify::PreprocessPass) and the SVM with
//                  probabilities (classify::SvmPredictor: pipeline and support vectors uploaded
//                  once), then the vote of its rows (majority_vote; the camera's frames)
//   fusion         the patch joins a window of the last `window` patches, chain MRF by ICM on
//                  the window (sensor_chain), each sensor's confidences scaled by its model's
//                  weight as run_fusion does; the fused label of the newest patch is reported.
// Plans are cached per row count (scan and frame counts vary with speed). Features, PCA and
// SVM are the same definitions as extract_features + run_fusion (a test checks the labels
// against the CPU reference path). Stage wall times of the last patch are kept for the bench.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "host/classify/preprocess.h"
#include "host/classify/svm.h"
#include "host/fusion/fusion.h"
#include "host/fusion/sensor_features.h"

namespace vkt::fusion {

// One sensor's trained stage: normalisation + PCA, and the SVM on its output.
struct SensorModel {
  classify::Preprocessor pre;
  classify::SvmModel svm;
  // The sensor's factor in the chain MRF's weights per label it gives (r_i = weight[y_i] *
  // confidence_i, k_j likewise; FuseConfig::sensor_weights): 1 = probability only, or
  // reliability_weight of its CV score (the same for every label unless per class).
  LabelWeights weight{1, 1, 1, 1};
  // Its costs in the chain MRF (ChainMrf::cost): empty = 001's f, or the confusion costs the
  // fusion's choice took (FuseConfig::choose_by_cv).
  std::vector<double> cost;
  // ICM's start (ChainMrf::start, FuseConfig::icm_start): the same in every sensor's model; the
  // per-patch path uses the first's.
  ChainMrf::Start icm_start = ChainMrf::Start::Forward;
};
using TrainedModels = std::array<SensorModel, kSensorCount>;

struct PatchOutput {
  std::array<int32_t, kSensorCount> label{};  // per sensor, -1 = no sample
  std::array<float, kSensorCount> confidence{};
  int32_t fused = -1;
};

struct PatchStageMs {
  std::array<double, kSensorCount> features{}, classify{};  // classify = preprocess + SVM + vote
  double fusion = 0, total = 0;
};

class PatchClassifier {
 public:
  // models must outlive the classifier. ctx null: the CPU reference of every stage
  // (spectrum_cpu, glcm_cpu + features_cpu, Preprocessor::apply_cpu, svm_predict_cpu).
  PatchClassifier(Context* ctx, const TrainedModels& models, const FeatureConfig& features,
                  const SensorRig& rig, size_t window = 32);
  ~PatchClassifier();
  PatchOutput classify(const PatchInput& patch);
  // The features alone (per sensor: rows x dims), as extract_features would give them.
  std::array<std::vector<float>, kSensorCount> features(const PatchInput& patch);
  const PatchStageMs& last_ms() const { return ms_; }

 private:
  struct Sensor;
  const TrainedModels& models_;
  size_t window_;
  std::array<std::unique_ptr<PatchFeatureStage>, kSensorCount> stage_;
  std::array<std::unique_ptr<Sensor>, kSensorCount> sensor_;
  std::array<PatchLabels, kSensorCount> chain_;
  PatchStageMs ms_;
};

}  // namespace vkt::fusion
