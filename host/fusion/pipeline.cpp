// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/pipeline.h"

#include <chrono>
#include <stdexcept>

#include "host/fusion/fusion_choice.h"
#include "host/fusion/sensor_training.h"

namespace vkt::fusion {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_config(const FuseConfig& config) {
  if (config.sensor_weights != FuseConfig::SensorWeights::Probability && !config.svm_search)
    throw std::invalid_argument(
        "sensor weights other than 'probability' need the grid search's cross-validated scores: "
        "drop "
        "--no-svm-search or use --sensor-weights probability");
}

// Every sensor's classifier (r.models, r.sensor), timed; its prediction of each of its rows.
std::array<SensorPrediction, kSensorCount> classify_sensors(const DriveFeatures& f,
                                                            const FuseConfig& config, Context* ctx,
                                                            Profiler* profiler, FuseResult& r) {
  r.models = std::make_shared<TrainedModels>();
  std::array<SensorPrediction, kSensorCount> pred;
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    pred[s] = train_sensor(s, f.sensor[s], r.truth, r.test_mask, config, ctx, profiler, r.sensor[s],
                           (*r.models)[s]);
    r.sensor[s].classify_ms = ms_since(t0);
    r.sensor[s].feature_ms = f.feature_ms[s];
  }
  return pred;
}

// The chain MRF's weights and costs the fusion uses: each sensor's label_weight and cost.
std::pair<ChainWeights, ChainCosts> chosen_weights(const FuseResult& r) {
  ChainWeights w;
  ChainCosts cost;
  for (int s = 0; s < kSensorCount; ++s) {
    w[s] = r.sensor[s].label_weight;
    cost[s] = r.sensor[s].cost;
  }
  return {w, cost};
}

// The trained models keep the chosen weights, costs and ICM start (PatchClassifier fuses with
// them).
void keep_in_models(const FuseConfig& config, FuseResult& r) {
  for (int s = 0; s < kSensorCount; ++s) {
    (*r.models)[s].weight = r.sensor[s].label_weight;
    (*r.models)[s].cost = r.sensor[s].cost;
    (*r.models)[s].icm_start = config.icm_start;
  }
}

// The sensors' plain majority vote per patch, for comparison.
PatchLabels plain_vote(const FuseResult& r) {
  std::vector<int32_t> vp, vl;
  std::vector<float> vprob;
  for (size_t j = 0; j < r.patches; ++j)
    for (int s = 0; s < kSensorCount; ++s) {
      int32_t l = r.sensor[s].patches.label[j];
      if (l < 0) continue;
      vp.push_back(int32_t(j));
      vl.push_back(l);
      for (int k = 0; k < kTerrainCount; ++k)
        vprob.push_back(k == l ? r.sensor[s].patches.confidence[j] : 0.0f);
    }
  return majority_vote(vp, vl, vprob, r.patches, kTerrainCount);
}

}  // namespace

const char* choice_rule_name(FuseConfig::ChoiceRule rule) {
  switch (rule) {
    case FuseConfig::ChoiceRule::Argmax: return "argmax";
    case FuseConfig::ChoiceRule::Nested: return "nested";
    case FuseConfig::ChoiceRule::NestedSe: return "nested-se";
    case FuseConfig::ChoiceRule::Guarded: return "guarded";
  }
  return "?";
}

ChainMrfResult fuse_patches(const std::array<SensorOutcome, kSensorCount>& sensor,
                            const ChainWeights& w, const ChainCosts& cost,
                            const FuseConfig& config) {
  std::array<PatchLabels, kSensorCount> labels;
  for (int s = 0; s < kSensorCount; ++s) labels[s] = sensor[s].patches;
  ChainMrf mrf = sensor_chain(labels, w, cost, config.icm_start);
  return config.exact_mrf ? chain_mrf_exact(mrf) : chain_mrf_icm(mrf);
}

FuseResult run_fusion(const DriveLog& log, const FuseConfig& config, Context* ctx,
                      Profiler* profiler) {
  check_config(config);
  DriveFeatures f = extract_features(log, config.features, ctx, profiler);
  FuseResult r;
  r.patches = f.patches;
  r.truth = f.truth;
  r.test_mask = test_mask_for(f.truth, config.train_fraction, config.split);
  const std::array<SensorPrediction, kSensorCount> pred =
      classify_sensors(f, config, ctx, profiler, r);
  auto t0 = Clock::now();
  for (int s = 0; s < kSensorCount; ++s)
    r.sensor[s].patches =
        majority_vote(f.sensor[s].patch, pred[s].label, pred[s].probs, r.patches, kTerrainCount);
  for (SensorOutcome& o : r.sensor) set_configured_weights(o, config.sensor_weights);
  if (std::string w = too_few_patches_warning(r.truth, r.test_mask, config.min_train_patches);
      !w.empty())
    r.warnings.push_back(w);
  // The guarded choice's condition: a terrain whose training patches lie in one stretch (the
  // warning's stretch condition alone: min_patches 0).
  if (config.svm_search && config.choose_by_cv)
    choose_fusion(config, r, !too_few_patches_warning(r.truth, r.test_mask, 0).empty());
  keep_in_models(config, r);
  auto [w, cost] = chosen_weights(r);
  r.mrf = fuse_patches(r.sensor, w, cost, config);
  PatchLabels vote = plain_vote(r);
  r.fusion_ms = ms_since(t0);
  for (SensorOutcome& o : r.sensor) o.accuracy = accuracy(r.truth, o.patches.label, r.test_mask);
  r.fused = accuracy(r.truth, r.mrf.labels, r.test_mask);
  r.vote = accuracy(r.truth, vote.label, r.test_mask);
  return r;
}

}  // namespace vkt::fusion
