// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/patch_classifier.h"

#include <algorithm>
#include <chrono>

#include "host/fusion/sensor_training.h"

namespace vkt::fusion {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

// Preprocessing and SVM of one sensor, resident; buffers and the recorded list per row count.
struct PatchClassifier::Sensor {
  Sensor(Context* ctx, const SensorModel& m) : ctx(ctx), model(m) {
    if (!ctx) return;
    pass = std::make_unique<classify::PreprocessPass>(*ctx, m.pre);
    svm = std::make_unique<classify::SvmPredictor>(*ctx, m.svm);
    list = std::make_unique<CommandList>(*ctx);
  }
  std::vector<float> preprocess(const std::vector<float>& x) {
    if (!ctx) return model.pre.apply_cpu(x);
    uint32_t n = uint32_t(x.size() / model.pre.in_dims);
    if (n != rows) {
      in = std::make_unique<Buffer<float>>(*ctx, size_t(n) * model.pre.in_dims);
      out = std::make_unique<Buffer<float>>(*ctx, size_t(n) * model.pre.out_dims);
      list->begin();
      list->begin_region("pca_project");
      pass->record(*list, *in, n, *out);
      list->end_region();
      list->end();
      rows = n;
    }
    in->upload(x);
    list->run();
    return out->download();
  }
  classify::SvmPrediction predict(const std::vector<float>& x) {
    return ctx ? svm->predict(x) : classify::svm_predict_cpu(model.svm, x);
  }
  Context* ctx;
  const SensorModel& model;
  std::unique_ptr<classify::PreprocessPass> pass;
  std::unique_ptr<classify::SvmPredictor> svm;
  std::unique_ptr<CommandList> list;
  std::unique_ptr<Buffer<float>> in, out;
  uint32_t rows = 0;
};

PatchClassifier::PatchClassifier(Context* ctx, const TrainedModels& models,
                                 const FeatureConfig& features, const SensorRig& rig, size_t window)
    : models_(models), window_(std::max<size_t>(2, window)) {
  for (int s = 0; s < kSensorCount; ++s) {
    stage_[s] = kSensors[s].features->patch_stage(ctx, features, rig);
    sensor_[s] = std::make_unique<Sensor>(ctx, models[s]);
  }
}

PatchClassifier::~PatchClassifier() = default;

std::array<std::vector<float>, kSensorCount> PatchClassifier::features(const PatchInput& p) {
  std::array<std::vector<float>, kSensorCount> f;
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    f[s] = stage_[s]->run(p);
    ms_.features[s] = ms_since(t0);
  }
  return f;
}

PatchOutput PatchClassifier::classify(const PatchInput& p) {
  auto start = Clock::now();
  auto f = features(p);
  PatchOutput out;
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    out.label[s] = -1;
    out.confidence[s] = 0;
    if (!f[s].empty()) {
      std::vector<float> x = sensor_[s]->preprocess(f[s]);
      classify::SvmPrediction pred = sensor_[s]->predict(x);
      std::vector<int32_t> label;
      std::vector<float> probs;
      terrain_probabilities(models_[s].svm, pred, label, probs);
      std::vector<int32_t> patch_of(label.size(), 0);
      PatchLabels v = majority_vote(patch_of, label, probs, 1, kTerrainCount);
      out.label[s] = v.label[0];
      out.confidence[s] = v.confidence[0];
    }
    ms_.classify[s] = ms_since(t0);
  }
  // Fusion: the chain MRF over the window of the last patches.
  auto t0 = Clock::now();
  ChainWeights weight;
  ChainCosts cost;
  for (int s = 0; s < kSensorCount; ++s) {
    PatchLabels& c = chain_[s];
    c.label.push_back(out.label[s]);
    c.confidence.push_back(out.confidence[s]);
    if (c.size() > window_) {
      c.label.erase(c.label.begin());
      c.confidence.erase(c.confidence.begin());
    }
    weight[s] = models_[s].weight;
    cost[s] = models_[s].cost;
  }
  out.fused =
      chain_mrf_icm(sensor_chain(chain_, weight, cost, models_.front().icm_start)).labels.back();
  ms_.fusion = ms_since(t0);
  ms_.total = ms_since(start);
  return out;
}

}  // namespace vkt::fusion
