// SPDX-License-Identifier: Apache-2.0
// Pipeline B end to end (seed 001): every sensor's features (sensors.h, sensor_features.h), its
// classifier trained on a small part of the drive (sensor_training.h; the training split:
// training_split.h), the majority vote per road patch and the chain MRF (fusion.h) with weights
// chosen on held-out labels of the training patches (fusion_choice.h); accuracies on the test
// patches as 001 Table 1 (the tables, fusion.json and the strip picture:
// perf/repro/fusion_tables.h).
//
// PCA: each sensor's row of kSensors (sensors.h): 28 components for the accelerometer and 75 for
// the camera (001 Sec. 4.3), none for the scanners; capped at the feature count and at training
// rows - 1. SVM: C and gamma from a 5-fold cross-validated grid search on the (normalised,
// projected) training rows, folds by road patch; then trained on all training rows with
// libsvm's probabilities (Platt's sigmoids fitted on libsvm's own internal 5-fold
// cross-validated decision values, svm_binary_svc_probability).
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "host/classify/svm.h"
#include "host/fusion/fusion.h"
#include "host/fusion/patch_classifier.h"
#include "host/fusion/sensor_features.h"
#include "host/fusion/training_split.h"

namespace vkt::fusion {

struct FuseConfig {
  double train_fraction = 0.25;
  TrainSplit split = TrainSplit::Run;
  std::array<uint32_t, kSensorCount> pca = default_pca();  // 0: none
  classify::SvmParams svm{10.0, 0.0, 1, 100.0, 1e-3};  // C and gamma used when svm_search is off
  // C and gamma per sensor by libsvm's cross-validated grid search on the training part (folds by
  // road patch, so a patch's camera frames stay in one fold; classify::svm_grid_search).
  // The search uses at most 400 rows (every k-th; the camera has ~1600 frames on a 4-minute drive).
  bool svm_search = true;
  classify::SvmGrid grid{.max_rows = 400};
  // Platt's sigmoids on decision values of the same stretch-wise folds (classify::svm_fit_grouped)
  // rather than libsvm's random row folds; false: libsvm's.
  bool grouped_platt = false;
  // false: ICM from x = y (001); true: the exact minimum of the same energy (chain_mrf_exact), a
  // comparison only, not 001's method.
  bool exact_mrf = false;
  // ICM's start (ChainMrf::start): Unary (session 7) = the weighted vote of the sensors under the
  // chosen weights and costs; Forward = 001's x = y, which on a 1-minute drive of seed 3, where
  // LRF1 gave one label to every test patch, left the fused labels constant (25 %).
  ChainMrf::Start icm_start = ChainMrf::Start::Unary;
  // The chain MRF's weights: Probability = the patch's mean SVM probability of its label (rounds
  // 1-3); Reliability = that times the sensor's reliability_weight (fusion.h) of its grid
  // search's cross-validated balanced accuracy on the training patches (cv_score); without the
  // search (svm_search off) there is no held-out score and Reliability is refused.
  // ClassRecall / ClassPrecision (options, not 001): per label L the sensor gives, a = the
  // recall of L (held-out rows of terrain L predicted L) or the precision of L (held-out rows
  // predicted L that are L) in the grid search's confusion at its C, gamma; a_s where L has no
  // such row. Rows are the search's rows (camera: frames), not patches.
  enum class SensorWeights {
    Reliability,
    Probability,
    ClassRecall,
    ClassPrecision
  } sensor_weights = SensorWeights::Reliability;
  // The fused labels' weights chosen by cross-validation on the training patches (svm_search
  // only; fusion_choice.h): each sensor's training patches get held-out labels
  // (sensor_training.h), and the chain MRF runs on them with every candidate set of weights: the
  // configured sensor_weights, the log-odds weights of each sensor's held-out patch accuracy,
  // equal weights (w = 1), per-label precision weights, equal weights with each sensor's
  // held-out confusion costs (confusion_costs, fusion.h), and each sensor alone (weight
  // kSoleSensorWeight on it, 0 on the others: the MRF then returns that sensor's labels);
  // choice_rule picks one. false: the configured weights, no choice.
  bool choose_by_cv = true;
  // How the held-out accuracies pick a candidate (issue 19: "it never falls below the best
  // single sensor, whatever the size of the training set"; host/fusion/README.md, "Fusion that
  // holds"). Argmax (sessions 5-6): the highest held-out accuracy, the fitted candidates
  // (confusion costs, held-out weights) scored on the held-out labels they were fitted on.
  // Nested: those scored by nested cross-validation (fold k's patches fused with costs / weights
  // fitted on the other folds' held-out labels), then the highest (ties: the earlier, fusion
  // before the sensors alone). NestedSe: nested scores; the best fusion candidate only if it
  // beats the best single sensor by more than se_factor standard errors of their paired
  // difference (patches as units), else that sensor alone. Guarded (the default): Nested where
  // every terrain has training patches in >= 2 stretches; where one terrain's lie in a single
  // stretch, the best single sensor unless the best fusion candidate beats it by more than
  // se_factor standard errors with stretches as the units (so in practice the sensor: a terrain
  // in one stretch counts as no evidence, its held-out patches sharing that stretch's speed,
  // texture and nuisances with the patches they were trained on).
  enum class ChoiceRule { Argmax, Nested, NestedSe, Guarded } choice_rule = ChoiceRule::Guarded;
  double se_factor = 1.0;
  // A terrain with fewer training patches than this, or all in one stretch, gets the one-line
  // warning of FuseResult::warnings (its held-out estimates rest on too little).
  size_t min_train_patches = 10;
  FeatureConfig features;
};
inline constexpr size_t kChoiceRuleCount = size_t(FuseConfig::ChoiceRule::Guarded) + 1;

// The weight of the sensor chosen alone: above 2 p / (smallest patch confidence) so that the
// chain's two Psi cliques never overrule it (confidences are mean probabilities, >= 1/100 here).
inline constexpr double kSoleSensorWeight = 1000.0;

struct SensorOutcome {
  PatchLabels patches;  // majority vote per road patch
  Accuracy accuracy;
  size_t train_rows = 0, rows = 0;
  uint32_t dims_in = 0, dims_out = 0;
  double C = 0, gamma = 0,
         cv_score = -1;  // the SVM's; cv_score: grid search's balanced accuracy (-1: no search)
  double weight = 1;     // w_s of sensor_weights (1 for Probability; reliability_weight(cv_score))
  // The factor of its confidences in the chain MRF's weights, per label the sensor gave: the
  // chosen candidate's (FuseConfig::choose_by_cv; without the choice, w_s for every label, or
  // per class for ClassRecall / ClassPrecision).
  LabelWeights label_weight{1, 1, 1, 1};
  // Its held-out labels of the training patches (-1 elsewhere; empty without choose_by_cv) and
  // their mean per-terrain recall.
  PatchLabels cv_patches;
  double cv_patch_accuracy = -1;
  // Its costs in the chain MRF (ChainMrf::cost; empty = 001's f): the choice's.
  std::vector<double> cost;
  // The grid search's held-out predictions at its C, gamma: [truth][predicted] rows (all 0: no
  // search).
  std::array<std::array<uint32_t, kTerrainCount>, kTerrainCount> cv_confusion{};
  double feature_ms = 0, classify_ms = 0;
};

// A candidate of the fusion's choice ("mrf" = the configured weights; "mrf-equal",
// "mrf-class-precision", ...; a sensor's key = that sensor alone): its mean per-terrain recall on
// the held-out training patches (nested for every rule but Argmax), and the chain MRF's weights
// and costs it stands for.
struct FusionCandidate {
  std::string name;
  double cv_accuracy = 0;
  ChainWeights weight{};
  ChainCosts cost;
};

struct FuseResult {
  size_t patches = 0;
  std::vector<int32_t> truth;
  std::vector<uint8_t> test_mask;  // 1 = test patch
  std::array<SensorOutcome, kSensorCount> sensor;
  ChainMrfResult mrf;
  Accuracy fused, vote;  // chain MRF; plain majority vote of the sensors' patch labels
  double fusion_ms = 0;  // majority votes + chain MRF
  std::shared_ptr<TrainedModels> models;  // each sensor's normalisation, PCA and SVM
  // choose_by_cv (fusion_choice.h): every candidate in the order tried, the one used and each
  // ChoiceRule's pick (an index into fusion_cv; what each rule would give on the test patches is
  // evaluation: host/eval). Empty without the choice.
  std::vector<FusionCandidate> fusion_cv;
  std::string fusion_choice;
  std::array<size_t, kChoiceRuleCount> rule_pick{};
  // NestedSe's margin: the best fusion candidate's nested score minus the best single sensor's,
  // and its standard error (with stretches as units where fusion_uncertain, the warning's
  // condition).
  double fusion_margin = 0, fusion_margin_se = 0;
  bool fusion_uncertain = false;
  // One line each: terrains with too few training patches (FuseConfig::min_train_patches).
  std::vector<std::string> warnings;
};

// "argmax", "nested", "nested-se", "guarded": the rule's name in fusion.json and on the command
// line (vkterrain fuse --fusion-rule).
const char* choice_rule_name(FuseConfig::ChoiceRule rule);

// The chain MRF over every patch (in driving order), each sensor's patch labels with weights w[s]
// and costs cost[s] (sensor_chain), minimised by config's exact_mrf / icm_start: run_fusion's
// fused labels with the weights it chose.
ChainMrfResult fuse_patches(const std::array<SensorOutcome, kSensorCount>& sensor,
                            const ChainWeights& w, const ChainCosts& cost,
                            const FuseConfig& config);

FuseResult run_fusion(const DriveLog& log, const FuseConfig& config, Context* ctx,
                      Profiler* profiler = nullptr);

}  // namespace vkt::fusion
