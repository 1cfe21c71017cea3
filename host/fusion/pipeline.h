// Pipeline B end to end (seed 001): features of the four sensors (sensor_features.h), per
// sensor [0,1] normalisation, PCA and an SVM with probabilities trained on a small part of
// the drive, the majority vote per road patch and the chain MRF (fusion.h), evaluated as 001
// Table 1.
//
// Training split: for each terrain, the first train_fraction of its patches in driving order
// (at least 2 per terrain) are the training patches; all others are the test patches the
// accuracies are computed on (001 Sec. 4.3.1: "a small part of the data sets were used for
// training and all the others were arranged in collecting sequence"). A sensor's training rows
// are its rows whose patch is a training patch, labelled with that patch's true terrain.
// PCA: 28 components for the accelerometer and 75 for the camera (001 Sec. 4.3), none for the
// scanners; capped at the feature count and at training rows - 1.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/classify/svm.h"
#include "host/fusion/fusion.h"
#include "host/fusion/patch_classifier.h"
#include "host/fusion/sensor_features.h"

namespace vkt::fusion {

struct FuseConfig {
  double train_fraction = 0.25;
  std::array<uint32_t, kSensorCount> pca{28, 75, 0, 0};  // 0: none
  classify::SvmParams svm{10.0, 0.0, 1, 100.0, 1e-3};
  FeatureConfig features;
};

struct SensorOutcome {
  PatchLabels patches;  // majority vote per road patch
  Accuracy accuracy;
  size_t train_rows = 0, rows = 0;
  uint32_t dims_in = 0, dims_out = 0;
  double feature_ms = 0, classify_ms = 0;
};

struct FuseResult {
  size_t patches = 0;
  std::vector<int32_t> truth;
  std::vector<uint8_t> test_mask;  // 1 = test patch
  std::array<SensorOutcome, kSensorCount> sensor;
  ChainMrfResult mrf;
  Accuracy fused, vote;  // chain MRF; plain majority vote of the four sensors' patch labels
  double fusion_ms = 0;  // majority votes + chain MRF
  std::shared_ptr<TrainedModels> models;  // each sensor's normalisation, PCA and SVM
  nlohmann::json to_json() const;
  std::string markdown_table() const;
};

// An SVM prediction as probabilities in terrain order (rows x 4; terrains the model lacks get 0)
// and labels = their argmax (ties to the smaller terrain id).
void terrain_probabilities(const classify::SvmModel& model, const classify::SvmPrediction& pred,
                           std::vector<int32_t>& label, std::vector<float>& probs);

// First train_fraction of each terrain's patches (in order) -> 0 in the returned test mask.
std::vector<uint8_t> test_mask_for(const std::vector<int32_t>& truth, double train_fraction);

FuseResult run_fusion(const DriveLog& log, const FuseConfig& config, Context* ctx, Profiler* profiler = nullptr);

// A picture along the drive: one row of cells per patch for the truth, each sensor, the fused
// labels (asphalt dark grey, concrete light grey, grass green, gravel brown, none black);
// training patches marked by a white tick under the truth row.
void write_strip_png(const FuseResult& result, const std::string& path, int cell = 4);

}  // namespace vkt::fusion
