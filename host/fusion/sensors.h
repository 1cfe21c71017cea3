// SPDX-License-Identifier: Apache-2.0
// Pipeline B's sensors as data: one row each in kSensors, the one list of them. Everything done
// per sensor loops over it: the features of a drive (extract_features) and of one patch
// (PatchClassifier), the PCA size, each sensor's classifier (run_fusion), its node in the chain
// MRF (sensor_chain, the one place that maps sensors to nodes), the sensor-alone candidates of
// the fusion's choice, and fusion.json, table.md, labels.npy and the CLI's --pca-<cli>.
//
// Adding a sensor: its feature code (a SensorFeatureCode: a drive feature function and a
// per-patch stage, in a file of its own as accelerometer.cpp, camera.cpp, lrf.cpp, declared
// below) and one row; where it records data the drive does not carry yet, also that data
// (DriveLog, drive_io.cpp, PatchInput).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "host/fusion/drive_log.h"
#include "host/fusion/fusion.h"

namespace vkt {
class Context;
class Profiler;
}  // namespace vkt

namespace vkt::fusion {

struct FeatureConfig;  // sensor_features.h

// One sensor's feature rows and the road patch of each.
struct SensorFeatures {
  std::vector<float> x;  // rows x dims
  uint32_t dims = 0;
  std::vector<int32_t> patch;
  size_t rows() const { return patch.size(); }
};

// What a sensor's features of a whole drive are computed from.
struct DriveInput {
  const DriveLog& log;
  const std::vector<double>& x;  // displacement at the accelerometer's time stamps (odometry)
  size_t patches;
  const FeatureConfig& config;
  Context* ctx;  // null: the CPU reference
  Profiler* profiler;
};

// One road patch's raw data, every sensor's, as the per-patch path takes it.
struct PatchInput {
  std::vector<float> road;               // profile_samples heights, m
  std::vector<float> lrf_down, lrf_fwd;  // scans x beams raw ranges, m
  std::vector<uint8_t> frames;           // frames x H x W grey
  int height = 64, width = 64;
};

// One sensor's features of one patch in the per-patch path, built once (its device plans cached
// per row count: scan and frame counts vary with speed).
class PatchFeatureStage {
 public:
  virtual ~PatchFeatureStage() = default;
  // The patch's feature rows as the sensor's drive function makes them (rows x dims); empty: no
  // sample. Throws std::invalid_argument on data of the wrong shape.
  virtual std::vector<float> run(const PatchInput& patch) = 0;
};

// A sensor's feature code: its features of a whole drive, and its per-patch stage (ctx null: the
// CPU reference of every pass).
struct SensorFeatureCode {
  SensorFeatures (*drive)(const DriveInput& drive);
  std::unique_ptr<PatchFeatureStage> (*patch_stage)(Context* ctx, const FeatureConfig& c,
                                                    const SensorRig& rig);
};
// Each sensor's (sensor_features.h describes the features).
extern const SensorFeatureCode kAccelerometerFeatures;                 // accelerometer.cpp
extern const SensorFeatureCode kCameraFeatures;                        // camera.cpp
extern const SensorFeatureCode kLrfForwardFeatures, kLrfDownFeatures;  // lrf.cpp

struct SensorSpec {
  const char* key;    // 001's name: fusion.json's keys, messages, its sensor-alone candidate
  const char* title;  // its row in table.md
  const char* cli;    // the CLI's --pca-<cli>
  uint32_t pca;       // PCA components by default (FuseConfig::pca; 001 Sec. 4.3), 0 = none
  // Its node in the chain MRF (fusion.h): 0 = y, the forward node (001: the forward scanner;
  // Phi, aligned with x_i, ICM's start), 1, 2, ... = others[0], others[1], ... (001: u, w, v;
  // Lambda, linked at the lag), the order in which the energy adds their terms.
  int chain_node;
  const SensorFeatureCode* features;
};

// The row order is the sensors' order in labels.npy, confidence.npy, table.md and the choice's
// candidates.
inline constexpr SensorSpec kSensors[] = {
    {"accelerometer", "accelerometer", "accel", 28, 2, &kAccelerometerFeatures},
    {"camera", "camera", "camera", 75, 1, &kCameraFeatures},
    {"lrf1", "LRF1 (forward)", "lrf1", 0, 0, &kLrfForwardFeatures},
    {"lrf2", "LRF2 (downward)", "lrf2", 0, 3, &kLrfDownFeatures},
};
inline constexpr int kSensorCount = int(std::size(kSensors));

constexpr int sensor_index(std::string_view key) {
  for (int s = 0; s < kSensorCount; ++s)
    if (key == kSensors[s].key) return s;
  return -1;
}
// The sensors that code or tests name (the rest of the code loops over kSensors).
inline constexpr int kAccelerometer = sensor_index("accelerometer");
inline constexpr int kCamera = sensor_index("camera");
inline constexpr int kLrfForward = sensor_index("lrf1");
inline constexpr int kLrfDown = sensor_index("lrf2");

constexpr bool chain_nodes_are_a_permutation() {
  std::array<int, kSensorCount> seen{};
  for (const SensorSpec& s : kSensors) {
    if (s.chain_node < 0 || s.chain_node >= kSensorCount || seen[s.chain_node]++) return false;
  }
  return true;
}
static_assert(chain_nodes_are_a_permutation(), "kSensors: every chain node exactly once");

inline const char* sensor_key(int sensor) {
  return sensor >= 0 && sensor < kSensorCount ? kSensors[sensor].key : "unknown";
}

constexpr std::array<uint32_t, kSensorCount> default_pca() {
  std::array<uint32_t, kSensorCount> pca{};
  for (int s = 0; s < kSensorCount; ++s) pca[s] = kSensors[s].pca;
  return pca;
}

// Per sensor: the factor of its confidences per label it gives, and its cost table (ChainMrf::cost;
// empty: 001's f).
using LabelWeights = std::array<double, kTerrainCount>;
using ChainWeights = std::array<LabelWeights, kSensorCount>;
using ChainCosts = std::array<std::vector<double>, kSensorCount>;

// The chain MRF over the sensors' patch labels (equal lengths), each sensor at its chain_node with
// its confidences scaled by weight[s] (scaled, fusion.h) and its costs cost[s].
ChainMrf sensor_chain(const std::array<PatchLabels, kSensorCount>& labels,
                      const ChainWeights& weight, const ChainCosts& cost, ChainMrf::Start start);

}  // namespace vkt::fusion
